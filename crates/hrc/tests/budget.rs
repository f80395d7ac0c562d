//! The memory budget (issue #30): the smallest limit that applies wins, read from fake `/proc/self`
//! and cgroup trees; the override keeps its meaning.

use std::path::Path;

use hrc::{
    plan_memory, run_memory, BudgetSources, MemoryBudget, MemoryLimitKind, MemoryRequest, Scenario,
};

const MIB: u64 = 1 << 20;

/// A fake tree: `/proc/self/{cgroup,limits,status}`, `/proc/meminfo` of 16 GiB, a cgroup root.
fn tree(dir: &Path, cgroup: &str, limits: &str) -> BudgetSources {
    let proc_self = dir.join("proc_self");
    std::fs::create_dir_all(&proc_self).unwrap();
    std::fs::write(proc_self.join("cgroup"), cgroup).unwrap();
    std::fs::write(proc_self.join("limits"), limits).unwrap();
    std::fs::write(
        proc_self.join("status"),
        "Name:\thrc\nVmSize:\t   10240 kB\nVmData:\t    2048 kB\n",
    )
    .unwrap();
    let meminfo = dir.join("meminfo");
    std::fs::write(&meminfo, "MemTotal:       16777216 kB\nMemFree: 1 kB\n").unwrap();
    BudgetSources {
        proc_self,
        meminfo,
        cgroup_root: dir.join("cgroup"),
        env: None,
    }
}

const NO_RLIMITS: &str =
    "Limit                     Soft Limit           Hard Limit           Units     \n\
Max cpu time              unlimited            unlimited            seconds   \n\
Max data size             unlimited            unlimited            bytes     \n\
Max address space         unlimited            unlimited            bytes     \n";

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

#[test]
fn without_limits_half_the_physical_memory_wins() {
    let dir = tempfile::tempdir().unwrap();
    let src = tree(dir.path(), "0::/\n", NO_RLIMITS);
    let b = MemoryBudget::detect(&src).unwrap();
    assert_eq!(b.winner.kind, MemoryLimitKind::Physical);
    assert_eq!(b.bytes, 8 << 30);
    assert_eq!(b.limits.len(), 1);
    assert!(b.describe().starts_with("half the physical memory"));
}

#[test]
fn a_cgroup_v2_limit_of_an_ancestor_binds_and_max_is_no_limit() {
    let dir = tempfile::tempdir().unwrap();
    let src = tree(dir.path(), "0::/slurm/job_7/step_0\n", NO_RLIMITS);
    let root = &src.cgroup_root;
    write(&root.join("slurm/job_7/step_0/memory.max"), "max\n");
    write(
        &root.join("slurm/job_7/memory.max"),
        &format!("{}\n", 256 * MIB),
    );
    write(&root.join("slurm/memory.max"), &format!("{}\n", 1024 * MIB));
    let b = MemoryBudget::detect(&src).unwrap();
    assert_eq!(b.winner.kind, MemoryLimitKind::CgroupV2);
    assert_eq!(b.bytes, 256 * MIB);
    assert!(
        b.winner.source.ends_with("slurm/job_7/memory.max"),
        "{:?}",
        b.winner
    );
    let d = b.describe();
    assert!(d.starts_with("cgroup memory.max = 256 MiB ("), "{d}");
    assert!(d.ends_with("; set HRC_MEMORY_BUDGET to change it"), "{d}");
    // A request over it names the limit and the estimate.
    let r = MemoryRequest {
        what: "--runs: 9 runs".into(),
        bytes: 300.0 * MIB as f64,
    };
    let e = r.check_against(&b).unwrap_err();
    assert!(e.is_input());
    let msg = e.to_string();
    assert!(
        msg.starts_with("--runs: 9 runs: needs an estimated 300 MiB of memory, over the budget of 256 MiB (cgroup memory.max = 256 MiB"),
        "{msg}"
    );
    let fits = MemoryRequest {
        what: "small".into(),
        bytes: 255.0 * MIB as f64,
    };
    assert!(fits.check_against(&b).is_ok());
}

#[test]
fn hybrid_and_v1_hierarchies_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let cg = "4:memory:/process_api/abc\n1:cpu:/\n0::/user.slice\n";
    let src = tree(dir.path(), cg, NO_RLIMITS);
    let root = &src.cgroup_root;
    // v1 "no limit" is the page counter's maximum.
    write(
        &root.join("memory/process_api/abc/memory.limit_in_bytes"),
        "9223372036854771712\n",
    );
    write(
        &root.join("memory/process_api/memory.limit_in_bytes"),
        &format!("{}\n", 512 * MIB),
    );
    write(
        &root.join("unified/user.slice/memory.max"),
        &format!("{}\n", 2048 * MIB),
    );
    let b = MemoryBudget::detect(&src).unwrap();
    assert_eq!(b.winner.kind, MemoryLimitKind::CgroupV1);
    assert_eq!(b.bytes, 512 * MIB);
    let kinds: Vec<_> = b.limits.iter().map(|l| l.kind).collect();
    assert_eq!(
        kinds,
        [
            MemoryLimitKind::CgroupV1,
            MemoryLimitKind::CgroupV2,
            MemoryLimitKind::Physical
        ]
    );
}

#[test]
fn rlimits_count_what_the_process_already_maps() {
    let dir = tempfile::tempdir().unwrap();
    let limits = NO_RLIMITS
        .replace(
            "Max address space         unlimited            unlimited",
            "Max address space         6442450944           unlimited",
        )
        .replace(
            "Max data size             unlimited            unlimited",
            "Max data size             1073741824           1073741824",
        );
    let src = tree(dir.path(), "0::/\n", &limits);
    let b = MemoryBudget::detect(&src).unwrap();
    assert_eq!(b.winner.kind, MemoryLimitKind::RlimitData);
    assert_eq!(b.winner.limit_bytes, 1 << 30);
    assert_eq!(b.bytes, (1 << 30) - 2048 * 1024, "less VmData");
    let as_limit = b
        .limits
        .iter()
        .find(|l| l.kind == MemoryLimitKind::RlimitAs);
    assert_eq!(as_limit.unwrap().budget_bytes, (6 << 30) - 10240 * 1024);
    assert!(b
        .describe()
        .starts_with("RLIMIT_DATA (ulimit -d) = 1024 MiB"));
}

#[test]
fn the_override_is_the_budget_even_above_a_limit_and_a_bad_one_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let mut src = tree(dir.path(), "0::/job\n", NO_RLIMITS);
    write(&src.cgroup_root.join("job/memory.max"), "268435456\n");
    src.env = Some("1G".into());
    let b = MemoryBudget::detect(&src).unwrap();
    assert_eq!(b.winner.kind, MemoryLimitKind::Override);
    assert_eq!(b.bytes, 1 << 30);
    assert_eq!(b.describe(), "HRC_MEMORY_BUDGET = 1G");
    assert!(b.limits.iter().any(|l| l.kind == MemoryLimitKind::CgroupV2));
    src.env = Some("lots".into());
    let e = hrc::Error::from(MemoryBudget::detect(&src).unwrap_err());
    assert!(e.is_input());
    assert_eq!(
        e.to_string(),
        "HRC_MEMORY_BUDGET: expected a positive size in bytes with an optional K, M or G suffix, found `lots`"
    );
}

#[test]
fn this_process_has_a_budget() {
    let b = hrc::memory_budget().unwrap();
    assert!(b.bytes > 0);
    assert!(b.limits.iter().any(|l| l.kind == MemoryLimitKind::Physical));
}

// The estimates themselves (moved from a unit test of src/estimate.rs: they use only the
// public API).
fn with_duration(sc: &Scenario, duration: f64) -> Scenario {
    let text = format!("{}\n[sim]\nduration = {duration}\n", sc.source());
    Scenario::from_toml_str(&text, "long.toml").unwrap()
}

#[test]
fn a_streamed_planar_run_needs_no_memory_per_step_and_a_stored_one_does() {
    // 1e8 steps of the paper scenario: streamed, nothing grows (measured 11 MiB in all at
    // 1e6 steps); stored, the series and its CSV text (856 B per sample; 0.55 kB measured).
    let sc = with_duration(&Scenario::paper(), 1e5);
    let res = hrc::resolve(&sc).unwrap();
    let streamed = run_memory(&res, true);
    assert_eq!(streamed.bytes, 0.0);
    let stored = run_memory(&res, false);
    assert!(stored.what.contains("1.000e8 steps"), "{}", stored.what);
    assert!(
        (stored.bytes / 1e8 - 856.0).abs() < 1e-3,
        "{}",
        stored.bytes
    );
    // A redundant arm's knots are streamed too (measured 13.7 MiB in all at 1e6 steps).
    let src = include_str!("../../../scenarios/panda_handover.toml");
    let src = src.replacen("[sim]\n", "[sim]\nduration = 1e5\n", 1);
    let panda = Scenario::from_toml_str(&src, "panda.toml").unwrap();
    assert_eq!(run_memory(&hrc::resolve(&panda).unwrap(), true).bytes, 0.0);
}

#[test]
fn a_tiny_fixed_step_counts_the_planner_steps() {
    // Issue #30: planner.fixed_step = 1e-7 over the paper's 10 s is 1e8 steps of 1696 + 496
    // bytes per integration pair: 219 GB, refused before the solve allocates anything.
    let src = Scenario::paper()
        .source()
        .replacen("rtol = 1e-10\n", "fixed_step = 1e-7\n", 1)
        .replacen("atol = 1e-12\n", "", 1);
    let sc = Scenario::from_toml_str(&src, "fixed.toml").unwrap();
    let r = plan_memory(&sc, 1e-3).unwrap();
    assert!(
        r.what
            .contains("1.000e8 planner steps per integration (planner.fixed_step = 0.0000001 s)"),
        "{}",
        r.what
    );
    // 1e8 costate steps of 496 bytes, 16 bytes per forward step and the checkpoints: 51.5 GB.
    assert!(r.bytes > 5.12e10 && r.bytes < 5.16e10, "{}", r.bytes);
    // The paper plan: the default adaptive steps' reservation, one step per 10 ms over 10 s,
    // about 1000 steps of the forward sweep (1696 bytes, held whole: under 16 MiB) and of the
    // costate (496 bytes): 2.19 MB; no samples (plan.csv is written as the rows are evaluated).
    let paper = plan_memory(&Scenario::paper(), 1e-3).unwrap();
    assert!(
        paper.bytes > 2.15e6 && paper.bytes < 2.25e6,
        "{}",
        paper.bytes
    );
}
