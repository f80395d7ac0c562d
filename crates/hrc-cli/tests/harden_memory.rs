//! Hardening (issue #12), memory: peak RSS that does not grow with the horizon, streamed outputs
//! byte-identical to the stored ones.

mod harden_common;

use harden_common::*;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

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
    // The breakdown of the reading that set the peak, printed for a failing test's output.
    let mut at_peak = String::new();
    loop {
        if let Some(st) = child.try_wait().unwrap() {
            println!("{args:?}: peak VmHWM {peak} kB at {at_peak}");
            return (st, peak);
        }
        if let Ok(text) = std::fs::read_to_string(&status_file) {
            if let Some(kib) = text
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            {
                if kib > peak {
                    peak = kib;
                    at_peak = text
                        .lines()
                        .filter(|l| l.starts_with("Rss") || l.starts_with("VmRSS"))
                        .map(|l| l.split_whitespace().collect::<Vec<_>>().join(" "))
                        .collect::<Vec<_>>()
                        .join(", ");
                }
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
/// `offline.csv` as they go (`hrc_sim::OnlineCsvSink`), so no series is held. Measured 9.4 / 9.3
/// / 9.4 MiB at 10 / 100 / 300 s, 28 KiB apart from 100 to 300 s; 12.1 / 11.6 / 11.7 MiB, 108 KiB
/// apart, after the 2026-12-24 merges (a bigger binary, `[safety]` checked while streaming)
/// (docs/BENCHMARKS.md; before streaming: 16.3 / 70.4 / 191 MiB, one run's series of 0.61 KiB per
/// tick at a time).
#[test]
fn online_runs_without_report_do_not_grow_with_the_duration() {
    let src = include_str!("../../../scenarios/handover_change.toml");
    let peak = peak_rss_by_duration(src, &["--online"], "online.csv", [10, 100, 300]);
    println!("online peak RSS at 10 / 100 / 300 s: {peak:?} KiB");
    for &kib in &peak {
        assert!(kib > 0.0 && kib < 16.0 * 1024.0, "{peak:?} KiB");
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
/// — MiB, 0.50 KiB per step past `tf`; the test runs 10 / 100 / 300 s), the UR5 at 10 / 100 s 13.2 / 13.4 MiB (before 15.0 / 58.5).
#[test]
fn a_redundant_arm_no_longer_grows_with_the_duration() {
    let panda = include_str!("../../../scenarios/panda_handover.toml");
    // 300 s, not 1000 s: the knots resolved whole grew by 0.58 MiB/s (59.9 → 176.3 MiB from 100
    // to 300 s), so the 1 MiB bound below catches that at a third of the CI time.
    let peak = peak_rss_by_duration(panda, &[], "tracking.csv", [10, 100, 300]);
    println!("Panda peak RSS at 10 / 100 / 300 s: {peak:?} KiB");
    let ur5 = include_str!("../../../scenarios/ur5_handover.toml");
    let peak_ur5 = peak_rss_by_duration(ur5, &[], "tracking.csv", [10, 100]);
    println!("UR5 peak RSS at 10 / 100 s: {peak_ur5:?} KiB");
    for &kib in peak.iter().chain(&peak_ur5) {
        assert!(kib > 0.0 && kib < 16.0 * 1024.0, "peak RSS {kib} KiB");
    }
    let growth = (peak[2] - peak[1]).abs();
    assert!(growth < 1024.0, "Panda 100 s → 300 s: {growth} KiB");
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

/// A child cgroup of this process's own memory cgroup (v2 `memory.max` or v1
/// `memory.limit_in_bytes`), removed on drop. Nested in our own cgroup, so every limit above still
/// applies to what runs in it.
struct TestCgroup {
    dir: std::path::PathBuf,
}

impl TestCgroup {
    /// Makes one with a memory limit of `bytes`, or says why the machine does not allow it.
    fn new(bytes: u64) -> Result<Self, String> {
        let own = std::fs::read_to_string("/proc/self/cgroup")
            .map_err(|e| format!("/proc/self/cgroup: {e}"))?;
        let name = format!("hrc-test-{}", std::process::id());
        let root = Path::new("/sys/fs/cgroup");
        let mut reasons = Vec::new();
        for line in own.lines() {
            let mut parts = line.splitn(3, ':');
            let (Some(id), Some(ctrls), Some(path)) = (parts.next(), parts.next(), parts.next())
            else {
                continue;
            };
            let rel = path.trim_start_matches('/');
            let (base, file) = if id == "0" && ctrls.is_empty() {
                (root.join(rel), "memory.max")
            } else if ctrls.split(',').any(|c| c == "memory") {
                (root.join("memory").join(rel), "memory.limit_in_bytes")
            } else {
                continue;
            };
            let dir = base.join(&name);
            if let Err(e) = std::fs::create_dir(&dir) {
                reasons.push(format!("mkdir {}: {e}", dir.display()));
                continue;
            }
            let cg = TestCgroup { dir };
            match std::fs::write(cg.dir.join(file), bytes.to_string()) {
                Ok(()) => return Ok(cg),
                Err(e) => reasons.push(format!("{}: {e}", cg.dir.join(file).display())),
            }
        }
        Err(if reasons.is_empty() {
            "no memory cgroup in /proc/self/cgroup".into()
        } else {
            reasons.join("; ")
        })
    }

    /// Runs `hrc args` in `dir` inside the cgroup (the shell moves itself in, then execs hrc).
    fn hrc(&self, dir: &Path, args: &[&str]) -> std::process::Output {
        Command::new("sh")
            .arg("-c")
            .arg("echo $$ > \"$CG/cgroup.procs\" && exec \"$@\"")
            .arg("sh")
            .arg(HRC)
            .args(args)
            .env("CG", &self.dir)
            .env_remove("HRC_MEMORY_BUDGET")
            .current_dir(dir)
            .output()
            .unwrap()
    }
}

impl Drop for TestCgroup {
    fn drop(&mut self) {
        // Its processes have exited; an empty cgroup is removed with rmdir.
        let _ = std::fs::remove_dir(&self.dir);
    }
}

/// Issue #30: inside a cgroup with a 256 MiB memory limit the budget is that limit: a sweep that
/// needs more (10⁶ runs, an estimated 528 MiB) exits 2 before it allocates, naming the cgroup
/// limit; one that fits (4 runs) succeeds.
#[test]
fn a_sweep_inside_a_256_mib_cgroup_is_budgeted_by_the_cgroup_limit() {
    let cg = match TestCgroup::new(256 << 20) {
        Ok(cg) => cg,
        Err(why) => {
            println!("skipped: cannot make a memory cgroup here: {why}");
            return;
        }
    };
    let dir = tempfile::tempdir().unwrap();
    let sweep = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/handover_change.toml");
    let sweep = sweep.to_str().unwrap();
    let o = cg.hrc(
        dir.path(),
        &["sweep", sweep, "--runs", "1000000", "--out", "big"],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--runs: 1000000 runs in this shard: needs an estimated 528 MiB of memory, over the budget of 256 MiB (cgroup memory."),
        "{err}"
    );
    assert!(err.contains("= 256 MiB ("), "{err}");
    assert!(err.contains("hrc-test-"), "names the cgroup's file: {err}");
    assert!(!dir.path().join("big").exists(), "refused before anything");
    let o = cg.hrc(
        dir.path(),
        &["sweep", sweep, "--runs", "4", "--out", "small", "-q"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = std::fs::read_to_string(dir.path().join("small/sweep.csv")).unwrap();
    assert!(rows.lines().count() >= 5, "{rows}");
    // `hrc info` says which limit won.
    let o = cg.hrc(dir.path(), &["info"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("memory budget: 256 MiB (cgroup memory."),
        "{out}"
    );
}

/// `hrc args` in `dir` under `ulimit -v kib` (RLIMIT_AS), with no budget override.
fn hrc_under_ulimit_v(dir: &Path, kib: u64, args: &[&str]) -> std::process::Output {
    Command::new("bash")
        .arg("-c")
        .arg(format!("ulimit -v {kib} && exec \"$@\""))
        .arg("bash")
        .arg(HRC)
        .args(args)
        .env_remove("HRC_MEMORY_BUDGET")
        .current_dir(dir)
        .output()
        .unwrap()
}

/// The same under `ulimit -v 262144` (256 MiB of address space): the budget is what is left of it.
#[test]
fn a_sweep_under_ulimit_v_is_budgeted_by_rlimit_as() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/handover_change.toml");
    let sweep = sweep.to_str().unwrap();
    let o = hrc_under_ulimit_v(
        dir.path(),
        262144,
        &["sweep", sweep, "--runs", "1000000", "--out", "big"],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("needs an estimated 528 MiB of memory, over the budget of"),
        "{err}"
    );
    assert!(
        err.contains("(RLIMIT_AS (ulimit -v) = 256 MiB (/proc/self/limits: Max address space)"),
        "{err}"
    );
    let o = hrc_under_ulimit_v(
        dir.path(),
        262144,
        &["sweep", sweep, "--runs", "4", "--out", "small", "-q"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Issue #30: `planner.fixed_step = 1e-7` under `ulimit -v 6291456` asked for 7.1 GB and aborted
/// (SIGABRT). Now the estimate counts the planner's 10⁸ steps per integration and the request
/// exits 2 with it, within seconds; with the budget overridden the solve stops at `max_steps`
/// (its step buffer no longer reserves beyond it) and exits 1, and one whose steps the allocator
/// refuses ends with status `out-of-memory`, exit 1, not an abort.
#[test]
fn a_tiny_fixed_step_under_ulimit_v_exits_2_with_the_estimate_not_an_abort() {
    let dir = tempfile::tempdir().unwrap();
    let paper = paper_toml(dir.path());
    let fixed = paper
        .replacen("rtol = 1e-10\n", "fixed_step = 1e-7\n", 1)
        .replacen("atol = 1e-12\n", "", 1);
    assert!(fixed.contains("fixed_step = 1e-7"));
    std::fs::write(dir.path().join("fixed.toml"), &fixed).unwrap();
    let o = hrc_under_ulimit_v(dir.path(), 6291456, &["plan", "fixed.toml", "--out", "o"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("1.000e8 planner steps per integration (planner.fixed_step = 0.0000001 s): needs an estimated 49133 MiB of memory, over the budget of"),
        "{err}"
    );
    assert!(err.contains("RLIMIT_AS (ulimit -v) = 6144 MiB"), "{err}");
    // Override the budget: the solve runs to max_steps = 1e6 (0.5 GB of steps) and stops.
    let o = Command::new("bash")
        .arg("-c")
        .arg("ulimit -v 6291456 && exec \"$@\"")
        .arg("bash")
        .arg(HRC)
        .args(["plan", "fixed.toml", "--out", "o2", "-q"])
        .env("HRC_MEMORY_BUDGET", "1000G")
        .current_dir(dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("status max-steps-reached"), "{err}");
    // 1e7 allowed steps under 96 MiB of address space: the allocator refuses the steps (after
    // about 6 s of solving; under 1 GiB it took 23 s to get there, for the same status).
    let big = fixed.replacen(
        "fixed_step = 1e-7\n",
        "fixed_step = 1e-6\nmax_steps = 100000000\n",
        1,
    );
    std::fs::write(dir.path().join("big.toml"), big).unwrap();
    let o = Command::new("bash")
        .arg("-c")
        .arg("ulimit -v 98304 && exec \"$@\"")
        .arg("bash")
        .arg(HRC)
        .args(["plan", "big.toml", "--out", "o3", "-q"])
        .env("HRC_MEMORY_BUDGET", "1000G")
        .current_dir(dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("planning ran out of memory") && err.contains("status out-of-memory"),
        "{err}"
    );
}

/// Issue #30, part 3: `plan.csv` is written row by row, each row evaluated from the plan as it is
/// written, so `hrc plan` holds neither the CSV text nor the samples. At tf = 1000 s (10⁶ samples,
/// 191 MB of CSV) the peak RSS measured 8.2 MiB (81 MiB with the samples held, above 250 MiB with
/// the text; docs/BENCHMARKS.md; `tests/plan_memory.rs` pins the horizons up to 10 000 s). The
/// streamed file is the bytes of `hrc::plan_csv`.
#[test]
fn plan_csv_is_streamed_row_by_row_and_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    let paper = paper_toml(dir.path());
    let long = replace_key(&paper, "task", "tf", "tf = 1000.0");
    std::fs::write(dir.path().join("long.toml"), &long).unwrap();
    let (st, kib) = run_peak_rss_kib(dir.path(), &["plan", "long.toml", "--out", "o", "-q"]);
    assert!(st.success());
    println!("hrc plan at tf = 1000 s: peak RSS {kib} KiB");
    assert!(kib > 0 && kib < 128 * 1024, "peak RSS {kib} KiB");
    let rows = std::io::BufRead::lines(std::io::BufReader::new(
        std::fs::File::open(dir.path().join("o/plan.csv")).unwrap(),
    ))
    .count();
    assert_eq!(rows, 1_000_000 + 2, "header + 10⁶ + 1 samples");
    // Byte-identical to the in-memory text at the paper's 10 s.
    assert!(hrc_within(
        dir.path(),
        &["plan", "paper.toml", "--out", "p", "-q"],
        Duration::from_secs(120)
    )
    .unwrap()
    .status
    .success());
    let sc = hrc::Scenario::load(&dir.path().join("paper.toml")).unwrap();
    let p = hrc::plan(&sc, &hrc::PlanOptions::default()).unwrap();
    let file = std::fs::read(dir.path().join("p/plan.csv")).unwrap();
    assert!(file == hrc::plan_csv(&p).into_bytes(), "plan.csv differs");
}
