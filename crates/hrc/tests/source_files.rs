//! The `.rs` files under a folder, for the tests that scan the sources (`joint_names.rs`,
//! `module_graph.rs`, `test_binaries.rs`).

use std::path::{Path, PathBuf};

/// Appends the `.rs` files under `dir`, recursively, in path order.
pub fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}
