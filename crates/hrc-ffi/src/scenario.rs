//! Scenario handles: a parsed scenario file (`docs/SCENARIO.md`).

use std::ffi::c_char;
use std::path::Path;

use hrc_scenario::Scenario;

use crate::{emit, guard, non_null, string, Failure, HrcStatus};

/// An opaque, parsed scenario. Create with `hrc_scenario_from_file` or `hrc_scenario_from_toml`,
/// free with `hrc_scenario_free`. Read-only after creation: it may be shared between threads.
pub struct HrcScenario {
    pub(crate) scenario: Scenario,
}

fn scenario_failure(e: impl std::fmt::Display) -> Failure {
    Failure::new(HrcStatus::ErrScenario, e.to_string())
}

/// Reads the scenario file at `path` (UTF-8) and writes a new handle to `*out`.
///
/// Errors: `ERR_NULL` (`path` or `out`), `ERR_UTF8`, `ERR_SCENARIO` (unreadable file, TOML error,
/// invalid section; the message names file, line, column and key).
///
/// # Safety
/// `path` is NULL or a NUL-terminated string; `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn hrc_scenario_from_file(
    path: *const c_char,
    out: *mut *mut HrcScenario,
) -> HrcStatus {
    guard(|| {
        non_null(path, "path")?;
        non_null(out, "out")?;
        // SAFETY: non-NULL, NUL-terminated by contract.
        let p = unsafe { string(path, "path") }?;
        let scenario = Scenario::load(Path::new(p)).map_err(scenario_failure)?;
        // SAFETY: `out` is non-NULL and writable by contract.
        unsafe { emit(out, HrcScenario { scenario }) };
        Ok(HrcStatus::Ok)
    })
}

/// Parses scenario TOML text `toml` (UTF-8; messages call it `<memory>`) and writes a new handle to
/// `*out`. Errors as `hrc_scenario_from_file`.
///
/// # Safety
/// `toml` is NULL or a NUL-terminated string; `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn hrc_scenario_from_toml(
    toml: *const c_char,
    out: *mut *mut HrcScenario,
) -> HrcStatus {
    guard(|| {
        non_null(toml, "toml")?;
        non_null(out, "out")?;
        // SAFETY: non-NULL, NUL-terminated by contract.
        let text = unsafe { string(toml, "toml") }?;
        let scenario = Scenario::from_toml_str(text, "<memory>").map_err(scenario_failure)?;
        // SAFETY: `out` is non-NULL and writable by contract.
        unsafe { emit(out, HrcScenario { scenario }) };
        Ok(HrcStatus::Ok)
    })
}

/// Frees a scenario handle (NULL is a no-op). Handles made from it stay valid.
///
/// # Safety
/// `s` is NULL or a handle from `hrc_scenario_from_*` not freed before.
#[no_mangle]
pub unsafe extern "C" fn hrc_scenario_free(s: *mut HrcScenario) {
    if !s.is_null() {
        // SAFETY: a live handle from `Box::into_raw` by contract.
        let b = unsafe { Box::from_raw(s) };
        let _ = catch(move || drop(b));
    }
}

/// Runs a destructor without letting a panic cross the C boundary.
pub(crate) fn catch(f: impl FnOnce()) -> bool {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).is_ok()
}
