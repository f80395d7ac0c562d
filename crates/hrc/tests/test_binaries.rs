//! Every file in a crate's `tests/` is compiled by a test target (docs/TESTING.md, "One test
//! binary per crate"): a crate with `autotests = false` lists its test files as `#[path]` modules of
//! `tests/suite.rs`, and a file added to `tests/` but not to the suite would silently never run.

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
