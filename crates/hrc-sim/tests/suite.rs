//! Every integration test of this crate, in one test binary (docs/TESTING.md, "One test
//! binary per crate"): each file below stays a test file of its own, and compiles as a module
//! here, so the crate's tests link once. `cargo test -p <crate> --test suite <file>::` runs one
//! file's tests. A new file in tests/ must be added here: `crates/hrc/tests/test_binaries.rs`
//! fails on a file that no test target compiles.

// Test files keep their own `mod common;` (as when each was a binary of its own), so the
// helpers compile once per file that uses them.
#![allow(clippy::duplicate_mod)]

#[path = "claims.rs"]
mod claims;
#[path = "experiments.rs"]
mod experiments;
#[path = "faithful.rs"]
mod faithful;
#[path = "loop_parts.rs"]
mod loop_parts;
#[path = "plan_tracking.rs"]
mod plan_tracking;
#[path = "redundant_knots.rs"]
mod redundant_knots;
#[path = "reference.rs"]
mod reference;
#[path = "stream.rs"]
mod stream;
