//! Every integration test of this crate, in one test binary (docs/TESTING.md, "One test
//! binary per crate"): each file below stays a test file of its own, and compiles as a module
//! here, so the crate's tests link once. `cargo test -p <crate> --test suite <file>::` runs one
//! file's tests. A new file in tests/ must be added here: `crates/hrc/tests/test_binaries.rs`
//! fails on a file that no test target compiles.

#[path = "float_text.rs"]
mod float_text;
#[path = "set.rs"]
mod set;
