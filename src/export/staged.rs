//! All-or-nothing output: files are written beside their destination under a temporary name and
//! renamed into place only when every one of them is complete.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::Error;

/// A set of files being written. Dropping it without [`Staged::commit`] removes the temporaries.
#[derive(Default)]
pub struct Staged {
    files: Vec<(PathBuf, PathBuf)>,
}

fn output_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Output { path: path.to_path_buf(), why: e.to_string() }
}

impl Staged {
    pub fn new() -> Self {
        Self::default()
    }

    /// Opens a temporary file that becomes `dest` on commit.
    pub fn create(&mut self, dest: &Path) -> Result<BufWriter<File>, Error> {
        let name = dest.file_name().ok_or_else(|| output_error(dest, "not a file name"))?;
        let tmp = dest.with_file_name(format!(".{}.{}.tmp", name.to_string_lossy(), std::process::id()));
        let file = File::create(&tmp).map_err(|e| output_error(dest, e))?;
        self.files.push((tmp, dest.to_path_buf()));
        Ok(BufWriter::new(file))
    }

    /// Writes `bytes` as `dest` (on commit).
    pub fn write(&mut self, dest: &Path, bytes: &[u8]) -> Result<(), Error> {
        let mut w = self.create(dest)?;
        w.write_all(bytes).and_then(|_| w.flush()).map_err(|e| output_error(dest, e))
    }

    /// Renames every temporary into place.
    pub fn commit(mut self) -> Result<(), Error> {
        for (tmp, dest) in std::mem::take(&mut self.files) {
            std::fs::rename(&tmp, &dest).map_err(|e| output_error(&dest, e))?;
        }
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        for (tmp, _) in &self.files {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

/// Maps a writing error of `dest` to [`Error::Output`].
pub(crate) fn io_error(dest: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| output_error(dest, e)
}
