//! `tracking.csv`, the four-controller comparison and `compare.csv`.

use hrc_control::{build_controller, ControllerKind, ControllerSettings};
use hrc_io::CsvRow;
use hrc_planner::AnyPlan;
use hrc_robot::RobotModel;
use serde::Serialize;

use crate::error::SimError;
use crate::settings::SimSettings;
use crate::sim::run_closed_loop;
use crate::sim_result::{Metrics, SimResult};

/// Header of `tracking.csv` for `n` joints. For n = 2 exactly
/// `t,q1,q2,q_ref1,q_ref2,dq1,dq2,dq_ref1,dq_ref2,e1,e2,ec1,ec2,tau1,tau2,kR`
/// (`q_ref` = reference position, `dq` = velocity, `dq_ref` = reference velocity; rad, rad/s, N·m;
/// names as in docs/NOTATION.md, "Column names").
pub fn tracking_header(n: usize) -> Vec<String> {
    let mut h = vec!["t".to_string()];
    for p in ["q", "q_ref", "dq", "dq_ref", "e", "ec", "tau"] {
        h.extend((1..=n).map(|i| format!("{p}{i}")));
    }
    h.push("kR".into());
    h
}

/// Row `k` of `tracking.csv` into `row`.
fn tracking_row(result: &SimResult, k: usize, row: &mut CsvRow) {
    let s = &result.series;
    row.number(s.t[k]);
    for v in [&s.q, &s.q_d, &s.dq, &s.dq_d, &s.e, &s.e_c, &s.tau] {
        for &x in s.row(v, k) {
            row.number(x);
        }
    }
    row.number(s.k_r[k]);
}

/// The text of `tracking.csv`: header [`tracking_header`], one row per controller sample, numbers in
/// shortest round-trip form. A run that did not complete is refused with
/// [`SimError::NotCompleted`], so a diverged run is never written out as if it were valid.
pub fn tracking_csv(result: &SimResult) -> Result<String, SimError> {
    completed(result)?;
    csv_text(
        "tracking.csv",
        &tracking_header(result.series.n),
        result.series.len(),
        |k, row| tracking_row(result, k, row),
    )
}

/// Refuses a run that did not complete.
fn completed(result: &SimResult) -> Result<(), SimError> {
    if result.status.is_ok() {
        Ok(())
    } else {
        Err(SimError::NotCompleted {
            status: result.status.to_string(),
        })
    }
}

/// `header` and `rows` rows, each filled by `fill(k, row)`, as CSV text (`name` for messages).
fn csv_text(
    name: &str,
    header: &[String],
    rows: usize,
    mut fill: impl FnMut(usize, &mut CsvRow),
) -> Result<String, SimError> {
    let err = |e: &dyn std::fmt::Display| SimError::Io {
        path: name.into(),
        message: e.to_string(),
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header).map_err(|e| err(&e))?;
    let mut row = CsvRow::new();
    for k in 0..rows {
        row.clear();
        fill(k, &mut row);
        w.write_record(row.fields()).map_err(|e| err(&e))?;
    }
    let bytes = w.into_inner().map_err(|e| err(&e))?;
    String::from_utf8(bytes).map_err(|e| err(&e))
}

/// Header of `human_force.csv` for `n_e` force components: `t,f_h1..f_h{n_e},df_h1..df_h{n_e}`
/// (s, N, N/s); only `t` when `n_e = 0`.
pub fn human_force_header(n_e: usize) -> Vec<String> {
    let mut h = vec!["t".to_string()];
    for p in ["f_h", "df_h"] {
        h.extend((1..=n_e).map(|i| format!("{p}{i}")));
    }
    h
}

/// The text of `human_force.csv`: header [`human_force_header`] (`t,f_h1..f_h{n_e},df_h1..df_h{n_e}`), one row per controller
/// sample with the human force `f_h(t_k)` applied to the plant at that time (N, world axes, at the
/// end-effector frame origin; [`crate::TimeSeries::fh`]) and its rate `ḟ_h(t_k)` (N/s). With the
/// controller at the plant rate and zero-order hold, the plant's RK4 uses `f_k` at the step start,
/// `f_{k+1}` at its end and `(f_k + f_{k+1})/2 + Δt (ḟ_k − ḟ_{k+1})/8` at both midpoints, so an
/// independent simulator (fixtures/mujoco/replay_mujoco.py) can replay the run with exactly the
/// same external force (in `sim.continuous` mode the midpoints use the plan's exact half-step
/// samples instead). A run without the human force gives the header `t` and no rows, so that a
/// rerun into the same folder never leaves an old force file behind. Refuses a run that did not
/// complete.
pub fn human_force_csv(result: &SimResult) -> Result<String, SimError> {
    completed(result)?;
    let s = &result.series;
    let header = human_force_header(s.n_e);
    let rows = if s.n_e == 0 { 0 } else { s.len() };
    csv_text("human_force.csv", &header, rows, |k, row| {
        let r = k * s.n_e..(k + 1) * s.n_e;
        row.number(s.t[k]);
        for &v in s.fh[r.clone()].iter().chain(&s.fh_rate[r]) {
            row.number(v);
        }
    })
}

/// Streams `tracking.csv` and `human_force.csv` as the samples arrive: the same bytes as
/// [`tracking_csv`] and [`human_force_csv`] of the stored series (`n` joints; `n_e` force
/// components, 0 when `sim.human_force` is off, which gives the header `t` and no rows).
pub struct CsvSink<W: std::io::Write> {
    tracking: csv::Writer<W>,
    force: csv::Writer<W>,
    n_e: usize,
    row: CsvRow,
}

fn csv_err(name: &str, e: impl std::fmt::Display) -> SimError {
    SimError::Io {
        path: name.into(),
        message: e.to_string(),
    }
}

impl<W: std::io::Write> CsvSink<W> {
    /// Writes both headers.
    pub fn new(tracking: W, force: W, n: usize, n_e: usize) -> Result<Self, SimError> {
        let mut t = csv::Writer::from_writer(tracking);
        t.write_record(tracking_header(n))
            .map_err(|e| csv_err("tracking.csv", e))?;
        let mut f = csv::Writer::from_writer(force);
        f.write_record(human_force_header(n_e))
            .map_err(|e| csv_err("human_force.csv", e))?;
        Ok(Self {
            tracking: t,
            force: f,
            n_e,
            row: CsvRow::new(),
        })
    }

    /// Flushes both files and returns the writers (`tracking`, `force`).
    pub fn finish(self) -> Result<(W, W), SimError> {
        let t = self
            .tracking
            .into_inner()
            .map_err(|e| csv_err("tracking.csv", e))?;
        let f = self
            .force
            .into_inner()
            .map_err(|e| csv_err("human_force.csv", e))?;
        Ok((t, f))
    }
}

impl<W: std::io::Write> crate::SampleSink for CsvSink<W> {
    fn push(&mut self, s: &crate::Sample<'_>) -> Result<(), SimError> {
        let row = &mut self.row;
        row.clear();
        row.number(s.t);
        for v in [s.q, s.q_d, s.dq, s.dq_d, s.e, s.e_c, s.tau] {
            for &x in v {
                row.number(x);
            }
        }
        row.number(s.k_r);
        self.tracking
            .write_record(row.fields())
            .map_err(|e| csv_err("tracking.csv", e))?;
        if self.n_e > 0 {
            row.clear();
            row.number(s.t);
            for &v in s.fh.iter().chain(s.fh_rate) {
                row.number(v);
            }
            self.force
                .write_record(row.fields())
                .map_err(|e| csv_err("human_force.csv", e))?;
        }
        Ok(())
    }
}

/// The four controllers on one plan and plant.
#[derive(Debug, Clone, Serialize)]
pub struct CompareTable {
    /// One row per controller, in the order of [`ControllerKind::ALL`].
    pub rows: Vec<Metrics>,
}

impl CompareTable {
    /// The row of a controller by name (`neuro_pid`, …).
    pub fn row(&self, name: &str) -> Option<&Metrics> {
        self.rows.iter().find(|r| r.controller == name)
    }
}

/// Runs all four controllers ([`ControllerKind::ALL`]) on the same plan, nominal model `robot` and
/// plant `plant` (simulated as given: [`crate::plant_model`] builds it from `robot` and `sim`), each built from `controller` with only `kind` changed, and
/// returns their metrics.
pub fn compare_controllers(
    plan: &AnyPlan,
    robot: &RobotModel,
    plant: &RobotModel,
    controller: &ControllerSettings,
    sim: &SimSettings,
) -> Result<CompareTable, SimError> {
    sim.validate()?;
    let h = sim.controller_period();
    let mut rows = Vec::with_capacity(4);
    for kind in ControllerKind::ALL {
        let s = ControllerSettings {
            kind,
            ..controller.clone()
        };
        let mut c = build_controller(&s, robot, h)?;
        let r = run_closed_loop(plan, robot, plant, c.as_mut(), sim)?;
        rows.push(r.metrics);
    }
    Ok(CompareTable { rows })
}
