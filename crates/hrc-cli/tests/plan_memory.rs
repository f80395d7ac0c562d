//! Issue #30, part 3: the memory of `hrc plan` does not grow with the horizon. The plan is stored
//! at the solver's own steps (the costate's dense output; the forward sweep as checkpoints) and
//! `plan.csv` is sampled and written row by row, so the peak RSS stays flat from tf = 10 to 10 000 s
//! (docs/BENCHMARKS.md, "Memory budget": the table these bounds pin).
//!
//! The peak is the kernel's: `getrusage(RUSAGE_CHILDREN)` of a process whose only child is the
//! `hrc plan` run (this test binary re-run as that process), read after the child was reaped, so
//! nothing is sampled or timed.

mod harden_common;

use std::path::Path;
use std::process::{Command, Stdio};

use harden_common::*;

/// Set for the re-run of this binary that runs one `hrc` command and reports its peak RSS: the
/// command's arguments, separated by the unit separator.
const RUN_ONE: &str = "HRC_TEST_PEAK_RSS_OF";

/// The measuring half (a no-op in a normal test run): runs `hrc` with the arguments of
/// [`RUN_ONE`] in the current folder, then prints its exit status and `ru_maxrss` (KiB).
#[test]
fn child_runs_one_hrc_command() {
    let Some(args) = std::env::var_os(RUN_ONE) else {
        return;
    };
    let args = args.into_string().unwrap();
    let st = Command::new(HRC)
        .args(args.split('\u{1f}'))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .unwrap();
    let ru = nix::sys::resource::getrusage(nix::sys::resource::UsageWho::RUSAGE_CHILDREN).unwrap();
    println!("\nPEAK {} {}", st.success(), ru.max_rss());
}

/// Runs `hrc args` in `dir` as the only child of a fresh process; its exit success and peak RSS
/// in KiB.
fn peak_rss_kib(dir: &Path, args: &[&str]) -> (bool, u64) {
    let o = Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            &test_name("child_runs_one_hrc_command"),
            "--nocapture",
        ])
        .arg("--test-threads=1")
        .env(RUN_ONE, args.join("\u{1f}"))
        .current_dir(dir)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    let line = out
        .lines()
        .find_map(|l| l.split_once("PEAK ").map(|(_, rest)| rest))
        .unwrap_or_else(|| panic!("no PEAK line: {out}"));
    let (ok, kib) = line.split_once(' ').unwrap();
    (ok == "true", kib.parse().unwrap())
}

#[test]
fn hrc_plan_peak_rss_is_flat_in_the_horizon() {
    let dir = tempfile::tempdir().unwrap();
    let paper = paper_toml(dir.path());
    let mut peaks = Vec::new();
    // The 10 000 s plan is sampled at 100 Hz: its 10⁶ rows are as many as the 1 000 s plan's at
    // 1 kHz, so what grows from 1 000 to 10 000 s is the plan's own storage alone (the streaming of
    // 10⁶ rows is the same). At 1 kHz the 1.94 GB file took 30 s to write and measured the same
    // 15.0 MiB (docs/BENCHMARKS.md).
    for (tf, dt) in [
        (10, "0.001"),
        (100, "0.001"),
        (1000, "0.001"),
        (10_000, "0.01"),
    ] {
        let name = format!("tf{tf}.toml");
        let text = replace_key(&paper, "task", "tf", &format!("tf = {tf}.0"));
        std::fs::write(dir.path().join(&name), text).unwrap();
        let out = format!("o{tf}");
        let args = ["plan", &name, "--out", &out, "--dt", dt, "-q"];
        let (ok, kib) = peak_rss_kib(dir.path(), &args);
        assert!(ok, "hrc plan at tf = {tf} s failed");
        let csv = dir.path().join(&out).join("plan.csv");
        let bytes = std::fs::metadata(&csv).unwrap().len();
        println!(
            "hrc plan at tf = {tf} s, dt = {dt} s: peak RSS {kib} KiB, plan.csv {bytes} bytes"
        );
        // The file is the whole plan at `dt` (about 190 bytes a row).
        let rows = (tf as f64 / dt.parse::<f64>().unwrap()) as u64;
        assert!(bytes > rows * 150, "{bytes} bytes");
        std::fs::remove_file(csv).unwrap();
        peaks.push(kib);
    }
    for (tf, kib) in [10, 100, 1000, 10_000].iter().zip(&peaks) {
        assert!(*kib > 1024 && *kib < 64 * 1024, "tf = {tf} s: {kib} KiB");
    }
    // Measured 15 MiB at 10 000 s (the costate's steps, 7.7 MB): a regression that holds a sweep
    // or the samples again is far above.
    assert!(peaks[3] < 24 * 1024, "tf = 10 000 s: {} KiB", peaks[3]);
    let growth = peaks[3].saturating_sub(peaks[2]);
    assert!(
        growth < 8 * 1024,
        "growth 1 000 → 10 000 s: {growth} KiB ({peaks:?})"
    );
}

/// The name the test harness gives test `f` of this file: `file::f` inside the crate's one test
/// binary (`tests/suite.rs`), `f` where the file is a binary of its own.
fn test_name(f: &str) -> String {
    match module_path!().split_once("::") {
        Some((_, m)) => format!("{m}::{f}"),
        None => f.to_string(),
    }
}
