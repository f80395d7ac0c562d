//! `hrc plan`, `run`, `compare` and `sweep`: argument handling and printing around the `hrc` API.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::print;
use crate::term::outln;
use crate::{Failure, Format, Ui};

/// The default output folder: `out/<scenario file stem>`, or `out/paper` for the built-in scenario.
pub fn default_out(scenario: Option<&Path>) -> PathBuf {
    let stem = scenario
        .and_then(|p| p.file_stem())
        .and_then(|s| s.to_str())
        .unwrap_or("paper");
    PathBuf::from("out").join(stem)
}

pub fn cmd_plan(
    ui: Ui,
    scenario: Option<&Path>,
    out: Option<PathBuf>,
    dt: f64,
) -> Result<(), Failure> {
    let sc = hrc::load(scenario)?;
    crate::budget::check_plan(&sc, dt)?;
    let p = hrc::plan(&sc, &hrc::PlanOptions { dt })?;
    let dir = out.unwrap_or_else(|| default_out(scenario));
    hrc::write_plan(&p, sc.name(), &dir)?;
    if !p.status().is_ok() {
        let what = if p.summary.status == "out-of-memory" {
            "planning ran out of memory (the allocator refused the planner's steps; `hrc info` prints the memory limits)"
        } else {
            "planning did not converge"
        };
        return Err(Failure::Runtime(format!(
            "{what} (status {}); summary in {}",
            p.summary.status,
            dir.join("summary.json").display()
        )));
    }
    ui.log(1, print::plan_stats(&p.summary));
    ui.info(print::plan_line(sc.name(), &p.summary, &dir));
    Ok(())
}

/// `hrc replay SCENARIO LOG.csv [--out DIR]`: parsing only; the replay is `hrc::replay`.
pub fn cmd_replay(
    ui: Ui,
    scenario: &Path,
    log: &Path,
    out: Option<PathBuf>,
) -> Result<(), Failure> {
    let sc = hrc::load(Some(scenario))?;
    let r = hrc::replay(&sc, log)?;
    let dir = out.unwrap_or_else(|| {
        let mut d = default_out(Some(scenario)).into_os_string();
        d.push("_replay");
        PathBuf::from(d)
    });
    hrc::write_replay(&r, sc.name(), &dir)?;
    match &r.status {
        hrc::RunStatus::Diverged { t, reason } => Err(Failure::Runtime(format!(
            "the controller stopped at t = {t} s after {} ticks: {reason}; rows so far in {}",
            r.ticks,
            dir.join("replay.csv").display()
        ))),
        _ => {
            ui.info(format!(
                "replayed {} ticks into {}",
                r.ticks,
                dir.join("replay.csv").display()
            ));
            Ok(())
        }
    }
}

/// The options of `hrc run` that the command line gives.
pub struct RunArgs {
    pub scenario: Option<PathBuf>,
    pub out: Option<PathBuf>,
    pub controller: Option<hrc::ControllerKind>,
    pub dt: f64,
    pub no_report: bool,
    pub online: bool,
    /// Also write `run.mcap` (the series are then held in memory).
    pub mcap: bool,
}

pub fn cmd_run(ui: Ui, a: RunArgs) -> Result<(), Failure> {
    let started = Instant::now();
    if a.scenario.is_none() && !a.online && a.controller.is_none() {
        return cmd_demo(ui, a, started);
    }
    let sc = hrc::load(a.scenario.as_deref())?;
    // Resolved once: the budget, the run and its files all read this value.
    let res = hrc::resolve(&sc)?;
    // Streamed (flat memory) only without figures and without a bag.
    let streamed = a.no_report && !a.mcap;
    if a.online {
        crate::budget::check_online(&res, streamed)?;
    } else {
        crate::budget::check_run(&res, a.dt, streamed)?;
    }
    let bar = ui.progress(2, if a.online { "online" } else { "simulating" });
    let opts = hrc::RunOptions {
        controller: a.controller,
        dt: a.dt,
        online: a.online,
    };
    let dir = a.out.unwrap_or_else(|| default_out(a.scenario.as_deref()));
    let figures = !a.no_report;
    let r = if !streamed {
        let r = hrc::run_resolved(&res, &opts)?;
        bar.inc(1);
        bar.set_message("report");
        let w = hrc::WriteOptions { figures };
        if a.mcap && r.status().is_ok() {
            hrc::write_run_with_bag(&sc, &r, &dir, &w)?;
        } else {
            hrc::write_run(&r, &dir, &w)?;
        }
        r
    } else {
        // No figures: the rows stream to disk, memory stays flat in sim.duration (online too).
        hrc::run_streamed(&res, &opts, &dir)?
    };
    bar.finish_and_clear();
    if !r.status().is_ok() {
        return Err(run_failure(&r.summary, &dir));
    }
    if let Some(cl) = &r.closed_loop {
        ui.log(1, print::reference_stats(&cl.result.reference));
    }
    for line in print::run_lines(&r.summary, started.elapsed().as_secs_f64(), &dir) {
        ui.info(line);
    }
    for w in &r.summary.warnings {
        ui.log(0, format!("warning: {w}"));
    }
    ui.log(2, counts_line());
    Ok(())
}

/// `-vv`: how often the scenario was parsed and the robot built (once each per run).
fn counts_line() -> String {
    let c = hrc::build_counts();
    format!(
        "configuration: scenario parsed {}x, robot built {}x",
        c.scenario_parses, c.robot_builds
    )
}

/// `hrc run` without a scenario: the paper's literal configuration and the recommended one on the
/// same plan, side by side.
fn cmd_demo(ui: Ui, a: RunArgs, started: Instant) -> Result<(), Failure> {
    crate::budget::check_run(&hrc::resolve(&hrc::load(None)?)?, a.dt, false)?;
    let bar = ui.progress(2, "simulating");
    let d = hrc::demo(&hrc::RunOptions {
        dt: a.dt,
        ..Default::default()
    })?;
    bar.inc(1);
    bar.set_message("report");
    let dir = a.out.unwrap_or_else(|| default_out(None));
    let w = hrc::WriteOptions {
        figures: !a.no_report,
    };
    if a.mcap && d.literal.status().is_ok() {
        hrc::write_demo_with_bag(&d, &dir, &w)?;
    } else {
        hrc::write_demo(&d, &dir, &w)?;
    }
    bar.finish_and_clear();
    for s in [&d.literal.summary, &d.recommended.summary] {
        if !s.status.is_ok() {
            return Err(run_failure(s, &dir));
        }
    }
    let elapsed = started.elapsed().as_secs_f64();
    for line in print::demo_lines(&d, elapsed, &dir) {
        ui.info(line);
    }
    for w in &d.literal.summary.warnings {
        ui.log(0, format!("warning (paper as printed): {w}"));
    }
    for w in &d.recommended.summary.warnings {
        ui.log(0, format!("warning (recommended): {w}"));
    }
    Ok(())
}

fn run_failure(s: &hrc::RunSummary, dir: &Path) -> Failure {
    let what = match s.status {
        hrc::Status::PlanFailed => "planning failed",
        _ if s.online.is_some() => "the online run did not complete",
        _ => "the closed loop diverged",
    };
    Failure::Runtime(format!(
        "{what} ({}); summary in {}",
        s.status_detail.as_deref().unwrap_or(s.status.as_str()),
        dir.join("summary.json").display()
    ))
}

pub fn cmd_sweep(
    ui: Ui,
    scenario: &Path,
    opts: hrc::SweepOptions,
    out: Option<PathBuf>,
    format: Format,
) -> Result<(), Failure> {
    let started = Instant::now();
    let sc = hrc::load(Some(scenario))?;
    let share = opts.shard.runs(opts.runs).len();
    crate::budget::check_sweep(&sc, share)?;
    let bar = ui.progress(share as u64, "runs");
    let s = hrc::sweep_with(&sc, &opts, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let dir = out.unwrap_or_else(|| default_out(Some(scenario)));
    hrc::write_sweep(&s, &dir)?;
    match format {
        Format::Json => outln!("{}", serde_json::to_string(&s.summary).unwrap_or_default()),
        Format::Text => {
            for line in print::sweep_lines(&s, started.elapsed().as_secs_f64()) {
                outln!("{line}");
            }
            ui.log(0, format!("wrote {}", dir.join(s.file_name()).display()));
        }
    }
    ui.log(2, counts_line());
    Ok(())
}

pub fn cmd_compare(
    ui: Ui,
    scenario: Option<&Path>,
    out: Option<PathBuf>,
    format: Format,
) -> Result<(), Failure> {
    let sc = hrc::load(scenario)?;
    let bar = ui.progress(hrc::ControllerKind::ALL.len() as u64, "controllers");
    let c = hrc::compare_with(&sc, &|name| {
        bar.set_message(name.to_string());
        bar.inc(1);
    })?;
    bar.finish_and_clear();
    let dir = out.unwrap_or_else(|| default_out(scenario));
    hrc::write_compare(&c, &dir, &hrc::WriteOptions::default())?;
    match format {
        Format::Json => outln!("{}", serde_json::to_string(&c).map_err(Failure::runtime)?),
        Format::Text => {
            for line in print::compare_table(&c.rows) {
                outln!("{line}");
            }
            ui.log(0, format!("wrote {}", dir.join("compare.csv").display()));
        }
    }
    Ok(())
}

/// `hrc schema`: the scenario format's JSON Schema, or with `--markdown` its reference table.
pub(crate) fn cmd_schema(markdown: bool) -> Result<(), Failure> {
    if markdown {
        outln!("{}", hrc::scenario_reference_markdown().trim_end());
    } else {
        let text =
            serde_json::to_string_pretty(&hrc::scenario_schema()).map_err(Failure::runtime)?;
        outln!("{text}");
    }
    Ok(())
}
