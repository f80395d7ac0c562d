//! `hrc sweep SCENARIO …` (one shard of a randomized sweep) and `hrc sweep merge SHARD_CSV… --out FILE`
//! (the checked merge of shard CSVs, `hrc_online::merge_shards`; `docs/CLUSTER.md`).

use std::path::PathBuf;
use std::time::Instant;

use hrc_online::{Shard, SweepSummary, SweepTable};

use crate::{load, online_failure, Failure, Format, Ui};

/// Arguments of `hrc sweep`.
#[derive(clap::Args)]
#[command(
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true,
    after_help = "Examples:\n  hrc sweep scenarios/handover_change.toml --runs 1000 --seed 7\n  hrc sweep scenarios/handover_change.toml --runs 1000 --seed 7 --shard 0/4   # one of 4 batch jobs\n  hrc sweep merge out/handover_change/sweep_*_of_4.csv --out sweep.csv\n\nEvery sweep CSV starts with a line `# hrc-sweep v1 scenario_sha256=… seed=… runs=… shard=i/K`.\nThe merge checks that the shards 0..K-1 of one scenario, seed and run count are all present once\nand complete, and writes the same bytes as the unsharded sweep (exit 2 naming a missing,\nduplicate, foreign or incomplete shard)."
)]
pub struct SweepArgs {
    #[command(subcommand)]
    action: Option<SweepAction>,
    /// Scenario file (TOML) with `[online]` and `[human_agent]` sections.
    #[arg(required = true)]
    scenario: Option<PathBuf>,
    /// Number of runs in the whole sweep (1 ..= 10 000 000).
    #[arg(long, default_value_t = 100)]
    runs: usize,
    /// Seed of the randomization (each run's generator is seeded from (seed, run index)).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// This process's share of the runs, `i/K` (0 ≤ i < K): runs ⌊i·runs/K⌋ .. ⌊(i+1)·runs/K⌋.
    #[arg(long, default_value = "0/1")]
    shard: String,
    /// Output folder (default: out/<scenario name>/); the file is sweep.csv or sweep_<i>_of_<K>.csv.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Output format of the summary.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

#[derive(clap::Subcommand)]
enum SweepAction {
    /// Merge the shard CSVs of one sweep into its unsharded sweep.csv, checked for completeness.
    Merge {
        /// The shard CSVs (any order), e.g. sweep_0_of_4.csv … sweep_3_of_4.csv.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// The merged CSV to write.
        #[arg(long)]
        out: PathBuf,
        /// Output format of the summary.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
}

/// Runs `hrc sweep` or `hrc sweep merge`.
pub fn run(ui: Ui, mut a: SweepArgs) -> Result<(), Failure> {
    match (a.action.take(), a.scenario.take()) {
        (Some(SweepAction::Merge { shards, out, format }), _) => merge(ui, &shards, out, format),
        (None, Some(scenario)) => sweep(ui, &a, scenario),
        (None, None) => Err(Failure::Input(
            "hrc sweep: expected a scenario file or `merge`".into(),
        )),
    }
}

fn sweep(ui: Ui, a: &SweepArgs, scenario: PathBuf) -> Result<(), Failure> {
    let started = Instant::now();
    fn flag(flag: &'static str) -> impl Fn(hrc_online::OnlineError) -> Failure {
        move |e| Failure::Input(format!("{flag}: {e}"))
    }
    let shard = Shard::parse(&a.shard).map_err(flag("--shard"))?;
    hrc_online::check_runs(a.runs).map_err(flag("--runs"))?;
    let sc = load(Some(&scenario))?;
    let range = shard.runs(a.runs);
    let bar = ui.progress(range.len() as u64, "runs");
    let t = hrc_online::sweep_table(&sc, a.runs, a.seed, shard, &|| bar.inc(1))
        .map_err(online_failure)?;
    bar.finish_and_clear();
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(sc.slug()));
    std::fs::create_dir_all(&dir).map_err(Failure::runtime)?;
    let path = dir.join(shard.file_name());
    hrc_online::write_sweep_csv(&path, &t).map_err(online_failure)?;
    if t.rows.is_empty() {
        // Said on stderr even with --quiet / --format json: an empty shard is legal but rarely meant.
        eprintln!(
            "note: shard {shard} of {} runs is empty (K > runs); wrote the header-only {}",
            a.runs,
            path.display()
        );
    }
    let heading = format!(
        "runs {}..{} of {} (seed {}, shard {shard}) in {:.1} s",
        range.start,
        range.end,
        a.runs,
        a.seed,
        started.elapsed().as_secs_f64()
    );
    report(ui, a.format, &heading, &t, &path);
    Ok(())
}

fn merge(ui: Ui, shards: &[PathBuf], out: PathBuf, format: Format) -> Result<(), Failure> {
    let started = Instant::now();
    let inputs = hrc_online::read_shards(shards).map_err(online_failure)?;
    let t = hrc_online::merge_shards(&inputs).map_err(online_failure)?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(Failure::runtime)?;
    }
    hrc_online::write_sweep_csv(&out, &t).map_err(online_failure)?;
    let heading = format!(
        "merged {} shards: runs 0..{} of {} (seed {}, scenario sha256 {}…) in {:.2} s",
        inputs.len(),
        t.meta.runs,
        t.meta.runs,
        t.meta.seed,
        &t.meta.scenario_sha256[..12],
        started.elapsed().as_secs_f64()
    );
    report(ui, format, &heading, &t, &out);
    Ok(())
}

/// The summary table of a sweep (the same for a shard, the unsharded sweep and a merge).
fn report(ui: Ui, format: Format, heading: &str, t: &SweepTable, path: &std::path::Path) {
    let s = hrc_online::summarize(&t.rows);
    match format {
        Format::Json => println!("{}", serde_json::to_string(&s).unwrap_or_default()),
        Format::Text => {
            println!("{heading}");
            for line in summary_lines(&s) {
                println!("{line}");
            }
            ui.log(0, format!("wrote {}", path.display()));
        }
    }
}

fn summary_lines(s: &SweepSummary) -> Vec<String> {
    let mm = |x: f64| {
        if x.is_finite() {
            format!("{:.1} mm", x * 1e3)
        } else {
            "n/a".into()
        }
    };
    let mut lines = vec![format!(
        "success rate {:.1} % ({}/{}), median final distance {}, worst {}, max force {:.1} N, mean re-sweeps {:.2}",
        100.0 * s.success_rate,
        s.successes,
        s.runs,
        mm(s.median_final_distance),
        mm(s.max_final_distance),
        s.max_force,
        s.mean_replans
    )];
    lines.extend(
        s.failure_modes
            .iter()
            .map(|(mode, n)| format!("  failure mode {mode}: {n}")),
    );
    lines
}
