//! Hardening (issue #12): inputs that once hung, raced or panicked, run with a timeout.

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const HRC: &str = env!("CARGO_BIN_EXE_hrc");

/// Runs `hrc args` in `dir`, killing it after `limit`; `None` on a timeout.
fn hrc_within(dir: &Path, args: &[&str], limit: Duration) -> Option<Output> {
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
fn paper_toml(dir: &Path) -> String {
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
fn replace_key(text: &str, section: &str, key: &str, line: &str) -> String {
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

#[test]
fn extreme_magnitudes_finish_within_1_s_with_exit_2_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let paper = paper_toml(dir.path());
    for (section, key, line) in [
        ("impedance", "K", "K = [[1e200, 0.5], [0.0, 0.0]]"),
        ("impedance", "M", "M = [[1e-150, 0.0], [0.0, 1e-150]]"),
        ("human", "Kd", "Kd = 1e-320"),
        ("impedance", "K", "K = [[1e50, 0.5], [0.0, 0.0]]"),
    ] {
        let text = replace_key(&paper, section, key, line);
        std::fs::write(dir.path().join("s.toml"), text).unwrap();
        for cmd in ["check", "plan", "run", "compare"] {
            let args: Vec<&str> = if cmd == "check" {
                vec![cmd, "s.toml"]
            } else {
                vec![cmd, "s.toml", "--out", "o"]
            };
            let started = Instant::now();
            let o = hrc_within(dir.path(), &args, Duration::from_secs(10))
                .unwrap_or_else(|| panic!("`hrc {cmd}` with {line} hung"));
            let took = started.elapsed();
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(took < Duration::from_secs(1), "{cmd} {line}: {took:?}");
            assert_eq!(o.status.code(), Some(2), "{cmd} {line}: {err}");
            assert!(
                err.contains(&format!("{section}.{key}")) && err.contains("magnitude"),
                "{cmd} {line}: {err}"
            );
        }
    }
}
