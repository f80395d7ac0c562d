//! Staging files: unique names, a process-wide registry of the live ones, and their removal on
//! every exit path (drop, error, SIGINT/SIGTERM).

use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard, Once};

/// Suffix of every staging file (`.<name>.<pid>-<n>.hrc-tmp`).
pub const STAGING_SUFFIX: &str = ".hrc-tmp";

/// The staging files this process has created and not yet renamed or removed. Creating, renaming
/// and the signal cleanup all hold this lock, so a signal never lands between "created" and
/// "registered", nor in the middle of a commit.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static COUNTER: AtomicU64 = AtomicU64::new(0);
static SIGNALS: Once = Once::new();

pub(crate) fn live() -> MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock().unwrap_or_else(|p| p.into_inner())
}

/// An `io::Error` whose message starts with `path`.
pub(crate) fn at(path: &Path, e: io::Error) -> io::Error {
    io::Error::new(e.kind(), format!("{}: {e}", path.display()))
}

/// Creates a new, uniquely named staging file for `name` in `dir` (`create_new`, so two runs, or
/// two threads, never share one) and registers it for cleanup.
pub(crate) fn create(dir: &Path, name: &str) -> io::Result<(PathBuf, File)> {
    create_locked(&mut live(), dir, name)
}

/// [`create`] with the registry already held.
pub(crate) fn create_locked(
    live: &mut Vec<PathBuf>,
    dir: &Path,
    name: &str,
) -> io::Result<(PathBuf, File)> {
    loop {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = dir.join(format!(
            ".{name}.{}-{n}{STAGING_SUFFIX}",
            std::process::id()
        ));
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => {
                live.push(tmp.clone());
                return Ok((tmp, f));
            }
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(at(&tmp, e)),
        }
    }
}

/// Removes `tmp` from the registry (after it was renamed into place or deleted).
pub(crate) fn forget(live: &mut Vec<PathBuf>, tmp: &Path) {
    live.retain(|p| p != tmp);
}

/// Deletes the staging file `tmp` and forgets it.
pub(crate) fn discard(tmp: &Path) {
    let mut live = live();
    let _ = fs::remove_file(tmp);
    forget(&mut live, tmp);
}

/// Deletes every live staging file of this process; returns how many were registered.
pub fn remove_all_staging() -> usize {
    let mut live = live();
    let n = live.len();
    for p in live.drain(..) {
        let _ = fs::remove_file(p);
    }
    n
}

/// Installs (once) a SIGINT/SIGTERM handler that deletes every live staging file and then exits
/// with `128 + signal` (130, 143), as a shell reports a death by that signal. The handler itself
/// only sets signal-hook's flag; the cleanup runs on a background thread, under the registry lock,
/// so it waits for a commit in progress to finish (no half-renamed result set).
pub fn install_signal_cleanup() -> io::Result<()> {
    let mut result = Ok(());
    SIGNALS.call_once(|| {
        use signal_hook::consts::{SIGINT, SIGTERM};
        match signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) {
            Ok(mut signals) => {
                std::thread::spawn(move || {
                    if let Some(sig) = signals.forever().next() {
                        // Exit while holding the registry: no new staging file can appear.
                        let mut live = live();
                        for p in live.drain(..) {
                            let _ = fs::remove_file(p);
                        }
                        std::process::exit(128 + sig);
                    }
                });
            }
            Err(e) => result = Err(e),
        }
    });
    result
}

/// Writes `path` atomically: `contents` go to a unique staging file in the same folder, are synced,
/// and the file is renamed onto `path` (atomic on one file system). On any error (disk full
/// included) the staging file is removed and `path` is untouched. This writes one file and does not
/// take the folder's lock or manifest; a result set uses [`crate::Staged`].
pub fn write_file_atomic(path: &Path, contents: &[u8]) -> io::Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| at(path, io::Error::other("not a file name")))?;
    fs::create_dir_all(dir).map_err(|e| at(dir, e))?;
    let (tmp, mut f) = create(dir, name)?;
    let written = f
        .write_all(contents)
        .and_then(|()| f.sync_all())
        .map_err(|e| at(&tmp, e));
    drop(f);
    if let Err(e) = written {
        discard(&tmp);
        return Err(e);
    }
    let mut live = live();
    let renamed = fs::rename(&tmp, path).map_err(|e| at(path, e));
    if renamed.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    forget(&mut live, &tmp);
    renamed
}
