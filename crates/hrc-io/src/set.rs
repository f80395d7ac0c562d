//! A result set: the files one command writes into one output folder, under the folder's lock,
//! committed as a whole, replacing the previous result set.

use std::collections::BTreeSet;
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::staging::{at, create, discard, forget, live};

/// The advisory lock file of an output folder (empty; it stays, removing it would race).
pub const LOCK_FILE: &str = ".hrc-lock";
/// The list of files the last committed result set wrote (one name a line).
pub const MANIFEST_FILE: &str = ".hrc-manifest";
/// Environment variable: seconds to wait for another process's lock on the folder (default 600).
pub const LOCK_WAIT_ENV: &str = "HRC_LOCK_WAIT_S";

/// Checks that `name` is a plain file name: not empty, no `/`, `\` or NUL, not starting with `.`
/// (hidden names are reserved for staging, lock and manifest files).
pub fn check_file_name(name: &str) -> io::Result<()> {
    let bad = name.is_empty() || name.contains(['/', '\\', '\0']) || name.starts_with('.');
    if bad {
        Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("`{name}` is not a plain file name (no `/`, `\\`, not starting with `.`)"),
        ))
    } else {
        Ok(())
    }
}

struct Entry {
    name: String,
    tmp: PathBuf,
    finished: Arc<AtomicBool>,
}

/// The files of one result set, staged in the target folder under unique names and renamed into
/// place together by [`Staged::commit`].
///
/// - **Lock.** [`Staged::new`] takes an exclusive advisory lock on `<dir>/.hrc-lock`
///   (`File::try_lock`, i.e. `flock`) and holds it until the set is committed or dropped. A second
///   process writing into the same folder waits for it (up to `HRC_LOCK_WAIT_S` seconds, default
///   600), then refuses with a message naming the folder. So two runs never interleave: the folder
///   holds the files of the one that committed last.
/// - **Replacement.** On commit, the files listed in the folder's `.hrc-manifest` (those the
///   previous result set wrote) that this set does not write are removed, and the manifest is
///   rewritten. No stale `summary.json` or `report.html` is left beside new results, and a file hrc
///   did not write (not in the manifest) is never deleted. A set opened with [`Staged::with_set`]
///   keeps the previous set's files when it has the same id (the shards of one sweep).
/// - **Cleanup.** Dropping an uncommitted set removes its staging files (every error path returns
///   through a drop, disk full included); [`crate::install_signal_cleanup`] removes them on
///   SIGINT/SIGTERM.
pub struct Staged {
    dir: PathBuf,
    set: Option<String>,
    files: Vec<Entry>,
    committed: bool,
    _lock: File,
}

/// A staged file written as a stream (rows as they are computed). Call [`StagedWriter::finish`]
/// before [`Staged::commit`], which refuses a set with an unfinished writer.
pub struct StagedWriter {
    inner: BufWriter<File>,
    tmp: PathBuf,
    finished: Arc<AtomicBool>,
}

impl Write for StagedWriter {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.inner.write(buf).map_err(|e| at(&self.tmp, e))
    }
    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush().map_err(|e| at(&self.tmp, e))
    }
}

impl StagedWriter {
    /// Flushes and syncs the file; it is then ready to be committed.
    pub fn finish(self) -> io::Result<()> {
        let f = self
            .inner
            .into_inner()
            .map_err(|e| at(&self.tmp, e.into_error()))?;
        f.sync_all().map_err(|e| at(&self.tmp, e))?;
        self.finished.store(true, Ordering::Release);
        Ok(())
    }
}

fn lock_folder(dir: &Path) -> io::Result<File> {
    let path = dir.join(LOCK_FILE);
    let f = OpenOptions::new()
        .create(true)
        .truncate(false)
        .read(true)
        .write(true)
        .open(&path)
        .map_err(|e| at(&path, e))?;
    let wait = std::env::var(LOCK_WAIT_ENV)
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s >= 0.0)
        .unwrap_or(600.0);
    let start = Instant::now();
    loop {
        match f.try_lock() {
            Ok(()) => return Ok(f),
            Err(fs::TryLockError::WouldBlock) => {
                if start.elapsed().as_secs_f64() >= wait {
                    return Err(io::Error::new(
                        io::ErrorKind::WouldBlock,
                        format!(
                            "{}: another hrc process is writing into this folder (lock {} held for {wait} s, see {LOCK_WAIT_ENV}); wait for it or choose another output folder",
                            dir.display(),
                            path.display()
                        ),
                    ));
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            Err(fs::TryLockError::Error(e)) => return Err(at(&path, e)),
        }
    }
}

/// The previous result set of `dir`: its id and file names (invalid lines are skipped).
fn read_manifest(dir: &Path) -> (Option<String>, BTreeSet<String>) {
    let Ok(text) = fs::read_to_string(dir.join(MANIFEST_FILE)) else {
        return (None, BTreeSet::new());
    };
    let mut set = None;
    let mut names = BTreeSet::new();
    for line in text.lines() {
        if let Some(id) = line.strip_prefix("set ") {
            set = Some(id.to_string());
        } else if !line.starts_with('#') && check_file_name(line).is_ok() {
            names.insert(line.to_string());
        }
    }
    (set, names)
}

impl Staged {
    /// Opens a result set in `dir` (created if needed) that replaces the folder's previous one;
    /// waits for the folder's lock.
    pub fn new(dir: &Path) -> io::Result<Self> {
        Self::open(dir, None)
    }

    /// Like [`Staged::new`], but files of a previous set with the same `set` id are kept (e.g. the
    /// shards of one sweep, written by separate processes).
    pub fn with_set(dir: &Path, set: &str) -> io::Result<Self> {
        Self::open(dir, Some(set.replace('\n', " ")))
    }

    fn open(dir: &Path, set: Option<String>) -> io::Result<Self> {
        fs::create_dir_all(dir).map_err(|e| at(dir, e))?;
        let lock = lock_folder(dir)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            set,
            files: Vec::new(),
            committed: false,
            _lock: lock,
        })
    }

    fn stage(&mut self, name: &str) -> io::Result<(File, PathBuf, Arc<AtomicBool>)> {
        check_file_name(name)?;
        if self.files.iter().any(|e| e.name == name) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("`{name}` is staged twice"),
            ));
        }
        let (tmp, f) = create(&self.dir, name)?;
        let finished = Arc::new(AtomicBool::new(false));
        self.files.push(Entry {
            name: name.to_string(),
            tmp: tmp.clone(),
            finished: finished.clone(),
        });
        Ok((f, tmp, finished))
    }

    /// Stages `name` (a plain file name) with `contents`, written and synced now.
    pub fn write(&mut self, name: &str, contents: &[u8]) -> io::Result<()> {
        let (mut f, tmp, finished) = self.stage(name)?;
        f.write_all(contents)
            .and_then(|()| f.sync_all())
            .map_err(|e| at(&tmp, e))?;
        finished.store(true, Ordering::Release);
        Ok(())
    }

    /// Stages `name` with `value` as pretty-printed JSON.
    pub fn write_json(&mut self, name: &str, value: &serde_json::Value) -> io::Result<()> {
        let text = serde_json::to_string_pretty(value).map_err(io::Error::other)?;
        self.write(name, text.as_bytes())
    }

    /// Stages `name` as a stream: the returned writer is buffered; finish it before committing.
    pub fn create(&mut self, name: &str) -> io::Result<StagedWriter> {
        let (f, tmp, finished) = self.stage(name)?;
        Ok(StagedWriter {
            inner: BufWriter::with_capacity(1 << 16, f),
            tmp,
            finished,
        })
    }

    /// Takes `name` out of the set (its staging file is deleted); a no-op for a name not staged.
    pub fn remove(&mut self, name: &str) {
        if let Some(i) = self.files.iter().position(|e| e.name == name) {
            let e = self.files.remove(i);
            discard(&e.tmp);
        }
    }

    /// Commits the set: removes the previous set's files that this one does not write, renames every
    /// staged file into place and rewrites the manifest; returns the final paths. Holds the staging
    /// registry throughout, so a signal's cleanup waits until the set is complete.
    pub fn commit(mut self) -> io::Result<Vec<PathBuf>> {
        if let Some(e) = self
            .files
            .iter()
            .find(|e| !e.finished.load(Ordering::Acquire))
        {
            return Err(io::Error::other(format!(
                "{}: staged file `{}` was not finished",
                self.dir.display(),
                e.name
            )));
        }
        let (old_set, old_names) = read_manifest(&self.dir);
        let ours: BTreeSet<String> = self.files.iter().map(|e| e.name.clone()).collect();
        let keep_old = self.set.is_some() && old_set == self.set;
        let mut manifest = String::from(
            "# hrc result set: files written by hrc, removed when another result set replaces this one\n",
        );
        if let Some(id) = &self.set {
            manifest.push_str(&format!("set {id}\n"));
        }
        let listed: BTreeSet<&String> = if keep_old {
            ours.iter().chain(old_names.iter()).collect()
        } else {
            ours.iter().collect()
        };
        for n in listed {
            manifest.push_str(n);
            manifest.push('\n');
        }
        let (mtmp, mut mf) = create(&self.dir, MANIFEST_FILE.trim_start_matches('.'))?;
        let staged_manifest = mf
            .write_all(manifest.as_bytes())
            .and_then(|()| mf.sync_all());
        drop(mf);
        if let Err(e) = staged_manifest {
            discard(&mtmp);
            return Err(at(&mtmp, e));
        }
        let mut live = live();
        let result = (|| -> io::Result<()> {
            if !keep_old {
                for stale in old_names.difference(&ours) {
                    let p = self.dir.join(stale);
                    if fs::symlink_metadata(&p).is_ok_and(|m| m.is_file()) {
                        fs::remove_file(&p).map_err(|e| at(&p, e))?;
                    }
                }
            }
            for e in &self.files {
                let dst = self.dir.join(&e.name);
                fs::rename(&e.tmp, &dst).map_err(|err| at(&dst, err))?;
                forget(&mut live, &e.tmp);
            }
            let dst = self.dir.join(MANIFEST_FILE);
            fs::rename(&mtmp, &dst).map_err(|err| at(&dst, err))?;
            forget(&mut live, &mtmp);
            Ok(())
        })();
        if result.is_err() {
            let _ = fs::remove_file(&mtmp);
            forget(&mut live, &mtmp);
            for e in &self.files {
                let _ = fs::remove_file(&e.tmp);
                forget(&mut live, &e.tmp);
            }
        }
        drop(live);
        result?;
        if let Ok(d) = File::open(&self.dir) {
            let _ = d.sync_all();
        }
        self.committed = true;
        Ok(self.files.iter().map(|e| self.dir.join(&e.name)).collect())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            for e in &self.files {
                discard(&e.tmp);
            }
        }
    }
}
