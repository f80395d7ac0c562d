//! Writing results: every file goes through one [`hrc_io::Staged`] set per call, so a folder holds
//! either the complete new result set or the old one.

use std::path::{Path, PathBuf};

use hrc_io::Staged;
use serde::Serialize;

use crate::compare::CompareReport;
use crate::csv_text::{compare_csv, plan_csv, serialized_csv};
use crate::error::{Error, Result};
use crate::plan::PlanReport;
use crate::run::{ClosedLoop, RunReport, RunSummary};
use crate::series::{arm_frames, plan_series, tracking_series};
use crate::status::Status;
use crate::sweep::SweepReport;

/// Options of the writers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct WriteOptions {
    /// Draw the figures, the arm animation and `report.html` (default true).
    pub figures: bool,
}

impl Default for WriteOptions {
    fn default() -> Self {
        Self { figures: true }
    }
}

/// A staged result set in `dir`, with errors that name the folder.
pub(crate) struct Out<'a> {
    dir: &'a Path,
    staged: Staged,
}

impl<'a> Out<'a> {
    pub(crate) fn new(dir: &'a Path) -> Result<Self> {
        Ok(Self {
            dir,
            staged: Staged::new(dir).map_err(Error::io(dir))?,
        })
    }
    pub(crate) fn file(&mut self, name: &str, bytes: &[u8]) -> Result<()> {
        self.staged.write(name, bytes).map_err(Error::io(self.dir))
    }
    /// Stages `value` as pretty-printed JSON, keys in the order of the struct fields.
    pub(crate) fn json(&mut self, name: &str, value: &impl Serialize) -> Result<()> {
        let text = serde_json::to_string_pretty(value).map_err(|e| Error::Io {
            path: self.dir.join(name),
            source: std::io::Error::other(e),
        })?;
        self.file(name, text.as_bytes())
    }
    fn files(&mut self, files: &[hrc_report::ReportFile]) -> Result<()> {
        for (name, bytes) in files {
            self.file(name, bytes)?;
        }
        Ok(())
    }
    pub(crate) fn commit(self) -> Result<Vec<PathBuf>> {
        self.staged.commit().map_err(Error::io(self.dir))
    }
}

/// `summary.json` of `hrc plan`.
#[derive(Serialize)]
struct PlanFile<'a> {
    scenario: &'a str,
    status: Status,
    plan: &'a crate::plan::PlanSummary,
}

/// Writes `plan.csv` (when the plan converged) and `summary.json` into `dir`.
pub fn write_plan(p: &PlanReport, scenario: &str, dir: &Path) -> Result<Vec<PathBuf>> {
    let mut out = Out::new(dir)?;
    if p.status().is_ok() {
        out.file("plan.csv", plan_csv(p).as_bytes())?;
    }
    out.json(
        "summary.json",
        &PlanFile {
            scenario,
            status: p.status(),
            plan: &p.summary,
        },
    )?;
    out.commit()
}

/// Writes what `hrc run` writes into `dir`: offline `plan.csv`, `tracking.csv`,
/// `human_force.csv`, or online `online.csv`, `offline.csv`; with `opts.figures` the figures,
/// `arm.gif` and `report.html`; always `summary.json` (the serde form of `r.summary`, plus any
/// warning of the report stage). Files of a run that did not complete are left out.
pub fn write_run(r: &RunReport, dir: &Path, opts: &WriteOptions) -> Result<Vec<PathBuf>> {
    let mut out = Out::new(dir)?;
    let summary = stage_run(&mut out, r, opts, &Extras::default())?;
    out.json("summary.json", &summary)?;
    out.commit()
}

/// What a report shows beyond one run: labelled runs drawn together in `compare_tracking`, and a
/// side-by-side table.
#[derive(Default)]
pub(crate) struct Extras {
    pub compare: Vec<(String, hrc_report::TrackingSeries)>,
    pub side_by_side: Option<hrc_report::SideBySide>,
}

/// Stages the files of [`write_run`] except `summary.json`, and returns the summary to write.
pub(crate) fn stage_run(
    out: &mut Out<'_>,
    r: &RunReport,
    opts: &WriteOptions,
    extras: &Extras,
) -> Result<RunSummary> {
    let mut summary = r.summary.clone();
    if let Some(p) = &r.plan {
        if p.status().is_ok() {
            out.file("plan.csv", plan_csv(p).as_bytes())?;
        }
    }
    if let (Some(p), Some(cl)) = (&r.plan, &r.closed_loop) {
        if cl.result.status.is_ok() {
            stage_closed_loop(out, cl, "")?;
            if opts.figures {
                out.files(&offline_report(r, p, cl, extras, &mut summary.warnings)?)?;
            }
        }
    }
    if let Some(o) = &r.online {
        if r.status().is_ok() {
            out.file("online.csv", hrc_online::online_csv(&o.online).as_bytes())?;
            out.file("offline.csv", hrc_online::online_csv(&o.offline).as_bytes())?;
            if opts.figures {
                out.files(&online_report(r, o)?)?;
            }
        }
    }
    Ok(summary)
}

/// Stages `<prefix>tracking.csv` and `<prefix>human_force.csv` of a completed closed loop.
pub(crate) fn stage_closed_loop(out: &mut Out<'_>, cl: &ClosedLoop, prefix: &str) -> Result<()> {
    let tracking = hrc_sim::tracking_csv(&cl.result)?;
    out.file(&format!("{prefix}tracking.csv"), tracking.as_bytes())?;
    let force = hrc_sim::human_force_csv(&cl.result)?;
    out.file(&format!("{prefix}human_force.csv"), force.as_bytes())
}

/// The report input of a run: name, scenario text, metrics from the summary, status, warnings.
fn report_input(r: &RunReport, summary: &RunSummary) -> Result<hrc_report::ReportInput> {
    let json = serde_json::to_value(summary).map_err(|e| Error::Io {
        path: "summary.json".into(),
        source: std::io::Error::other(e),
    })?;
    Ok(hrc_report::ReportInput {
        scenario_name: r.scenario_name.clone(),
        scenario_toml: r.scenario_toml.clone(),
        metrics: hrc_report::metrics_from_json(&json),
        status: summary.status.to_string(),
        warnings: summary.warnings.clone(),
        ..Default::default()
    })
}

/// The figures, the animation and `report.html` of an offline run (`compare`: labelled runs drawn
/// together in `compare_tracking`, a side-by-side table). A failed animation is a warning added to `warnings`.
pub(crate) fn offline_report(
    r: &RunReport,
    p: &PlanReport,
    cl: &ClosedLoop,
    extras: &Extras,
    warnings: &mut Vec<String>,
) -> Result<Vec<hrc_report::ReportFile>> {
    let ps = plan_series(&p.plan, &p.times, &p.rows);
    let ts = tracking_series(&cl.result);
    let arm = match arm_frames(&p.plan, &cl.model, &cl.result) {
        Some(Ok(a)) => Some(a),
        Some(Err(e)) => {
            warnings.push(format!("no animation: {e}"));
            None
        }
        None => None,
    };
    let mut summary = r.summary.clone();
    summary.warnings = warnings.clone();
    let meta = hrc_report::ReportInput {
        side_by_side: extras.side_by_side.clone(),
        ..report_input(r, &summary)?
    };
    let (_, files) = hrc_report::build_report(
        &hrc_report::ReportSources {
            plan: Some(&ps),
            tracking: Some(&ts),
            compare: &extras.compare,
            arm: arm.as_ref(),
        },
        meta,
        &hrc_report::FigureOptions::default(),
        &hrc_report::AnimationOptions {
            title: format!("{}: arm following the plan", r.scenario_name),
            ..Default::default()
        },
    )?;
    Ok(files)
}

/// The overlay figures and `report.html` of an online run.
fn online_report(
    r: &RunReport,
    o: &crate::online::OnlineRuns,
) -> Result<Vec<hrc_report::ReportFile>> {
    let figures: Vec<hrc_report::Figure> =
        crate::online_figures::overlay_figures(&o.online, &o.offline)
            .iter()
            .map(hrc_report::render)
            .collect::<std::result::Result<_, _>>()?;
    let mut summary = r.summary.clone();
    summary.warnings.clear();
    let meta = hrc_report::ReportInput {
        figures,
        ..report_input(r, &summary)?
    };
    Ok(hrc_report::report_files(&meta)?)
}

/// Writes `compare.csv` and, when at least one run completed, `compare_tracking.png`/`.svg`.
pub fn write_compare(c: &CompareReport, dir: &Path, opts: &WriteOptions) -> Result<Vec<PathBuf>> {
    let mut out = Out::new(dir)?;
    out.file("compare.csv", compare_csv(c)?.as_bytes())?;
    let series: Vec<(String, hrc_report::TrackingSeries)> = c
        .runs
        .iter()
        .filter(|cl| cl.result.status.is_ok())
        .map(|cl| {
            (
                cl.result.metrics.controller.clone(),
                tracking_series(&cl.result),
            )
        })
        .collect();
    if opts.figures && !series.is_empty() {
        let fig = hrc_report::compare_tracking(&series, &hrc_report::FigureOptions::default())
            .and_then(|s| hrc_report::render(&s))?;
        out.files(&hrc_report::figure_files(&[fig]))?;
    }
    out.commit()
}

/// Writes the shard's rows as `sweep.csv` (or `sweep_<i>_of_<K>.csv`, see
/// [`SweepReport::file_name`]).
pub fn write_sweep(s: &SweepReport, dir: &Path) -> Result<Vec<PathBuf>> {
    let mut out = Out::new(dir)?;
    let name = s.file_name();
    out.file(&name, serialized_csv(&name, &s.rows)?.as_bytes())?;
    out.commit()
}
