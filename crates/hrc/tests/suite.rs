//! Every integration test of this crate, in one test binary (docs/TESTING.md, "One test
//! binary per crate"): each file below stays a test file of its own, and compiles as a module
//! here, so the crate's tests link once. `cargo test -p <crate> --test suite <file>::` runs one
//! file's tests. A new file in tests/ must be added here: `crates/hrc/tests/test_binaries.rs`
//! fails on a file that no test target compiles.

// Test files keep their own `mod common;` (as when each was a binary of its own), so the
// helpers compile once per file that uses them.
#![allow(clippy::duplicate_mod)]

#[path = "api.rs"]
mod api;
#[path = "budget.rs"]
mod budget;
#[path = "column_names.rs"]
mod column_names;
#[path = "divergence.rs"]
mod divergence;
#[path = "joint_names.rs"]
mod joint_names;
#[path = "mcap_bag.rs"]
mod mcap_bag;
#[path = "module_graph.rs"]
mod module_graph;
#[path = "mujoco_online.rs"]
mod mujoco_online;
#[path = "online_figures.rs"]
mod online_figures;
#[path = "public_paths.rs"]
mod public_paths;
#[path = "resolved.rs"]
mod resolved;
#[path = "safety.rs"]
mod safety;
#[path = "schema.rs"]
mod schema;
#[path = "schema_bounds.rs"]
mod schema_bounds;
#[path = "source_files.rs"]
mod source_files;
#[path = "test_binaries.rs"]
mod test_binaries;
#[path = "viewer_trace.rs"]
mod viewer_trace;
