//! Every integration test of this crate, in one test binary (docs/TESTING.md, "One test
//! binary per crate"): each file below stays a test file of its own, and compiles as a module
//! here, so the crate's tests link once. `cargo test -p <crate> --test suite <file>::` runs one
//! file's tests. A new file in tests/ must be added here: `crates/hrc/tests/test_binaries.rs`
//! fails on a file that no test target compiles.

// Test files keep their own `mod common;` (as when each was a binary of its own), so the
// helpers compile once per file that uses them.
#![allow(clippy::duplicate_mod)]

#[path = "check_run.rs"]
mod check_run;
#[path = "cli.rs"]
mod cli;
#[path = "fuzz.rs"]
mod fuzz;
#[path = "harden.rs"]
mod harden;
#[path = "harden_memory.rs"]
mod harden_memory;
#[path = "mismatch.rs"]
mod mismatch;
#[path = "plan_memory.rs"]
mod plan_memory;
#[path = "robot_gravity_offline.rs"]
mod robot_gravity_offline;
#[path = "robot_trees.rs"]
mod robot_trees;
#[path = "schema.rs"]
mod schema;
#[path = "shipped.rs"]
mod shipped;
#[path = "sweep_merge.rs"]
mod sweep_merge;
