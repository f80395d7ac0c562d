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

fn staging_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|rd| {
            rd.map(|e| e.unwrap().file_name().into_string().unwrap())
                .filter(|n| n.ends_with(".hrc-tmp"))
                .collect()
        })
        .unwrap_or_default()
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
    for args in [
        vec!["plan", "paper.toml", "--dt", "1e-7", "--out", "o"],
        vec!["run", "--dt", "1e-7", "--out", "o"],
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

/// Peak resident memory (`VmHWM`, KiB) of a running process, polled until it exits.
fn run_peak_rss_kib(dir: &Path, args: &[&str]) -> (std::process::ExitStatus, u64) {
    let mut child = Command::new(HRC)
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let status_file = format!("/proc/{}/status", child.id());
    let mut peak = 0;
    loop {
        if let Some(st) = child.try_wait().unwrap() {
            return (st, peak);
        }
        if let Ok(text) = std::fs::read_to_string(&status_file) {
            if let Some(kib) = text
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            {
                peak = peak.max(kib);
            }
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn peak_rss_without_report_does_not_grow_with_the_duration() {
    let dir = tempfile::tempdir().unwrap();
    let paper = paper_toml(dir.path());
    let mut peak = Vec::new();
    for duration in [10, 100, 1000] {
        let file = format!("long_{duration}.toml");
        let out = format!("o_{duration}");
        std::fs::write(
            dir.path().join(&file),
            format!("{paper}\n[sim]\nduration = {duration}.0\n"),
        )
        .unwrap();
        let (st, kib) = run_peak_rss_kib(
            dir.path(),
            &["run", &file, "--out", &out, "--no-report", "-q"],
        );
        assert!(st.success(), "duration {duration}");
        let rows = std::fs::read_to_string(dir.path().join(&out).join("tracking.csv"))
            .unwrap()
            .lines()
            .count();
        assert_eq!(rows, duration * 1000 + 2, "header + 1000 T + 1 samples");
        peak.push(kib);
    }
    println!("peak RSS at 10 / 100 / 1000 s: {peak:?} KiB");
    // Measured here 10.8 / 10.8 / 10.8 MiB (docs/BENCHMARKS.md; before the streamed reference
    // 11.1 / 25.2 / 169 MiB, 12 KiB apart from 100 to 1000 s now). The reference window and the
    // CSV buffers are the same at any duration.
    for &kib in &peak {
        assert!(kib > 0 && kib < 16 * 1024, "peak RSS {kib} KiB");
    }
    let growth = peak[2].abs_diff(peak[1]);
    assert!(growth < 1024, "100 s → 1000 s: {growth} KiB");
}

/// Peak RSS (KiB) of `hrc run <src with [sim] duration = T> --no-report <extra>` at each T of
/// `durations` (s); the output's `csv` must have a row per millisecond.
fn peak_rss_by_duration<const N: usize>(
    src: &str,
    extra: &[&str],
    csv: &str,
    durations: [usize; N],
) -> [f64; N] {
    let dir = tempfile::tempdir().unwrap();
    durations.map(|duration| {
        let file = format!("d_{duration}.toml");
        let text = src.replacen("[sim]\n", &format!("[sim]\nduration = {duration}.0\n"), 1);
        std::fs::write(dir.path().join(&file), text).unwrap();
        let out = format!("o_{duration}");
        let mut args = vec!["run", &file, "--out", &out, "--no-report", "-q"];
        args.extend_from_slice(extra);
        let (st, kib) = run_peak_rss_kib(dir.path(), &args);
        assert!(st.success(), "{args:?}");
        let path = dir.path().join(&out).join(csv);
        let rows =
            std::io::BufRead::lines(std::io::BufReader::new(std::fs::File::open(path).unwrap()))
                .count();
        assert_eq!(rows, duration * 1000 + 2, "{args:?}: {csv}");
        std::fs::remove_dir_all(dir.path().join(&out)).unwrap();
        kib as f64
    })
}

/// `--online --no-report`: the online run and its replay stream their rows into `online.csv` and
/// `offline.csv` as they go (`hrc_online::OnlineCsvSink`), so no series is held. Measured 9.4 / 9.3
/// / 9.4 MiB at 10 / 100 / 300 s, 28 KiB apart from 100 to 300 s (docs/BENCHMARKS.md; before: 16.3
/// / 70.4 / 191 MiB, one run's series of 0.61 KiB per tick at a time).
#[test]
fn online_runs_without_report_do_not_grow_with_the_duration() {
    let src = include_str!("../../../scenarios/handover_change.toml");
    let peak = peak_rss_by_duration(src, &["--online"], "online.csv", [10, 100, 300]);
    println!("online peak RSS at 10 / 100 / 300 s: {peak:?} KiB");
    for &kib in &peak {
        assert!(kib > 0.0 && kib < 12.0 * 1024.0, "{peak:?} KiB");
    }
    let growth = (peak[2] - peak[1]).abs();
    assert!(growth < 1024.0, "100 s → 300 s: {growth} KiB");
}

/// The streamed `online.csv` and `offline.csv` are the bytes of the stored series (with the report),
/// the summary's metrics the same; a diverged online run leaves neither file, nor a staging file.
#[test]
fn streamed_online_csvs_match_the_stored_ones_and_a_failed_run_leaves_none() {
    let dir = tempfile::tempdir().unwrap();
    let scenarios = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let run = |scen: &Path, out: &str, extra: &[&str]| {
        let mut args = vec![
            "run",
            "--online",
            scen.to_str().unwrap(),
            "--out",
            out,
            "-q",
        ];
        args.extend_from_slice(extra);
        hrc_within(dir.path(), &args, Duration::from_secs(300)).unwrap()
    };
    let summary = |d: &str| -> serde_json::Value {
        let text = std::fs::read_to_string(dir.path().join(d).join("summary.json")).unwrap();
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["total_time_s"] = 0.into();
        for r in ["online", "offline"] {
            v[r]["max_replan_time_s"] = 0.into();
        }
        v
    };
    for name in ["handover_change", "panda_handover_change"] {
        let scen = scenarios.join(format!("{name}.toml"));
        assert!(run(&scen, "stored", &[]).status.success(), "{name}");
        assert!(run(&scen, "streamed", &["--no-report"]).status.success());
        for f in ["online.csv", "offline.csv"] {
            let a = std::fs::read(dir.path().join("stored").join(f)).unwrap();
            let b = std::fs::read(dir.path().join("streamed").join(f)).unwrap();
            assert!(a == b, "{name}: {f} differs");
        }
        assert_eq!(summary("stored"), summary("streamed"), "{name}");
    }
    // A 100 t payload: the joints run away at 0.75 s.
    let src = std::fs::read_to_string(scenarios.join("handover_change.toml")).unwrap();
    let heavy = replace_key(&src, "sim", "payload_kg", "payload_kg = 1e5");
    let scen = dir.path().join("heavy.toml");
    std::fs::write(&scen, heavy).unwrap();
    let o = run(&scen, "diverged", &["--no-report"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("runaway joint velocity"));
    let out = dir.path().join("diverged");
    let mut files: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| !n.starts_with('.'))
        .collect();
    files.sort();
    assert_eq!(files, ["summary.json"]);
    assert!(staging_files(&out).is_empty());
}

/// A redundant arm's knots are resolved a chunk at a time with the reference window
/// (`hrc_robot::RedundancyResolver`), so its memory no longer grows with the duration either:
/// the Panda hand-over at 10 / 100 / 1000 s measured 13.6 / 13.7 / 13.7 MiB (before 15.2 / 59.9 /
/// — MiB, 0.50 KiB per step past `tf`), the UR5 at 10 / 100 s 13.2 / 13.4 MiB (before 15.0 / 58.5).
#[test]
fn a_redundant_arm_no_longer_grows_with_the_duration() {
    let panda = include_str!("../../../scenarios/panda_handover.toml");
    let peak = peak_rss_by_duration(panda, &[], "tracking.csv", [10, 100, 1000]);
    println!("Panda peak RSS at 10 / 100 / 1000 s: {peak:?} KiB");
    let ur5 = include_str!("../../../scenarios/ur5_handover.toml");
    let peak_ur5 = peak_rss_by_duration(ur5, &[], "tracking.csv", [10, 100]);
    println!("UR5 peak RSS at 10 / 100 s: {peak_ur5:?} KiB");
    for &kib in peak.iter().chain(&peak_ur5) {
        assert!(kib > 0.0 && kib < 16.0 * 1024.0, "peak RSS {kib} KiB");
    }
    let growth = (peak[2] - peak[1]).abs();
    assert!(growth < 1024.0, "Panda 100 s → 1000 s: {growth} KiB");
    let growth = (peak_ur5[1] - peak_ur5[0]).abs();
    assert!(growth < 1024.0, "UR5 10 s → 100 s: {growth} KiB");
}

/// The "above its velocity limit" warning comes from the peak |q̇_i| accumulated on the way
/// (`Metrics::peak_velocity`), so a streamed run (`--no-report`, no stored series) shows it too:
/// the Panda hand-over in 0.5 s instead of 4 s drives five joints past their limits.
#[test]
fn a_streamed_run_warns_of_joints_above_their_velocity_limit() {
    let dir = tempfile::tempdir().unwrap();
    let src = include_str!("../../../scenarios/panda_handover.toml");
    let fast = replace_key(src, "task", "tf", "tf = 0.5");
    std::fs::write(dir.path().join("fast.toml"), fast).unwrap();
    let warnings = |extra: &[&str]| -> Vec<String> {
        let out = format!("o{}", extra.len());
        let mut args = vec!["run", "fast.toml", "--out", &out, "-q"];
        args.extend_from_slice(extra);
        let o = hrc_within(dir.path(), &args, Duration::from_secs(120)).unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = std::fs::read_to_string(dir.path().join(&out).join("summary.json")).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| w.as_str().unwrap().to_string())
            .filter(|w| w.contains("above its velocity limit"))
            .collect()
    };
    let stored = warnings(&[]);
    let streamed = warnings(&["--no-report"]);
    assert_eq!(stored, streamed);
    // Measured: joints 1, 2, 3, 4 and 6 (2.630 / 3.675 / 2.370 / 2.817 / 3.492 rad/s).
    assert_eq!(streamed.len(), 5, "{streamed:?}");
    assert!(
        streamed[1].starts_with("joint panda_joint2 reached 3.675 (rad/s or m/s)"),
        "{streamed:?}"
    );
}

#[test]
fn streamed_csvs_are_byte_identical_to_the_stored_series() {
    let dir = tempfile::tempdir().unwrap();
    paper_toml(dir.path());
    let panda = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/panda_handover.toml");
    for scen in ["paper.toml", panda.to_str().unwrap()] {
        let stored = hrc_within(
            dir.path(),
            &["run", scen, "--out", "stored", "-q"],
            Duration::from_secs(300),
        )
        .unwrap();
        assert!(
            stored.status.success(),
            "{}",
            String::from_utf8_lossy(&stored.stderr)
        );
        let streamed = hrc_within(
            dir.path(),
            &["run", scen, "--out", "streamed", "--no-report", "-q"],
            Duration::from_secs(300),
        )
        .unwrap();
        assert!(streamed.status.success());
        for f in ["tracking.csv", "human_force.csv", "plan.csv"] {
            let a = std::fs::read(dir.path().join("stored").join(f)).unwrap();
            let b = std::fs::read(dir.path().join("streamed").join(f)).unwrap();
            assert!(a == b, "{scen}: {f} differs");
        }
        let summary = |d: &str| -> serde_json::Value {
            let mut v: serde_json::Value = serde_json::from_str(
                &std::fs::read_to_string(dir.path().join(d).join("summary.json")).unwrap(),
            )
            .unwrap();
            v["tracking"]["sim_time_s"] = 0.into();
            v["total_time_s"] = 0.into();
            v["tracking"].clone()
        };
        assert_eq!(summary("stored"), summary("streamed"), "{scen}");
    }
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
