//! The memory budget: the smallest memory limit that applies to this process, so that a request
//! whose estimate does not fit is refused up front (exit 2, with the estimate) instead of being
//! killed by the OOM killer or aborting on an allocation.
//!
//! The limits, each read from a file (no system calls, the workspace forbids unsafe code):
//! - the cgroup memory limit of the process's own cgroup and of every ancestor
//!   (`/proc/self/cgroup` → cgroup v2 `memory.max`, or v1 `memory.limit_in_bytes`), whole;
//! - `RLIMIT_AS` (`ulimit -v`) and `RLIMIT_DATA` (`ulimit -d`), soft limits from
//!   `/proc/self/limits`, less what the process already maps (`VmSize`, `VmData` of
//!   `/proc/self/status`);
//! - half of the physical memory (`MemTotal` of `/proc/meminfo`; 4 GiB when it cannot be read).
//!
//! The budget is the smallest of them, unless the environment variable `HRC_MEMORY_BUDGET` is set:
//! then its value is the budget (bytes, with an optional `K`, `M`, `G` suffix, powers of 1024, e.g.
//! `HRC_MEMORY_BUDGET=8G`), as before the limits were read — it may be larger than a detected limit
//! (the detected limits are still listed).

use std::path::{Path, PathBuf};

use serde::Serialize;

/// `HRC_MEMORY_BUDGET` holds something that is not a size.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BadBudgetEnv {
    /// The value found.
    pub found: String,
}

impl std::fmt::Display for BadBudgetEnv {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{BUDGET_ENV}: expected a positive size in bytes with an optional K, M or G suffix, found `{}`",
            self.found
        )
    }
}

impl std::error::Error for BadBudgetEnv {}

type Result<T> = std::result::Result<T, BadBudgetEnv>;

/// Environment variable overriding the budget.
pub const BUDGET_ENV: &str = "HRC_MEMORY_BUDGET";

/// A cgroup v1 limit at or above this is "no limit" (the kernel writes `PAGE_COUNTER_MAX` pages).
const V1_UNLIMITED: u64 = 1 << 62;

/// Which kind of limit a [`MemoryLimit`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MemoryLimitKind {
    /// A cgroup v2 `memory.max`.
    CgroupV2,
    /// A cgroup v1 `memory.limit_in_bytes`.
    CgroupV1,
    /// `RLIMIT_AS`, the address-space limit (`ulimit -v`).
    RlimitAs,
    /// `RLIMIT_DATA`, the data-segment limit (`ulimit -d`).
    RlimitData,
    /// Half of the physical memory.
    Physical,
    /// The `HRC_MEMORY_BUDGET` environment variable.
    Override,
}

impl MemoryLimitKind {
    /// The limit's name in messages (`cgroup memory.max`, `RLIMIT_AS`, …).
    pub fn name(self) -> &'static str {
        match self {
            MemoryLimitKind::CgroupV2 => "cgroup memory.max",
            MemoryLimitKind::CgroupV1 => "cgroup memory.limit_in_bytes",
            MemoryLimitKind::RlimitAs => "RLIMIT_AS (ulimit -v)",
            MemoryLimitKind::RlimitData => "RLIMIT_DATA (ulimit -d)",
            MemoryLimitKind::Physical => "half the physical memory",
            MemoryLimitKind::Override => BUDGET_ENV,
        }
    }
}

/// One memory limit that applies to the process.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct MemoryLimit {
    /// Which limit.
    pub kind: MemoryLimitKind,
    /// Where it was read (a file, or the environment variable).
    pub source: String,
    /// The limit as set, bytes (`MemTotal` for [`MemoryLimitKind::Physical`]).
    pub limit_bytes: u64,
    /// What it leaves for a request, bytes: a cgroup limit whole, an rlimit less what the process
    /// already maps, half of `MemTotal`, the override as given.
    pub budget_bytes: u64,
}

impl std::fmt::Display for MemoryLimit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mib = |b: u64| b as f64 / 1048576.0;
        write!(
            f,
            "{} = {:.0} MiB, {:.0} MiB left ({})",
            self.kind.name(),
            mib(self.limit_bytes),
            mib(self.budget_bytes),
            self.source
        )
    }
}

/// The memory budget and the limit that set it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct MemoryBudget {
    /// The budget, bytes.
    pub bytes: u64,
    /// The limit that won (the smallest, or the override).
    pub winner: MemoryLimit,
    /// Every limit found, the winner included, smallest budget first.
    pub limits: Vec<MemoryLimit>,
}

impl MemoryBudget {
    /// Where the budget comes from, for messages: `cgroup memory.max = 256 MiB
    /// (/sys/fs/cgroup/job/memory.max); set HRC_MEMORY_BUDGET to change it`.
    pub fn describe(&self) -> String {
        let w = &self.winner;
        match w.kind {
            MemoryLimitKind::Override => format!("{BUDGET_ENV} = {}", w.source),
            MemoryLimitKind::Physical => {
                format!("half the physical memory; set {BUDGET_ENV} to change it")
            }
            _ => format!(
                "{} = {:.0} MiB ({}); set {BUDGET_ENV} to change it",
                w.kind.name(),
                w.limit_bytes as f64 / 1048576.0,
                w.source
            ),
        }
    }

    /// Detects the budget from the files and the environment value of `sources`.
    pub fn detect(sources: &BudgetSources) -> Result<MemoryBudget> {
        let mut limits = cgroup_limits(sources);
        limits.extend(rlimits(sources));
        limits.push(physical(sources));
        limits.sort_by_key(|l| l.budget_bytes);
        let winner = match &sources.env {
            Some(v) => {
                let bytes = parse_size(v).ok_or_else(|| BadBudgetEnv { found: v.clone() })?;
                MemoryLimit {
                    kind: MemoryLimitKind::Override,
                    source: v.clone(),
                    limit_bytes: bytes,
                    budget_bytes: bytes,
                }
            }
            None => limits[0].clone(),
        };
        Ok(MemoryBudget {
            bytes: winner.budget_bytes,
            winner,
            limits,
        })
    }
}

/// Where [`MemoryBudget::detect`] reads: the `/proc/self` folder, the cgroup file-system root and
/// the value of `HRC_MEMORY_BUDGET` (tests point these at a fake tree).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BudgetSources {
    /// `/proc/self` (holds `cgroup`, `limits`, `status`).
    pub proc_self: PathBuf,
    /// `/proc/meminfo`.
    pub meminfo: PathBuf,
    /// `/sys/fs/cgroup`.
    pub cgroup_root: PathBuf,
    /// The override's value, if set.
    pub env: Option<String>,
}

impl BudgetSources {
    /// This process's files and environment.
    pub fn system() -> Self {
        Self {
            proc_self: "/proc/self".into(),
            meminfo: "/proc/meminfo".into(),
            cgroup_root: "/sys/fs/cgroup".into(),
            env: std::env::var(BUDGET_ENV).ok(),
        }
    }
}

/// The memory budget of this process ([`MemoryBudget::detect`] on [`BudgetSources::system`]).
/// The one function the CLI, Python (`hrc.memory_budget()`) and the checks call.
pub fn read_memory_budget() -> Result<MemoryBudget> {
    MemoryBudget::detect(&BudgetSources::system())
}

/// A size in bytes with an optional `K`, `M`, `G` suffix (powers of 1024); `None` unless positive.
pub fn parse_size(s: &str) -> Option<u64> {
    let s = s.trim();
    let (num, mult) = match s.chars().last()?.to_ascii_uppercase() {
        'K' => (&s[..s.len() - 1], 1024.0),
        'M' => (&s[..s.len() - 1], 1024.0 * 1024.0),
        'G' => (&s[..s.len() - 1], 1024.0 * 1024.0 * 1024.0),
        _ => (s, 1.0),
    };
    let v: f64 = num.trim().parse().ok()?;
    let b = v * mult;
    (b.is_finite() && b >= 1.0 && b < u64::MAX as f64).then_some(b as u64)
}

/// `path` and its ancestors up to (and with) the root, as relative paths (`a/b`, `a`, ``).
fn ancestors(cg_path: &str) -> Vec<PathBuf> {
    let rel = Path::new(cg_path.trim_start_matches('/'));
    rel.ancestors().map(Path::to_path_buf).collect()
}

/// A limit file's value: `None` for `max`, a v1 "no limit", or a file that is absent or unreadable.
fn read_limit(file: &Path) -> Option<u64> {
    let text = std::fs::read_to_string(file).ok()?;
    let v: u64 = text.trim().parse().ok()?;
    (v < V1_UNLIMITED).then_some(v)
}

/// The cgroup memory limits of the process's cgroup and its ancestors (v2 and v1).
fn cgroup_limits(src: &BudgetSources) -> Vec<MemoryLimit> {
    let Ok(text) = std::fs::read_to_string(src.proc_self.join("cgroup")) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for line in text.lines() {
        let mut parts = line.splitn(3, ':');
        let (Some(id), Some(ctrls), Some(path)) = (parts.next(), parts.next(), parts.next()) else {
            continue;
        };
        let candidates: Vec<(MemoryLimitKind, PathBuf, &str)> = if id == "0" && ctrls.is_empty() {
            // The unified hierarchy, at the root or (hybrid systems) under `unified`.
            vec![
                (
                    MemoryLimitKind::CgroupV2,
                    src.cgroup_root.clone(),
                    "memory.max",
                ),
                (
                    MemoryLimitKind::CgroupV2,
                    src.cgroup_root.join("unified"),
                    "memory.max",
                ),
            ]
        } else if ctrls.split(',').any(|c| c == "memory") {
            // Mounted under the controller list (`cpu,memory`) or, usually, `memory`.
            let mut v = vec![(
                MemoryLimitKind::CgroupV1,
                src.cgroup_root.join("memory"),
                "memory.limit_in_bytes",
            )];
            if ctrls != "memory" {
                v.push((
                    MemoryLimitKind::CgroupV1,
                    src.cgroup_root.join(ctrls),
                    "memory.limit_in_bytes",
                ));
            }
            v
        } else {
            continue;
        };
        for (kind, base, file) in candidates {
            for rel in ancestors(path) {
                let f = base.join(&rel).join(file);
                if let Some(v) = read_limit(&f) {
                    out.push(MemoryLimit {
                        kind,
                        source: f.display().to_string(),
                        limit_bytes: v,
                        budget_bytes: v,
                    });
                }
            }
        }
    }
    // The smallest of each kind is the one that binds.
    out.sort_by_key(|l| l.budget_bytes);
    let mut kept: Vec<MemoryLimit> = Vec::new();
    for l in out {
        if !kept.iter().any(|k| k.kind == l.kind) {
            kept.push(l);
        }
    }
    kept
}

/// `key` of `/proc/self/status` (`VmSize:  1234 kB`), bytes.
fn status_bytes(src: &BudgetSources, key: &str) -> u64 {
    std::fs::read_to_string(src.proc_self.join("status"))
        .ok()
        .and_then(|t| {
            t.lines()
                .find_map(|l| l.strip_prefix(key))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        })
        .map_or(0, |kb| kb * 1024)
}

/// The soft `RLIMIT_AS` and `RLIMIT_DATA` of `/proc/self/limits`, when set.
fn rlimits(src: &BudgetSources) -> Vec<MemoryLimit> {
    let Ok(text) = std::fs::read_to_string(src.proc_self.join("limits")) else {
        return Vec::new();
    };
    let file = src.proc_self.join("limits").display().to_string();
    let mut out = Vec::new();
    for (prefix, kind, used) in [
        ("Max address space", MemoryLimitKind::RlimitAs, "VmSize:"),
        ("Max data size", MemoryLimitKind::RlimitData, "VmData:"),
    ] {
        let soft = text
            .lines()
            .find_map(|l| l.strip_prefix(prefix))
            .and_then(|rest| rest.split_whitespace().next())
            .and_then(|v| v.parse::<u64>().ok());
        if let Some(limit) = soft {
            out.push(MemoryLimit {
                kind,
                source: format!("{file}: {prefix}"),
                limit_bytes: limit,
                budget_bytes: limit.saturating_sub(status_bytes(src, used)),
            });
        }
    }
    out
}

/// Half of `MemTotal`.
fn physical(src: &BudgetSources) -> MemoryLimit {
    let total = std::fs::read_to_string(&src.meminfo)
        .ok()
        .and_then(|t| {
            t.lines()
                .find_map(|l| l.strip_prefix("MemTotal:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        })
        .map_or(8 << 30, |kb| kb * 1024);
    MemoryLimit {
        kind: MemoryLimitKind::Physical,
        source: format!("{}: MemTotal", src.meminfo.display()),
        limit_bytes: total,
        budget_bytes: total / 2,
    }
}
