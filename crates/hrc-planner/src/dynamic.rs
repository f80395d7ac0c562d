//! Runtime dispatch from an [`InteractionModel`] (task dimension `n_e` known at run time) to the
//! fixed-size planner.

use std::sync::Arc;

use hrc_model::{Boundary, InteractionModel};
use nalgebra::DVector;

use crate::plan::{Cursor, LtvProblem, Plan, PlanStats, PlanStatus};
use crate::solve::solve;
use crate::{PlanError, RiccatiSettings};

/// The state and input of a plan at one time ([`AnyPlan::eval`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanSample {
    /// State `X = [x; ẋ; f_h]` (positions in world coordinates; m, m/s, N).
    pub x: DVector<f64>,
    /// Input `u` of the plan.
    pub u: DVector<f64>,
}

/// Task-space samples of a plan, appended by [`AnyPlan::task_sample_into`]: `n_e` values per
/// sample in each series, sample after sample.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TaskSeries {
    /// Impedance position `x` (m, world coordinates).
    pub x: Vec<f64>,
    /// Velocity `ẋ` (m/s).
    pub xd: Vec<f64>,
    /// Acceleration `ẍ` (m/s²).
    pub xdd: Vec<f64>,
    /// Human force `f_h` (N).
    pub fh: Vec<f64>,
    /// Force rate `ḟ_h` (N/s).
    pub fh_rate: Vec<f64>,
}

impl TaskSeries {
    /// Empty series, each with room for `cap` values.
    pub fn with_capacity(cap: usize) -> Self {
        let v = || Vec::with_capacity(cap);
        Self {
            x: v(),
            xd: v(),
            xdd: v(),
            fh: v(),
            fh_rate: v(),
        }
    }
}

/// One task-space sample of a plan (see [`AnyPlan::task_point`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TaskPoint {
    /// Time, s (clamped to the horizon).
    pub t: f64,
    /// Impedance position `x_imp`, m.
    pub x: DVector<f64>,
    /// Velocity `ẋ_imp`, m/s.
    pub xd: DVector<f64>,
    /// Acceleration `ẍ_imp`, m/s².
    pub xdd: DVector<f64>,
    /// Human force `f_h`, N.
    pub fh: DVector<f64>,
}

/// A plan for a task space of dimension 1, 2 or 3 (`N = 3 n_e` states, `M = n_e` inputs).
// The variants differ in size by their fixed-size matrices; a plan is built once per solve, so the
// size is irrelevant and boxing would only add an indirection.
#[allow(clippy::large_enum_variant)]
#[derive(Clone)]
pub enum AnyPlan {
    /// `n_e = 1`.
    OneAxis(Plan<3, 1>),
    /// `n_e = 2`.
    Planar(Plan<6, 2>),
    /// `n_e = 3`.
    Spatial(Plan<9, 3>),
}

macro_rules! each {
    ($s:expr, $p:ident => $e:expr) => {
        match $s {
            AnyPlan::OneAxis($p) => $e,
            AnyPlan::Planar($p) => $e,
            AnyPlan::Spatial($p) => $e,
        }
    };
}

impl AnyPlan {
    /// Task-space dimension `n_e`.
    pub fn task_dim(&self) -> usize {
        match self {
            AnyPlan::OneAxis(_) => 1,
            AnyPlan::Planar(_) => 2,
            AnyPlan::Spatial(_) => 3,
        }
    }
    /// The numerical outcome.
    pub fn status(&self) -> PlanStatus {
        each!(self, p => p.status())
    }
    /// Statistics.
    pub fn stats(&self) -> &PlanStats {
        each!(self, p => p.stats())
    }
    /// The optimal cost `E`.
    pub fn cost(&self) -> f64 {
        each!(self, p => p.cost())
    }
    /// The plan's time span `[t0, tf]`, s.
    pub fn horizon(&self) -> crate::Horizon {
        each!(self, p => p.horizon())
    }
    /// The plan expressed in a world frame in which the task frame's origin sits at `origin`
    /// (m, length `n_e`): every accessor below ([`AnyPlan::sample`], [`AnyPlan::task_point`],
    /// [`AnyPlan::task_sample_into`], [`AnyPlan::eval`]) adds it to the positions `x_imp`;
    /// velocities, forces and inputs are unchanged. The planner itself works in the task frame, where
    /// the human model `K_d ḟ_h + K_p f_h = k_e x_d` (eq. 4) is written: with the origin at the goal
    /// (`task.origin`, docs/SCENARIO.md) the human's force vanishes at rest at the goal.
    pub fn with_origin(mut self, origin: &[f64]) -> Result<Self, PlanError> {
        let n = self.task_dim();
        if origin.len() != n || origin.iter().any(|v| !v.is_finite()) {
            return Err(PlanError::InvalidSetting {
                what: "task.origin".into(),
                expected: format!("{n} finite values (m), one per task axis"),
                found: format!("{origin:?}"),
            });
        }
        each!(&mut self, p => p.origin[..n].copy_from_slice(origin));
        Ok(self)
    }
    /// The task frame's origin in world coordinates (m, length `n_e`; zeros unless set by
    /// [`AnyPlan::with_origin`]).
    pub fn origin(&self) -> &[f64] {
        let n = self.task_dim();
        each!(self, p => &p.origin[..n])
    }
    /// Rows `[X(3n_e), u(n_e)]` at the given times, flattened (positions in world coordinates).
    pub fn sample(&self, times: &[f64]) -> Vec<f64> {
        let mut out = Vec::new();
        each!(self, p => p.sample_into(times, &mut out));
        self.shift_rows(&mut out);
        out
    }
    /// [`AnyPlan::sample`] with the rows reserved fallibly ([`PlanError::OutOfMemory`] when the
    /// allocator refuses them).
    pub fn try_sample(&self, times: &[f64]) -> Result<Vec<f64>, PlanError> {
        let mut out = Vec::new();
        each!(self, p => p.try_sample_into(times, &mut out))?;
        self.shift_rows(&mut out);
        Ok(out)
    }
    /// The row of [`AnyPlan::sample`] at `t` written into `row` (length `4 n_e`: `X(3n_e)`, then
    /// `u(n_e)`, positions in world coordinates), bit for bit, without allocating; `cur` speeds up
    /// increasing times (any cursor gives the same row).
    pub fn sample_row(&self, t: f64, cur: &mut Cursor, row: &mut [f64]) {
        each!(self, p => p.sample_row(t, cur, row));
        self.shift_rows(row);
    }
    fn shift_rows(&self, out: &mut [f64]) {
        let (n, o) = (self.task_dim(), self.origin());
        for row in out.chunks_exact_mut(4 * n) {
            for (x, oi) in row.iter_mut().zip(o) {
                *x += oi;
            }
        }
    }
    /// Task-space sample at `t` for the reference stage: position `x_imp` (world coordinates),
    /// velocity `ẋ_imp`, acceleration `ẍ_imp` (from `Ẋ = AX + Bu`) and human force `f_h`, each of
    /// length `n_e`.
    pub fn task_point(&self, t: f64) -> TaskPoint {
        let n = self.task_dim();
        let mut c = Cursor::default();
        let (x, xdot) = each!(self, p => {
            let r = p.eval_with_rate(t, &mut c);
            (r.point.x.as_slice().to_vec(), r.x_dot.as_slice().to_vec())
        });
        let o = DVector::from_column_slice(self.origin());
        TaskPoint {
            t: t.clamp(self.horizon().t0, self.horizon().tf),
            x: DVector::from_column_slice(&x[..n]) + o,
            xd: DVector::from_column_slice(&x[n..2 * n]),
            xdd: DVector::from_column_slice(&xdot[n..2 * n]),
            fh: DVector::from_column_slice(&x[2 * n..]),
        }
    }

    /// Appends the task-space sample at `t` to `out` (`x, ẋ, ẍ, f_h, ḟ_h`, each `n_e` values,
    /// `x` in world coordinates, the rest from `X` and `Ẋ = AX + Bu`) without allocating; `cur`
    /// speeds up monotone sweeps over `t`.
    pub fn task_sample_into(&self, t: f64, cur: &mut Cursor, out: &mut TaskSeries) {
        let n = self.task_dim();
        each!(self, p => {
            let r = p.eval_with_rate(t, cur);
            let x = r.point.x.as_slice();
            let d = r.x_dot.as_slice();
            out.x.extend(x[..n].iter().zip(&p.origin).map(|(a, b)| a + b));
            out.xd.extend_from_slice(&x[n..2 * n]);
            out.xdd.extend_from_slice(&d[n..2 * n]);
            out.fh.extend_from_slice(&x[2 * n..]);
            out.fh_rate.extend_from_slice(&d[2 * n..]);
        })
    }

    /// State (positions in world coordinates) and input at one time.
    pub fn eval(&self, t: f64) -> PlanSample {
        let mut c = Cursor::default();
        let n = self.task_dim();
        each!(self, p => {
            let q = p.eval(t, &mut c);
            let mut x = DVector::from_column_slice(q.x.as_slice());
            for i in 0..n {
                x[i] += p.origin[i];
            }
            PlanSample {
                x,
                u: DVector::from_column_slice(q.u.as_slice()),
            }
        })
    }
}

/// Validates the model on the horizon (invertibility, definiteness, controllability), then plans.
pub fn plan_interaction(
    model: &InteractionModel,
    boundary: &Boundary,
    settings: &RiccatiSettings,
) -> Result<AnyPlan, PlanError> {
    settings.validate()?;
    boundary.validate(model.state_dim())?;
    model.validate(boundary.t0, boundary.tf)?;
    model.check_controllability(boundary.t0, &boundary.free_terminal)?;
    Ok(match model.task_dim() {
        1 => AnyPlan::OneAxis(solve(
            &LtvProblem {
                system: Arc::new(model.system::<3, 1>()?),
                boundary: boundary.clone(),
            },
            settings,
        )?),
        2 => AnyPlan::Planar(solve(
            &LtvProblem {
                system: Arc::new(model.system::<6, 2>()?),
                boundary: boundary.clone(),
            },
            settings,
        )?),
        _ => AnyPlan::Spatial(solve(
            &LtvProblem {
                system: Arc::new(model.system::<9, 3>()?),
                boundary: boundary.clone(),
            },
            settings,
        )?),
    })
}
