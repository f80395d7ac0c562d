//! # hrc-io
//!
//! The one place where hrc writes result files. Atomic output: every file is written to a temporary name in the target folder and renamed into place
//! only when complete, so that a failed run never leaves a half-written file that looks complete.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// A set of files written together: each is staged as `.<name>.tmp` and renamed on [`Staged::commit`].
/// Dropping without committing removes the staged files.
pub struct Staged {
    dir: PathBuf,
    files: Vec<(PathBuf, PathBuf)>,
    committed: bool,
}

impl Staged {
    /// Creates `dir` (and parents) if needed.
    pub fn new(dir: &Path) -> io::Result<Self> {
        fs::create_dir_all(dir)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            files: Vec::new(),
            committed: false,
        })
    }

    /// Stages `name` with `contents`.
    pub fn write(&mut self, name: &str, contents: &[u8]) -> io::Result<()> {
        let tmp = self.dir.join(format!(".{name}.tmp"));
        let mut f = fs::File::create(&tmp)?;
        f.write_all(contents)?;
        f.sync_data().ok();
        self.files.push((tmp, self.dir.join(name)));
        Ok(())
    }

    /// Stages `name` with `value` as pretty-printed JSON.
    pub fn write_json(&mut self, name: &str, value: &serde_json::Value) -> io::Result<()> {
        let text = serde_json::to_string_pretty(value).map_err(io::Error::other)?;
        self.write(name, text.as_bytes())
    }

    /// Renames every staged file into place.
    pub fn commit(mut self) -> io::Result<Vec<PathBuf>> {
        let mut out = Vec::new();
        for (tmp, dst) in &self.files {
            fs::rename(tmp, dst)?;
            out.push(dst.clone());
        }
        self.committed = true;
        Ok(out)
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            for (tmp, _) in &self.files {
                let _ = fs::remove_file(tmp);
            }
        }
    }
}
