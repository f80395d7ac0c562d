//! Every integration test of this crate, in one test binary (docs/TESTING.md, "One test
//! binary per crate"): each file below stays a test file of its own, and compiles as a module
//! here, so the crate's tests link once. `cargo test -p <crate> --test suite <file>::` runs one
//! file's tests. A new file in tests/ must be added here: `crates/hrc/tests/test_binaries.rs`
//! fails on a file that no test target compiles.

// Test files keep their own `mod common;` (as when each was a binary of its own), so the
// helpers compile once per file that uses them.
#![allow(clippy::duplicate_mod)]

#[path = "bad_robots.rs"]
mod bad_robots;
#[path = "batch.rs"]
mod batch;
#[path = "energy.rs"]
mod energy;
#[path = "errors.rs"]
mod errors;
#[path = "ik_numeric.rs"]
mod ik_numeric;
#[path = "no_alloc.rs"]
mod no_alloc;
#[path = "pinocchio.rs"]
mod pinocchio;
#[path = "pinocchio_trees.rs"]
mod pinocchio_trees;
#[path = "planar2.rs"]
mod planar2;
#[path = "properties.rs"]
mod properties;
#[path = "redundancy.rs"]
mod redundancy;
#[path = "redundancy_chunks.rs"]
mod redundancy_chunks;
#[path = "scaling_models.rs"]
mod scaling_models;
