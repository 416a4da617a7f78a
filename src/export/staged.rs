//! All-or-nothing output.
//!
//! Every file is written into a hidden temporary folder (`.wangfab-PID-N.tmp`) beside the folders
//! it will land in: in the nearest folder of its destination that exists. Nothing outside the
//! temporary folders is touched until [`Staged::commit`], which swaps the staged tree in: a folder
//! that does not exist yet is moved into place in one rename; into a folder that exists the files
//! are moved one by one, and a replaced file is kept until the end, so that a failure part-way puts
//! every file and folder back as it was. Dropping a [`Staged`] without committing (an error, a
//! panic) removes its temporary folders; [`abandon_all`] does the same from a signal handler.
//!
//! Destinations are checked when they are staged: the same path twice, a path that is a folder, a
//! folder on the way that is a file, or two names that differ only in case are refused before
//! anything is written in their place.

use std::collections::{BTreeMap, HashSet};
use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard};

use crate::Error;

/// The temporary folders of every live [`Staged`] of the process. Held while a temporary file is
/// created and during a commit, so that [`abandon_all`] sees either the staged state or the
/// committed one.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
/// Numbers the temporary folders of one process.
static NEXT: AtomicUsize = AtomicUsize::new(0);

fn live() -> MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Removes the temporary folders of every uncommitted [`Staged`] and blocks any further staging or
/// commit for the rest of the process: for a SIGINT / SIGTERM handler, which then exits.
pub fn abandon_all() {
    let mut guard = live();
    for dir in guard.drain(..) {
        let _ = fs::remove_dir_all(dir);
    }
    // The process is ending: whatever runs on must not stage into folders that are gone.
    std::mem::forget(guard);
}

fn output_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Output { path: path.to_path_buf(), why: e.to_string() }
}

/// Maps a writing error of `dest` to [`Error::Output`].
pub(crate) fn io_error(dest: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| output_error(dest, e)
}

/// `path` made absolute, with `.` and `..` resolved lexically.
fn normalise(path: &Path) -> Result<PathBuf, Error> {
    let abs = std::path::absolute(path).map_err(|e| output_error(path, e))?;
    let mut out = PathBuf::new();
    for c in abs.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            c => out.push(c),
        }
    }
    Ok(out)
}

/// The nearest ancestor of `dest` that exists (canonical) and the rest of the path below it.
/// Fails when that ancestor is not a folder or `dest` itself exists as a folder.
fn split_existing(dest: &Path) -> Result<(PathBuf, PathBuf), Error> {
    let dest = normalise(dest)?;
    if dest.is_dir() {
        return Err(output_error(&dest, "is a folder"));
    }
    let base = nearest_folder(&dest, dest.parent().ok_or_else(|| output_error(&dest, "not a file name"))?)?;
    let rest = dest.strip_prefix(base).expect("an ancestor").to_path_buf();
    let base = fs::canonicalize(base).map_err(|e| output_error(base, e))?;
    Ok((base, rest))
}

/// The nearest ancestor of `path` (itself included) that exists, which must be a folder; errors
/// name `dest`.
fn nearest_folder<'a>(dest: &Path, path: &'a Path) -> Result<&'a Path, Error> {
    let mut base = path;
    while !base.exists() {
        base = base.parent().ok_or_else(|| output_error(dest, "no folder of it exists"))?;
    }
    if !base.is_dir() {
        return Err(output_error(dest, format!("{} is not a folder", base.display())));
    }
    Ok(base)
}

/// One step of a commit, undone in reverse order when a later one fails.
enum Step {
    /// `to` (in the output) was renamed from `from` (in the temporary folder).
    Moved { from: PathBuf, to: PathBuf },
    /// The file `dest` was set aside as `kept` before being replaced.
    Kept { dest: PathBuf, kept: PathBuf },
}

/// A set of files being written, all or nothing (see the module documentation).
#[derive(Default)]
pub struct Staged {
    /// Per existing base folder, its temporary folder.
    temps: BTreeMap<PathBuf, PathBuf>,
    /// Destinations staged so far, as (base, path below it), and their lower-case forms.
    files: Vec<(PathBuf, PathBuf)>,
    names: HashSet<PathBuf>,
    folded: HashSet<String>,
}

impl Staged {
    pub fn new() -> Self {
        Self::default()
    }

    /// Opens a temporary file that becomes `dest` on commit.
    pub fn create(&mut self, dest: &Path) -> Result<BufWriter<File>, Error> {
        let (base, rest) = split_existing(dest)?;
        let full = base.join(&rest);
        if !self.names.insert(full.clone()) {
            return Err(output_error(dest, "would be written twice"));
        }
        if !self.folded.insert(full.to_string_lossy().to_lowercase()) {
            return Err(output_error(dest, "differs from another output only in case"));
        }
        let mut guard = live();
        let temp = match self.temps.get(&base) {
            Some(t) => t.clone(),
            None => {
                let n = NEXT.fetch_add(1, Ordering::Relaxed);
                let t = base.join(format!(".wangfab-{}-{n}.tmp", std::process::id()));
                fs::create_dir(&t).map_err(|e| output_error(&base, e))?;
                guard.push(t.clone());
                self.temps.insert(base.clone(), t.clone());
                t
            }
        };
        let tmp = temp.join(&rest);
        if let Some(dir) = tmp.parent().filter(|d| *d != temp) {
            // Below the temporary folder only: it must not be made again once abandoned.
            let mut missing: Vec<&Path> = dir.ancestors().take_while(|d| *d != temp && !d.exists()).collect();
            missing.reverse();
            for d in missing {
                fs::create_dir(d).map_err(|e| output_error(dest, e))?;
            }
        }
        let file = File::create(&tmp).map_err(|e| output_error(dest, e))?;
        drop(guard);
        self.files.push((base, rest));
        Ok(BufWriter::new(file))
    }

    /// Writes `bytes` as `dest` (on commit).
    pub fn write(&mut self, dest: &Path, bytes: &[u8]) -> Result<(), Error> {
        let mut w = self.create(dest)?;
        w.write_all(bytes).and_then(|_| w.flush()).map_err(|e| output_error(dest, e))
    }

    /// Writes `dest` (on commit) with `body`.
    pub fn write_with(
        &mut self,
        dest: &Path,
        body: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
    ) -> Result<(), Error> {
        let mut w = self.create(dest)?;
        body(&mut w).and_then(|_| w.flush()).map_err(|e| output_error(dest, e))
    }

    /// Moves every staged file into place, or none of them.
    pub fn commit(self) -> Result<(), Error> {
        let guard = live();
        let mut steps = Vec::new();
        let result = self.temps.iter().try_for_each(|(base, temp)| {
            let kept = temp.join(".kept");
            merge(temp, base, &kept, &mut steps)
        });
        if result.is_err() {
            for step in steps.into_iter().rev() {
                let _ = match step {
                    Step::Moved { from, to } => fs::rename(to, from),
                    Step::Kept { dest, kept } => fs::rename(kept, dest),
                };
            }
        }
        drop(guard);
        result
    }
}

/// Moves the entries of `from` (a temporary folder or one inside it) into the folder `to`:
/// missing entries in one rename, folders that exist entry by entry, files that exist replaced
/// (the old one set aside under `kept`).
fn merge(from: &Path, to: &Path, kept: &Path, steps: &mut Vec<Step>) -> Result<(), Error> {
    let mut entries: Vec<_> = fs::read_dir(from)
        .map_err(|e| output_error(to, e))?
        .map(|e| e.map(|e| e.path()))
        .collect::<Result<_, _>>()
        .map_err(|e| output_error(to, e))?;
    entries.sort();
    for src in entries {
        if src == kept {
            continue;
        }
        let name = src.file_name().expect("a folder entry");
        let dest = to.join(name);
        match (src.is_dir(), fs::metadata(&dest)) {
            (_, Err(_)) => {}
            (true, Ok(m)) if m.is_dir() => {
                merge(&src, &dest, kept, steps)?;
                continue;
            }
            (false, Ok(m)) if m.is_file() => {
                fs::create_dir_all(kept).map_err(|e| output_error(&dest, e))?;
                let aside = kept.join(steps.len().to_string());
                fs::rename(&dest, &aside).map_err(|e| output_error(&dest, e))?;
                steps.push(Step::Kept { dest: dest.clone(), kept: aside });
            }
            (true, Ok(_)) => return Err(output_error(&dest, "is a file where a folder is needed")),
            (false, Ok(_)) => return Err(output_error(&dest, "is in the way (not a file)")),
        }
        fs::rename(&src, &dest).map_err(|e| output_error(&dest, e))?;
        steps.push(Step::Moved { from: src, to: dest });
    }
    Ok(())
}

impl Drop for Staged {
    /// Removes the temporary folders (after a commit: what it set aside).
    fn drop(&mut self) {
        let mut guard = live();
        for temp in self.temps.values() {
            let _ = fs::remove_dir_all(temp);
            guard.retain(|t| t != temp);
        }
    }
}

/// Checks that files can be written below `folder` (created if missing) without creating or
/// changing anything that stays: the nearest folder of it that exists takes a temporary folder.
pub fn check_writable(folder: &Path) -> Result<(), Error> {
    let folder = normalise(folder)?;
    let base = nearest_folder(&folder, &folder)?;
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let probe = base.join(format!(".wangfab-{}-{n}.tmp", std::process::id()));
    fs::create_dir(&probe).map_err(|e| output_error(&folder, e))?;
    let _ = fs::remove_dir(&probe);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn listing(dir: &Path) -> Vec<String> {
        let mut all = Vec::new();
        let mut stack = vec![dir.to_path_buf()];
        while let Some(d) = stack.pop() {
            for e in fs::read_dir(&d).unwrap() {
                let p = e.unwrap().path();
                let rel = p.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
                if p.is_dir() {
                    stack.push(p);
                    all.push(format!("{rel}/"));
                } else {
                    all.push(format!("{rel}={}", fs::read_to_string(&p).unwrap_or_default()));
                }
            }
        }
        all.sort();
        all
    }

    #[test]
    fn any_folder_that_can_take_files_is_writable_and_nothing_stays() {
        let root = tempfile::tempdir().unwrap();
        // Whatever the folder holds (once, a folder named like the probe made it look unwritable).
        fs::create_dir(root.path().join("probe")).unwrap();
        check_writable(root.path()).unwrap();
        check_writable(&root.path().join("new/deeper")).unwrap();
        fs::write(root.path().join("file"), "f").unwrap();
        assert!(check_writable(&root.path().join("file/below")).is_err());
        assert_eq!(listing(root.path()), ["file=f", "probe/"]);
    }

    #[test]
    fn a_new_folder_appears_whole_on_commit() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("a/b");
        let mut s = Staged::new();
        s.write(&out.join("x.txt"), b"1").unwrap();
        s.write(&out.join("sub/y.txt"), b"2").unwrap();
        assert!(!root.path().join("a").exists());
        s.commit().unwrap();
        assert_eq!(listing(root.path()), ["a/", "a/b/", "a/b/sub/", "a/b/sub/y.txt=2", "a/b/x.txt=1"]);
    }

    #[test]
    fn an_existing_folder_gets_its_files_replaced_and_keeps_the_others() {
        let root = tempfile::tempdir().unwrap();
        fs::write(root.path().join("x.txt"), "old").unwrap();
        fs::write(root.path().join("keep.txt"), "k").unwrap();
        let mut s = Staged::new();
        s.write(&root.path().join("x.txt"), b"new").unwrap();
        s.write(&root.path().join("d/y.txt"), b"y").unwrap();
        s.commit().unwrap();
        assert_eq!(listing(root.path()), ["d/", "d/y.txt=y", "keep.txt=k", "x.txt=new"]);
    }

    #[test]
    fn dropping_or_failing_leaves_everything_as_it_was() {
        let root = tempfile::tempdir().unwrap();
        fs::write(root.path().join("a.txt"), "old").unwrap();
        fs::create_dir_all(root.path().join("c.txt/k")).unwrap();
        let before = listing(root.path());
        {
            let mut s = Staged::new();
            s.write(&root.path().join("a.txt"), b"new").unwrap();
            s.write(&root.path().join("new/b.txt"), b"b").unwrap();
        }
        assert_eq!(listing(root.path()), before);
        let mut s = Staged::new();
        s.write(&root.path().join("a.txt"), b"new").unwrap();
        assert!(s.write(&root.path().join("c.txt"), b"c").unwrap_err().to_string().contains("is a folder"));
        drop(s);
        assert_eq!(listing(root.path()), before);
    }

    #[test]
    fn a_commit_that_fails_part_way_is_rolled_back() {
        let root = tempfile::tempdir().unwrap();
        fs::write(root.path().join("a.txt"), "old").unwrap();
        let mut s = Staged::new();
        s.write(&root.path().join("a.txt"), b"new").unwrap();
        s.write(&root.path().join("b.txt"), b"b").unwrap();
        s.write(&root.path().join("z/c.txt"), b"c").unwrap();
        // Between staging and commit, a folder appears where a file goes.
        fs::create_dir_all(root.path().join("b.txt/k")).unwrap();
        let mut before = listing(root.path());
        before.retain(|e| !e.starts_with(".wangfab-"));
        assert!(s.commit().is_err());
        assert_eq!(listing(root.path()), before);
    }

    #[test]
    fn duplicate_and_case_colliding_names_are_refused() {
        let root = tempfile::tempdir().unwrap();
        let mut s = Staged::new();
        s.write(&root.path().join("t/x_y.svg"), b"1").unwrap();
        assert!(s.write(&root.path().join("t/x_y.svg"), b"2").is_err());
        assert!(s.write(&root.path().join("t/../t/X_Y.svg"), b"3").is_err());
    }
}
