//! Hardening (issue #12): inputs that once hung, raced or panicked, run with a timeout.

mod harden_common;

use harden_common::*;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[test]
fn extreme_magnitudes_are_refused_with_exit_2_naming_the_key() {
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
            // Liveness bound only: each refusal takes about 10 ms here; 10 s is a margin of
            // about 1000x (the bound that caught the hangs this test was written for).
            let o = hrc_within(dir.path(), &args, Duration::from_secs(10))
                .unwrap_or_else(|| panic!("`hrc {cmd}` with {line} hung"));
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{cmd} {line}: {err}");
            assert!(
                err.contains(&format!("{section}.{key}")) && err.contains("magnitude"),
                "{cmd} {line}: {err}"
            );
        }
    }
}

#[test]
fn every_subcommand_into_a_closed_pipe_exits_0_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let paper = paper_toml(dir.path());
    let online = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/handover_change.toml"),
    )
    .unwrap();
    std::fs::write(dir.path().join("online.toml"), online).unwrap();
    let short = replace_key(&paper, "task", "tf", "tf = 2.0");
    std::fs::write(dir.path().join("short.toml"), short).unwrap();
    for args in [
        vec!["check", "paper.toml"],
        vec!["check", "paper.toml", "--format", "json"],
        vec!["plan", "short.toml", "--out", "o1"],
        vec!["run", "short.toml", "--out", "o2", "--no-report"],
        vec!["compare", "short.toml", "--out", "o3"],
        vec!["sweep", "online.toml", "--runs", "2", "--out", "o4"],
        vec!["init", "x.toml", "--force"],
        vec!["dynamics", "--robot", "planar2", "--q", "0.5,1"],
        vec!["--help"],
        vec!["--version"],
    ] {
        let mut child = Command::new(HRC)
            .args(&args)
            .current_dir(dir.path())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take()); // the reader closes at once
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn a_full_stdout_exits_1_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    paper_toml(dir.path());
    for args in [
        vec!["check", "paper.toml"],
        vec!["dynamics", "--robot", "planar2", "--q", "0.5,1"],
        vec!["--help"],
    ] {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let o = Command::new(HRC)
            .args(&args)
            .current_dir(dir.path())
            .stdout(full)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        // One error line, the last one (warnings about the scenario may come before it).
        let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("error")).collect();
        assert_eq!(errors.len(), 1, "{args:?}: {err}");
        assert_eq!(err.lines().last(), Some(errors[0]), "{args:?}: {err}");
        assert!(
            errors[0].contains("cannot write to stdout"),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn two_concurrent_plans_into_one_folder_leave_one_plans_files_in_20_trials() {
    let dir = tempfile::tempdir().unwrap();
    let paper = paper_toml(dir.path());
    for tf in [10, 20] {
        let text = replace_key(&paper, "task", "tf", &format!("tf = {tf}.0"));
        std::fs::write(dir.path().join(format!("tf{tf}.toml")), text).unwrap();
    }
    for trial in 0..20 {
        let out = format!("o{trial}");
        let spawn = |file: &str| {
            Command::new(HRC)
                .args(["plan", file, "--out", &out, "-q"])
                .current_dir(dir.path())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        };
        let (a, b) = (spawn("tf10.toml"), spawn("tf20.toml"));
        for c in [a, b] {
            let o = c.wait_with_output().unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        }
        let d = dir.path().join(&out);
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap())
                .unwrap();
        let tf = summary["plan"]["tf"]
            .as_f64()
            .or(summary["tf"].as_f64())
            .expect("tf in summary.json");
        let csv = std::fs::read_to_string(d.join("plan.csv")).unwrap();
        let last_t: f64 = csv
            .lines()
            .last()
            .unwrap()
            .split(',')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(
            (last_t - tf).abs() < 1e-9,
            "trial {trial}: {last_t} vs {tf}"
        );
        assert!(staging_files(&d).is_empty());
    }
}

/// Mounts a 100 KiB tmpfs at `dir`; false (with a printed reason) where that is not permitted.
fn mount_small_tmpfs(dir: &Path) -> bool {
    let ok = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=100k", "tmpfs"])
        .arg(dir)
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        println!("skipped: mounting a tmpfs is not permitted here");
    }
    ok
}

#[test]
fn a_full_disk_leaves_no_staging_file() {
    let dir = tempfile::tempdir().unwrap();
    let disk = dir.path().join("disk");
    std::fs::create_dir(&disk).unwrap();
    if !mount_small_tmpfs(&disk) {
        return;
    }
    let o = hrc_within(
        dir.path(),
        &["run", "--out", "disk/o"],
        Duration::from_secs(120),
    )
    .expect("run finishes");
    let leftovers = staging_files(&disk.join("o"));
    let _ = Command::new("umount").arg(&disk).status();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("No space left"), "{err}");
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn sigterm_while_writing_leaves_no_staging_file() {
    let dir = tempfile::tempdir().unwrap();
    let paper = paper_toml(dir.path());
    std::fs::write(
        dir.path().join("long.toml"),
        format!("{paper}\n[sim]\nduration = 200.0\n"),
    )
    .unwrap();
    let mut child = Command::new(HRC)
        .args(["run", "long.toml", "--out", "o", "--no-report", "-q"])
        .current_dir(dir.path())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let out = dir.path().join("o");
    let start = Instant::now();
    while staging_files(&out).is_empty() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "finished before writing was seen"
        );
        // Liveness bound: writing starts within the first second here (a margin of over 100x).
        assert!(start.elapsed() < Duration::from_secs(120));
        std::thread::sleep(Duration::from_millis(1));
    }
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(143));
    assert!(staging_files(&out).is_empty(), "{:?}", staging_files(&out));
}

#[test]
fn requests_over_the_memory_budget_are_refused_up_front_with_the_estimate() {
    let dir = tempfile::tempdir().unwrap();
    let paper = paper_toml(dir.path());
    std::fs::write(
        dir.path().join("huge.toml"),
        format!("{paper}\n[sim]\nduration = 1e5\n"),
    )
    .unwrap();
    let sweep = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/handover_change.toml");
    let sweep = sweep.to_str().unwrap();
    // The planner's steps are held (1e8 per integration); the samples of `--dt` are not (plan.csv
    // is written as they are evaluated).
    let fixed = paper
        .replacen("rtol = 1e-10\n", "fixed_step = 1e-7\n", 1)
        .replacen("atol = 1e-12\n", "", 1);
    std::fs::write(dir.path().join("fixed.toml"), fixed).unwrap();
    for args in [
        vec!["plan", "fixed.toml", "--out", "o"],
        vec!["run", "fixed.toml", "--out", "o"],
        // With the report the series is held (1e8 samples); streamed (--no-report) nothing grows.
        vec!["run", "huge.toml", "--out", "o"],
    ] {
        let o = hrc_within(dir.path(), &args, Duration::from_secs(5))
            .unwrap_or_else(|| panic!("{args:?} was not refused up front"));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("MiB of memory, over the budget"),
            "{args:?}: {err}"
        );
    }
    // Sweeps: beyond 10^7 runs the run limit refuses first; within it the budget still applies.
    let o = hrc_within(
        dir.path(),
        &["sweep", sweep, "--runs", "100000000", "--out", "o"],
        Duration::from_secs(5),
    )
    .expect("refused up front");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("expected 1 ..= 10000000 runs"));
    let o = Command::new(HRC)
        .args(["sweep", sweep, "--runs", "10000000", "--out", "o"])
        .env("HRC_MEMORY_BUDGET", "64M")
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("MiB of memory, over the budget"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // The budget is configurable.
    let o = Command::new(HRC)
        .args(["plan", "paper.toml", "--out", "o", "-q"])
        .env("HRC_MEMORY_BUDGET", "1K")
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("HRC_MEMORY_BUDGET = 1K"));
    // Online runs are estimated too (8 s of the hand-over: about 15 MiB).
    let o = Command::new(HRC)
        .args(["run", sweep, "--online", "--out", "o", "-q"])
        .env("HRC_MEMORY_BUDGET", "1M")
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("ticks: needs an estimated"));
}

#[test]
fn every_robot_key_in_the_scenario_doc_is_accepted() {
    let doc = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/SCENARIO.md"),
    )
    .unwrap();
    let section = doc.split("## `[robot]`").nth(1).unwrap();
    let section = section.split("\n## ").next().unwrap();
    let keys: Vec<&str> = section
        .lines()
        .filter(|l| l.starts_with("| `"))
        .flat_map(|l| l.split('|').nth(1).unwrap().split('`').skip(1).step_by(2))
        .collect();
    assert!(
        keys.contains(&"model") && !keys.contains(&"q_rest"),
        "{keys:?}"
    );
    let dir = tempfile::tempdir().unwrap();
    let paper = paper_toml(dir.path());
    for key in keys {
        std::fs::write(
            dir.path().join("k.toml"),
            format!("{paper}\n[robot]\n{key} = 1.0\n"),
        )
        .unwrap();
        let o = hrc_within(dir.path(), &["check", "k.toml"], Duration::from_secs(10)).unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("unknown field"), "{key}: {err}");
    }
}
