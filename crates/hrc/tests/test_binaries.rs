//! Every file in a crate's `tests/` is compiled by a test target (docs/TESTING.md, "One test
//! binary per crate"): a crate with `autotests = false` lists its test files as `#[path]` modules of
//! `tests/suite.rs`, and a file added to `tests/` but not to the suite would silently never run.

use crate::source_files::rust_files;
use std::path::Path;

/// The `#[path = "..."]` files of a suite, and the `mod x;` helpers that test files include.
fn compiled_files(tests: &Path) -> Vec<String> {
    let suite = std::fs::read_to_string(tests.join("suite.rs")).unwrap_or_default();
    let mut files: Vec<String> = suite
        .lines()
        .filter_map(|l| l.trim().strip_prefix("#[path = \""))
        .filter_map(|l| l.strip_suffix("\"]"))
        .map(String::from)
        .collect();
    let included: Vec<String> = files
        .iter()
        .filter_map(|f| std::fs::read_to_string(tests.join(f)).ok())
        .flat_map(|text| {
            text.lines()
                .filter_map(|l| l.strip_prefix("mod "))
                .filter_map(|l| l.strip_suffix(';'))
                .map(|m| format!("{m}.rs"))
                .collect::<Vec<_>>()
        })
        .collect();
    files.extend(included);
    files
}

#[test]
fn every_test_file_is_compiled_by_a_test_target() {
    let crates = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut missing = Vec::new();
    let mut suites = 0;
    for entry in std::fs::read_dir(&crates).unwrap() {
        let dir = entry.unwrap().path();
        let Ok(toml) = std::fs::read_to_string(dir.join("Cargo.toml")) else {
            continue;
        };
        if !toml.contains("autotests = false") {
            continue;
        }
        let tests = dir.join("tests");
        if !tests.join("suite.rs").exists() {
            continue;
        }
        suites += 1;
        let compiled = compiled_files(&tests);
        for f in std::fs::read_dir(&tests).unwrap() {
            let name = f.unwrap().file_name().to_string_lossy().into_owned();
            if name.ends_with(".rs") && name != "suite.rs" && !compiled.contains(&name) {
                missing.push(format!(
                    "{}/tests/{name}",
                    dir.file_name().unwrap().to_string_lossy()
                ));
            }
        }
    }
    assert!(suites >= 10, "found {suites} crates with a test suite");
    assert!(
        missing.is_empty(),
        "test files that no test target compiles (add them to tests/suite.rs): {missing:?}"
    );
}

/// A crate whose library or binary sets `test = false` (docs/TESTING.md, "CI build cost": no
/// empty test harness) has no unit test in its sources: one added there would never run.
#[test]
fn no_unit_test_hides_in_a_target_that_cargo_test_skips() {
    let crates = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let (mut checked, mut hidden) = (0, Vec::new());
    for entry in std::fs::read_dir(&crates).unwrap() {
        let dir = entry.unwrap().path();
        let Ok(toml) = std::fs::read_to_string(dir.join("Cargo.toml")) else {
            continue;
        };
        if !toml.lines().any(|l| l.trim() == "test = false") {
            continue;
        }
        checked += 1;
        let mut files = Vec::new();
        rust_files(&dir.join("src"), &mut files);
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap();
            if text.contains("#[cfg(test)]") || text.contains("#[test]") {
                hidden.push(f.display().to_string());
            }
        }
    }
    // hrc, hrc-ffi, hrc-io, hrc-ros-node and hrc-cli set it today.
    assert!(checked >= 5, "found {checked} crates with test = false");
    assert!(
        hidden.is_empty(),
        "unit tests that cargo test never runs: {hidden:?}"
    );
}
