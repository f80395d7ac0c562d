//! [`sweep`]: randomized online runs in parallel, shardable (a facade over `hrc-online`).

use hrc_online::{SweepRow, SweepSummary};
use hrc_scenario::Scenario;
use rayon::prelude::*;
use serde::Serialize;

use crate::error::{Error, Result};

/// One share of a sweep: runs `[index·runs/count, (index+1)·runs/count)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Shard {
    /// This share, `0 ≤ index < count`.
    pub index: usize,
    /// Number of shares.
    pub count: usize,
}

impl Default for Shard {
    fn default() -> Self {
        Self { index: 0, count: 1 }
    }
}

impl std::str::FromStr for Shard {
    type Err = Error;
    /// Parses `i/K` with `0 ≤ i < K`.
    fn from_str(s: &str) -> Result<Self> {
        let bad = || Error::InvalidOption {
            option: "--shard".into(),
            expected: "i/K with 0 <= i < K".into(),
            found: s.into(),
        };
        let (a, b) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = a.trim().parse().map_err(|_| bad())?;
        let count: usize = b.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

/// Options of [`sweep`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct SweepOptions {
    /// Runs in the whole (unsharded) sweep, ≥ 1.
    pub runs: usize,
    /// Seed: run `j` is drawn from `(seed, j)` only.
    pub seed: u64,
    /// This process's share.
    pub shard: Shard,
}

/// The runs of one shard and their summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepReport {
    /// Scenario name.
    pub scenario: String,
    /// The options the sweep ran with.
    pub options: SweepOptions,
    /// First run index of this shard.
    pub first_run: usize,
    /// One past the last run index.
    pub end_run: usize,
    /// One row per run, in run order (`sweep.csv`).
    pub rows: Vec<SweepRow>,
    /// Success rate and failure modes.
    pub summary: SweepSummary,
}

impl SweepReport {
    /// `sweep.csv`, or `sweep_<i>_of_<K>.csv` for a shard.
    pub fn file_name(&self) -> String {
        let s = self.options.shard;
        if s.count == 1 {
            "sweep.csv".into()
        } else {
            format!("sweep_{}_of_{}.csv", s.index, s.count)
        }
    }
}

/// Runs the shard's randomized online runs in parallel (rayon); `progress` is called after each
/// run. The rows of the shards `0 … K−1` concatenate to the rows of the unsharded sweep.
pub fn sweep_with(
    sc: &Scenario,
    opts: &SweepOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<SweepReport> {
    let Shard { index, count } = opts.shard;
    if count == 0 || index >= count {
        return Err(Error::InvalidOption {
            option: "shard".into(),
            expected: "i/K with 0 <= i < K".into(),
            found: format!("{index}/{count}"),
        });
    }
    if opts.runs == 0 {
        return Err(Error::InvalidOption {
            option: "--runs".into(),
            expected: "at least 1".into(),
            found: "0".into(),
        });
    }
    let cfg = hrc_online::OnlineConfig::from_scenario(sc)?;
    cfg.validate()?;
    let (lo, hi) = (index * opts.runs / count, (index + 1) * opts.runs / count);
    let rows: Vec<SweepRow> = (lo..hi)
        .into_par_iter()
        .map(|j| {
            let r = hrc_online::sweep_run(&cfg, opts.seed, j);
            progress();
            r
        })
        .collect();
    Ok(SweepReport {
        scenario: sc.name.clone(),
        options: *opts,
        first_run: lo,
        end_run: hi,
        summary: hrc_online::summarize(&rows),
        rows,
    })
}

/// [`sweep_with`] without progress reports.
pub fn sweep(sc: &Scenario, opts: &SweepOptions) -> Result<SweepReport> {
    sweep_with(sc, opts, &|| {})
}
