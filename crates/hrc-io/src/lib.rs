//! # hrc-io
//!
//! The one place where hrc writes result files.
//!
//! - [`Staged`]: a result set — the files one command writes into one output folder. Each file is
//!   staged under a unique hidden name in the target folder (`.<name>.<pid>-<n>.hrc-tmp`, created
//!   with `create_new`), the folder is locked (`.hrc-lock`, an advisory `flock`) from the first
//!   staged file to the commit, and the commit renames every file into place, removes the files of
//!   the previous result set listed in `.hrc-manifest` and rewrites that manifest. A second process
//!   writing into the same folder waits for the lock, so a folder never mixes two runs, and files
//!   hrc did not write are never touched.
//! - [`StagedWriter`]: a staged file written as a stream, for series too long to hold in memory.
//! - [`write_file_atomic`]: one file (e.g. `hrc init`'s scenario), atomically, without lock or
//!   manifest.
//! - [`install_signal_cleanup`]: on SIGINT/SIGTERM the live staging files are removed and the
//!   process exits with 130/143. Every other exit path (errors, disk full) removes them by drop.
//!
//! - [`push_f64`] and [`CsvRow`]: the text of the numbers in the result CSVs, exactly as Rust's
//!   `{}` writes an `f64`, without a `String` per number.
//!
//! A rename is atomic on one file system, so a final name never holds a half-written file.

mod budget;
mod float_text;
mod set;
mod staging;

pub use budget::{
    parse_size, read_memory_budget, BadBudgetEnv, BudgetSources, MemoryBudget, MemoryLimit,
    MemoryLimitKind, BUDGET_ENV,
};
pub use float_text::{push_f64, CsvRow};
pub use set::{check_file_name, Staged, StagedWriter, LOCK_FILE, LOCK_WAIT_ENV, MANIFEST_FILE};
pub use staging::{install_signal_cleanup, remove_all_staging, write_file_atomic, STAGING_SUFFIX};
