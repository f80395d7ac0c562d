//! One name for q̇ and q̈ (issue #25; docs/ARCHITECTURE.md, "One name for q̇ and q̈"): the Rust code
//! follows libfranka's `franka::RobotState` (`q`, `q_d`, `dq`, `dq_d`, `ddq_d`), so `dq`, `ddq`,
//! `dq_d`, `ddq_d`, `dq_ref`, `dq0`, never `qd`, `qdd`, `qd_d`, ….
//!
//! Scans every `crates/*/src/**/*.rs` and fails on a word one of whose `_`-separated parts is
//! `qd` or `qdd` (any case, digits allowed after it: `qd`, `qdd_max`, `x_qd`, `qd0`, `QD`): a
//! superset of the identifiers `\bqdd?(_\w+)?\b` and `\w+_qdd?\b`. In an identifier it always
//! fails; in a string literal or a comment it fails unless [`KEPT`] names it, with why (names of
//! the outside contracts: scenario keys, command-line flags, serialized field names).
//!
//! Every failure names the file, line and column, and a [`KEPT`] entry that no longer matches is
//! a failure too.

use std::path::{Path, PathBuf};

#[path = "module_graph/lexer.rs"]
mod lexer;
use crate::source_files::rust_files;
use lexer::strip;

/// A kept old name: the file (`*` for any), a snippet of the line that holds it, and why.
struct Kept {
    file: &'static str,
    snippet: &'static str,
    why: &'static str,
}

/// The old names kept on purpose, all in string literals or comments.
const KEPT: &[Kept] = &[
    Kept {
        file: "*",
        snippet: "sim.qd0",
        why: "the scenario key `[sim] qd0` (TOML files, JSON Schema, docs/SCENARIO.md)",
    },
    Kept {
        file: "crates/hrc-sim/src/settings.rs",
        snippet: r#"#[serde(rename = "qd0")]"#,
        why: "`SimSettings::dq0` reads and writes the scenario key `qd0`",
    },
    Kept {
        file: "crates/hrc-rt/src/config.rs",
        snippet: r#"#[serde(rename = "qd0")]"#,
        why: "the controller's `[sim]` reader accepts the scenario key `qd0`",
    },
    Kept {
        file: "crates/hrc-rt/src/config.rs",
        snippet: r#""qd0","#,
        why: "`SIMULATOR_SIM_KEYS` lists scenario keys",
    },
    Kept {
        file: "crates/hrc/src/robot_scenario.rs",
        snippet: "qd0 = {zeros}",
        why: "the scenario file `hrc init --robot` writes",
    },
    Kept {
        file: "crates/hrc-sim/src/online/sample.rs",
        snippet: r#"#[serde(rename = "qd")]"#,
        why: "`OnlineSample::dq` keeps its serialized name",
    },
    Kept {
        file: "crates/hrc-cli/src/main.rs",
        snippet: r#"long = "qd","#,
        why: "the flag `hrc dynamics --qd` (users' scripts, the Python and C door tests)",
    },
    Kept {
        file: "crates/hrc-cli/src/main.rs",
        snippet: r#"value_name = "QD","#,
        why: "`--qd <QD>` in `hrc dynamics --help`, as before",
    },
    Kept {
        file: "crates/hrc-cli/src/main.rs",
        snippet: r#"long = "qdd","#,
        why: "the flag `hrc dynamics --qdd`",
    },
    Kept {
        file: "crates/hrc-cli/src/main.rs",
        snippet: r#"value_name = "QDD","#,
        why: "`--qdd <QDD>` in `hrc dynamics --help`, as before",
    },
    Kept {
        file: "crates/hrc-cli/src/main.rs",
        snippet: "--qd 0,0 --qdd 0,0",
        why: "the example of `hrc dynamics --help`, with its flags",
    },
];

/// True for a word one of whose `_`-separated parts is `qd` or `qdd` with optional digits.
fn old_name(word: &str) -> bool {
    word.split('_').any(|part| {
        let p = part.to_ascii_lowercase();
        let rest = p
            .strip_prefix("qdd")
            .or_else(|| p.strip_prefix("qd"))
            .unwrap_or("x");
        rest.chars().all(|c| c.is_ascii_digit())
    })
}

/// The words of `line` (runs of ASCII letters, digits and `_`): char column (from 0) and word.
fn words(line: &[char]) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < line.len() {
        if line[i].is_ascii_alphanumeric() || line[i] == '_' {
            let start = i;
            while i < line.len() && (line[i].is_ascii_alphanumeric() || line[i] == '_') {
                i += 1;
            }
            out.push((start, line[start..i].iter().collect()));
        } else {
            i += 1;
        }
    }
    out
}

/// The index of the [`KEPT`] entry covering columns `[start, end)` of `line` in `file`.
fn kept_at(file: &str, line: &[char], start: usize, end: usize) -> Option<usize> {
    let text: String = line.iter().collect();
    KEPT.iter().position(|k| {
        (k.file == "*" || k.file == file)
            && text.match_indices(k.snippet).any(|(b, s)| {
                let from = text[..b].chars().count();
                from <= start && end <= from + s.chars().count()
            })
    })
}

/// The failures of one file's `text` (`file` relative to the workspace); marks the used entries.
fn problems(file: &str, text: &str, used: &mut [bool]) -> Vec<String> {
    let code = strip(text);
    let mut out = Vec::new();
    for (n, (line, code_line)) in text.lines().zip(code.lines()).enumerate() {
        let (line, code_line): (Vec<char>, Vec<char>) =
            (line.chars().collect(), code_line.chars().collect());
        for (col, word) in words(&line) {
            if !old_name(&word) {
                continue;
            }
            let in_code = code_line.get(col) == line.get(col);
            let at = format!("{file}:{}:{}", n + 1, col + 1);
            match (in_code, kept_at(file, &line, col, col + word.len())) {
                (true, _) => out.push(format!(
                    "{at}: identifier `{word}`: name q̇ `dq` and q̈ `ddq` (libfranka's RobotState)"
                )),
                (false, Some(k)) => used[k] = true,
                (false, None) => out.push(format!(
                    "{at}: `{word}` in a string or comment: rename it (`dq`, `ddq`), or add it to \
                     KEPT in crates/hrc/tests/joint_names.rs with the contract that keeps it"
                )),
            }
        }
    }
    out
}

#[test]
fn no_rust_source_names_the_joint_velocity_qd() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut files = Vec::new();
    let mut crates: Vec<PathBuf> = std::fs::read_dir(root.join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path().join("src"))
        .filter(|p| p.is_dir())
        .collect();
    crates.sort();
    for src in &crates {
        rust_files(src, &mut files);
    }
    assert!(files.len() > 100, "only {} source files found", files.len());
    let mut used = vec![false; KEPT.len()];
    let mut all = Vec::new();
    for f in &files {
        let rel = f
            .strip_prefix(&root)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let text = std::fs::read_to_string(f).unwrap();
        all.extend(problems(&rel, &text, &mut used));
    }
    for (k, _) in KEPT.iter().zip(&used).filter(|(_, u)| !**u) {
        all.push(format!(
            "KEPT entry {:?} in {} ({}) matches nothing any more: remove it",
            k.snippet, k.file, k.why
        ));
    }
    assert!(all.is_empty(), "{}", all.join("\n"));
}

#[test]
fn the_guard_names_file_line_and_column_and_keeps_only_listed_strings() {
    let mut used = vec![false; KEPT.len()];
    let text = "/// Velocity `qd`.\nfn f(x_qd: &[f64]) -> f64 {\n    let QDD_MAX = 1.0;\n    \
                let dq = x_qd[0]; // fine: dq, qdes, qdot\n    check(\"sim.qd0\", \"qdd\", dq)\n}\n";
    let p = problems("crates/x/src/a.rs", text, &mut used);
    let want = [
        "crates/x/src/a.rs:1:15: `qd` in a string or comment",
        "crates/x/src/a.rs:2:6: identifier `x_qd`",
        "crates/x/src/a.rs:3:9: identifier `QDD_MAX`",
        "crates/x/src/a.rs:4:14: identifier `x_qd`",
        "crates/x/src/a.rs:5:23: `qdd` in a string or comment",
    ];
    assert_eq!(p.len(), want.len(), "{p:#?}");
    for (got, w) in p.iter().zip(want) {
        assert!(got.starts_with(w), "{got}\nwanted {w}");
    }
    assert!(used[0], "`sim.qd0` is kept everywhere");
    assert!(!old_name("qdes") && !old_name("qdot") && !old_name("dq_d") && old_name("qd0"));
}
