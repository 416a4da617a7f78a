//! Recently opened files, one path a line in `$XDG_CONFIG_HOME/wangfab/recent` (or
//! `~/.config/wangfab/recent`); a file that cannot be read or written is simply no history.

use std::path::{Path, PathBuf};

const KEEP: usize = 10;

pub struct Recent {
    file: Option<PathBuf>,
    pub paths: Vec<PathBuf>,
}

impl Recent {
    /// The usual place of the history.
    pub fn default_file() -> Option<PathBuf> {
        let dir = std::env::var_os("XDG_CONFIG_HOME")
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| Path::new(&h).join(".config")));
        dir.map(|d| d.join("wangfab").join("recent"))
    }

    /// The history kept in `file` (None: kept in memory only, as in tests).
    pub fn at(file: Option<PathBuf>) -> Recent {
        let paths = file
            .as_ref()
            .and_then(|f| std::fs::read_to_string(f).ok())
            .map(|t| t.lines().filter(|l| !l.is_empty()).map(PathBuf::from).take(KEEP).collect())
            .unwrap_or_default();
        Recent { file, paths }
    }

    /// Puts `path` first and saves.
    pub fn add(&mut self, path: &Path) {
        let path = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
        self.paths.retain(|p| *p != path);
        self.paths.insert(0, path);
        self.paths.truncate(KEEP);
        if let Some(f) = &self.file {
            let text: String = self.paths.iter().map(|p| format!("{}\n", p.display())).collect();
            // Best effort: a read-only home only loses the history.
            let _ = f.parent().map(std::fs::create_dir_all);
            let _ = std::fs::write(f, text);
        }
    }
}
