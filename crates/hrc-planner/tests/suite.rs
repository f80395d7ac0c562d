//! Every integration test of this crate, in one test binary (docs/TESTING.md, "One test
//! binary per crate"): each file below stays a test file of its own, and compiles as a module
//! here, so the crate's tests link once. `cargo test -p <crate> --test suite <file>::` runs one
//! file's tests. A new file in tests/ must be added here: `crates/hrc/tests/test_binaries.rs`
//! fails on a file that no test target compiles.

// Test files keep their own `mod common;` (as when each was a binary of its own), so the
// helpers compile once per file that uses them.
#![allow(clippy::duplicate_mod)]

#[path = "errors.rs"]
mod errors;
#[path = "flop_floor.rs"]
mod flop_floor;
#[path = "online.rs"]
mod online;
#[path = "properties.rs"]
mod properties;
#[path = "reference.rs"]
mod reference;
#[path = "resweep.rs"]
mod resweep;
#[path = "resweep_sliced.rs"]
mod resweep_sliced;
