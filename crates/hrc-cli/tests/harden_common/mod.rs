//! Helpers shared by the hardening tests (`harden.rs`, `harden_memory.rs`).
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

pub const HRC: &str = env!("CARGO_BIN_EXE_hrc");

/// Runs `hrc args` in `dir`, killing it after `limit`; `None` on a timeout.
pub fn hrc_within(dir: &Path, args: &[&str], limit: Duration) -> Option<Output> {
    let mut child = Command::new(HRC)
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn hrc");
    let start = Instant::now();
    loop {
        if child.try_wait().expect("wait").is_some() {
            return Some(child.wait_with_output().expect("output"));
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// The paper scenario as written by `hrc init`.
pub fn paper_toml(dir: &Path) -> String {
    let o = hrc_within(
        dir,
        &["init", "paper.toml", "--force", "-q"],
        Duration::from_secs(10),
    )
    .expect("init");
    assert!(o.status.success());
    std::fs::read_to_string(dir.join("paper.toml")).unwrap()
}

/// `text` with the first line starting with `key =` after `[section]` replaced by `line`.
pub fn replace_key(text: &str, section: &str, key: &str, line: &str) -> String {
    let mut in_section = false;
    let mut done = false;
    let out: Vec<String> = text
        .lines()
        .map(|l| {
            if l.starts_with('[') {
                in_section = l.trim() == format!("[{section}]");
            }
            if in_section && !done && l.starts_with(&format!("{key} =")) {
                done = true;
                line.to_string()
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(done, "no {section}.{key}");
    out.join("\n")
}

pub fn staging_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|rd| {
            rd.map(|e| e.unwrap().file_name().into_string().unwrap())
                .filter(|n| n.ends_with(".hrc-tmp"))
                .collect()
        })
        .unwrap_or_default()
}
