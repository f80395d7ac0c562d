//! [`resolve_redundancy`]: the whole reference at every sample, with its statistics.

use nalgebra::DVector;

use super::law::{posture_cost, Env, Eval, Law};
use super::result::{
    LimitKind, LimitViolation, RedundancyProblem, RedundancyResult, RedundancyStats,
    RedundancyStatus,
};
use super::settings::RedundancySettings;
use super::stepping::{final_status, Stepper};
use crate::algorithms::forward_kinematics;
use crate::data::RobotData;
use crate::error::{check_finite, check_len, Result, RobotError};
use crate::ik::ik_position;
use crate::model::RobotModel;

/// Resolves the redundancy of a position task: returns `q_d, q̇_d, q̈_d` at every sample time
/// (see the module documentation for the equations). `q_d(t0)` is the numeric IK of `x_d(t0)`
/// warm-started at `problem.q_start`.
///
/// Errors (bad input): wrong sizes (`q_start`, `q_rest`: n; every sample: `n_e` in 1..=3;
/// at least 2 samples), non-finite values, invalid settings, unknown frame. Numerical outcomes
/// (unreachable path, limits, IK failure) are a [`RedundancyStatus`]; no output is ever NaN.
pub fn resolve_redundancy(
    model: &RobotModel,
    data: &mut RobotData,
    problem: &RedundancyProblem,
    settings: &RedundancySettings,
) -> Result<RedundancyResult> {
    check_inputs(model, data, problem, settings)?;
    let samples = &problem.samples;
    samples.validate()?;
    let n = model.dof();
    let n_s = samples.len();
    let ik = ik_position(
        model,
        data,
        problem.frame,
        samples.x[0].as_slice(),
        problem.q_start.as_slice(),
        &settings.ik,
    )?;
    let mut q = ik.q.clone();
    check_finite("q_d(t0) from IK", q.as_slice())?;

    let env = Env {
        model,
        samples,
        piece: None,
    };
    let mut law = Law::new(
        model,
        settings,
        problem.frame,
        samples.task_dim(),
        &problem.q_rest,
    );
    let mut rec = Recorder::new(n, samples.t0, ik.residual);
    let mut out = Traj {
        t: Vec::with_capacity(n_s),
        q: Vec::with_capacity(n_s),
        qd: Vec::with_capacity(n_s),
        qdd: Vec::with_capacity(n_s),
        status: RedundancyStatus::Tracked,
    };
    let mut st = Stepper::new(n, samples.dt);
    for k in 0..n_s {
        let t = samples.time(k);
        if out.status == RedundancyStatus::NumericalFailure {
            out.push_held(t, &q);
            continue;
        }
        let sample = st.sample(&mut law, env, data, t, &q, true);
        if !sample.finite {
            out.status = RedundancyStatus::NumericalFailure;
            out.push_held(t, &q);
            continue;
        }
        rec.stats_at(t, &sample.ev);
        rec.posture_sum += posture_cost(
            model,
            q.as_slice(),
            problem.q_rest.as_slice(),
            &settings.posture_weights,
        )?;
        rec.limits_at(model, &law.vmax, t, &q, &st.k1, sample.ev.scale);
        out.t.push(t);
        out.q.push(q.clone());
        out.qd.push(st.k1.clone());
        out.qdd.push(st.qdd.clone());
        if k + 1 < n_s {
            st.rk4(&mut law, env, data, t, &mut q);
        }
    }
    let mut stats = rec.stats;
    stats.mean_posture_cost = rec.posture_sum / n_s as f64;
    stats.evaluations = law.evaluations;
    // Final FK so that `data` reflects the last sample.
    forward_kinematics(model, data, q.as_slice())?;
    if out.status != RedundancyStatus::NumericalFailure {
        out.status = final_status(
            ik.status,
            stats.max_task_error,
            settings.task_tolerance,
            !stats.limit_violations.is_empty(),
        );
    }
    Ok(RedundancyResult {
        t: out.t,
        q: out.q,
        qd: out.qd,
        qdd: out.qdd,
        status: out.status,
        stats,
    })
}

/// The input checks of [`resolve_redundancy`] other than those of the samples.
pub(super) fn check_inputs(
    model: &RobotModel,
    data: &RobotData,
    problem: &RedundancyProblem,
    settings: &RedundancySettings,
) -> Result<()> {
    settings.validate()?;
    model.frame(problem.frame)?;
    let n = model.dof();
    if data.n != n {
        return Err(RobotError::DimensionMismatch {
            what: "data (RobotData from another model)",
            expected: n,
            found: data.n,
        });
    }
    check_len("q_start", problem.q_start.as_slice(), n)?;
    check_len("q_rest", problem.q_rest.as_slice(), n)?;
    if !settings.posture_weights.is_empty() {
        check_len("posture_weights", &settings.posture_weights, n)?;
    }
    Ok(())
}

/// Limit check of joint `i` at one sample: position `q_i` and raw (unscaled) velocity `v_raw`.
pub(super) struct JointCheck {
    /// `v_raw = q̇_i / scale`.
    pub v_raw: f64,
    /// Distance to the nearer position limit (negative = beyond).
    pub margin: f64,
    /// The nearer position limit.
    pub limit: f64,
    /// `|v_raw| > v_max,i`.
    pub too_fast: bool,
}

impl JointCheck {
    /// The check of joint `i` of `model` with velocity limits `vmax` at position `q` and the
    /// velocity `qd` after scaling by `scale`.
    pub fn of(
        model: &RobotModel,
        vmax: &DVector<f64>,
        i: usize,
        q: f64,
        qd: f64,
        scale: f64,
    ) -> Self {
        let (lo, hi) = (model.lower[i], model.upper[i]);
        // x / 1 = x exactly: skip the division when nothing was scaled.
        let v_raw = if scale == 1.0 { qd } else { qd / scale };
        Self {
            v_raw,
            margin: (q - lo).min(hi - q),
            limit: if q - lo < hi - q { lo } else { hi },
            too_fast: v_raw.abs() > vmax[i],
        }
    }

    /// Beyond a position or a velocity limit.
    pub fn violated(&self) -> bool {
        self.margin < 0.0 || self.too_fast
    }
}

/// The running statistics of [`resolve_redundancy`] and its open violation episodes.
struct Recorder {
    stats: RedundancyStats,
    /// Open episodes: index into `stats.limit_violations` per joint, position and velocity.
    open_pos: Vec<Option<usize>>,
    open_vel: Vec<Option<usize>>,
    posture_sum: f64,
}

impl Recorder {
    fn new(n: usize, t0: f64, initial_ik_residual: f64) -> Self {
        Self {
            stats: RedundancyStats {
                max_task_error: 0.0,
                max_task_error_t: t0,
                initial_ik_residual,
                min_singular_value: f64::INFINITY,
                min_singular_value_t: t0,
                damped_samples: 0,
                min_limit_margin: f64::INFINITY,
                min_limit_margin_joint: 0,
                max_velocity_ratio: 0.0,
                velocity_limit_hits: 0,
                min_velocity_scale: 1.0,
                limit_violations: Vec::new(),
                max_null_task_velocity: 0.0,
                mean_posture_cost: 0.0,
                evaluations: 0,
            },
            open_pos: vec![None; n],
            open_vel: vec![None; n],
            posture_sum: 0.0,
        }
    }

    /// The measurements of `F` at the sample at `t`.
    fn stats_at(&mut self, t: f64, ev: &Eval) {
        let stats = &mut self.stats;
        if ev.task_error > stats.max_task_error {
            stats.max_task_error = ev.task_error;
            stats.max_task_error_t = t;
        }
        if ev.sigma_min < stats.min_singular_value {
            stats.min_singular_value = ev.sigma_min;
            stats.min_singular_value_t = t;
        }
        stats.damped_samples += ev.damped as usize;
        stats.max_null_task_velocity = stats.max_null_task_velocity.max(ev.null_task_velocity);
        stats.max_velocity_ratio = stats.max_velocity_ratio.max(ev.velocity_ratio);
        stats.min_velocity_scale = stats.min_velocity_scale.min(ev.scale);
        if ev.velocity_ratio > 1.0 {
            stats.velocity_limit_hits += 1;
        }
    }

    /// Margins and violation episodes at the sample `(t, q, q̇ = qd)`, `qd` scaled by `scale`.
    fn limits_at(
        &mut self,
        model: &RobotModel,
        vmax: &DVector<f64>,
        t: f64,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        scale: f64,
    ) {
        let stats = &mut self.stats;
        for i in 0..q.len() {
            let c = JointCheck::of(model, vmax, i, q[i], qd[i], scale);
            let v_raw = c.v_raw;
            if c.margin < stats.min_limit_margin {
                stats.min_limit_margin = c.margin;
                stats.min_limit_margin_joint = i;
            }
            let pos = LimitViolation {
                joint: i,
                kind: LimitKind::Position,
                t,
                value: q[i],
                limit: c.limit,
            };
            track(
                &mut stats.limit_violations,
                &mut self.open_pos[i],
                c.margin < 0.0,
                pos,
            );
            let vel = LimitViolation {
                joint: i,
                kind: LimitKind::Velocity,
                t,
                value: v_raw,
                limit: vmax[i].copysign(v_raw),
            };
            track(
                &mut stats.limit_violations,
                &mut self.open_vel[i],
                c.too_fast,
                vel,
            );
        }
    }
}

/// The output series of [`resolve_redundancy`] while it is built.
struct Traj {
    t: Vec<f64>,
    q: Vec<DVector<f64>>,
    qd: Vec<DVector<f64>>,
    qdd: Vec<DVector<f64>>,
    status: RedundancyStatus,
}

impl Traj {
    /// A sample after a numerical failure: `q` held, `q̇_d = q̈_d = 0`.
    fn push_held(&mut self, t: f64, q: &DVector<f64>) {
        self.t.push(t);
        self.q.push(q.clone());
        self.qd.push(DVector::zeros(q.len()));
        self.qdd.push(DVector::zeros(q.len()));
    }
}

/// Opens, extends (keeping the worst value) or closes a violation episode.
fn track(
    list: &mut Vec<LimitViolation>,
    open: &mut Option<usize>,
    violating: bool,
    v: LimitViolation,
) {
    if !violating {
        *open = None;
        return;
    }
    match *open {
        None => {
            *open = Some(list.len());
            list.push(v);
        }
        Some(idx) => {
            let w = &mut list[idx];
            if (v.value - v.limit).abs() > (w.value - w.limit).abs() {
                *w = v;
            }
        }
    }
}
