//! Redundancy resolution: a differential-IK joint reference `q_d(t), q̇_d(t), q̈_d(t)` for a
//! position task of dimension `n_e` (1–3) on an `n`-joint arm (`n > n_e`: Panda 7 − 3 = 4 and
//! UR5 6 − 3 = 3 redundant degrees of freedom). The math is in `docs/PANDA.md` §1.
//!
//! **Velocity law** (closed-loop inverse kinematics, Siciliano 1990; null-space projection,
//! Liégeois 1977):
//!
//! ```text
//! q̇_d = F(t, q_d) = J⁺ (ẋ_d + K_p (x_d − p(q_d))) + (I − J⁺J) q̇_0,    q̇_0 = −k_null Λ ∇H(q_d)
//! J⁺  = Jᵀ (J Jᵀ + λ² I)⁻¹,   λ² = 0 if σ_min ≥ ε,  λ² = (1 − (σ_min/ε)²) λ_max² otherwise
//! H   = ½ Σ w_i ((q_i − q_rest,i)/r_i)²  +  ½ w_lim Σ ((q_i − b_i)/δ_i)² on the limit bands
//! ```
//!
//! with `J` the `n_e×n` position Jacobian of the task frame, `p(q)` its position, `r_i` the range
//! of joint `i`, `δ_i = limit_band · r_i` the width of the band next to each limit where the
//! limit term is active (`b_i` the inner edge of the band), and `Λ = diag(r_i²)`, so that
//! `k_null` is a rate (1/s): far from the limits `q̇_0,i = −k_null w_i (q_i − q_rest,i)`.
//! The damping `λ` ramps up continuously below `σ_min = ε` (Nakamura & Hanafusa 1986,
//! Chiaverini 1997), so `F` is continuous and never NaN.
//!
//! **Integration and consistency.** `q_d` solves the ODE `q̇_d = F(t, q_d)` with classical RK4
//! at the sample step `Δt` (local error `O(Δt⁵)`), the task `x_d, ẋ_d` between samples taken from
//! the quintic Hermite interpolant of the samples `(x_d, ẋ_d, ẍ_d)`. The returned velocity is
//! the ODE's right-hand side at the sample, `q̇_d,k = F(t_k, q_d,k)`, and the acceleration its
//! exact total time derivative along the flow, `q̈_d = ∂F/∂t + (∂F/∂q) q̇_d`, evaluated as the
//! central directional difference
//! `q̈_d,k = [F(t_k + h, q_k + h q̇_k) − F(t_k − h, q_k − h q̇_k)] / (2h)` (`h = 10⁻⁵ s`,
//! truncation `O(h²)`, rounding `O(ε_mach/h)`). It therefore includes every term that the
//! textbook formula `J⁺(ẍ_d − J̇q̇ + K_p(ẋ_d − Jq̇)) + d/dt[(I − J⁺J) q̇_0]` has, also the
//! derivatives of the damping and of the projector. The three signals are mutually consistent:
//! the central difference of `q_d` matches `q̇_d` and that of `q̇_d` matches `q̈_d` to `O(Δt²)`.
//!
//! **Limits.** The null-space limit term keeps joints away from the URDF position limits;
//! any excursion beyond a limit is recorded in [`RedundancyStats::limit_violations`] (never
//! clamped, which would break the task and the consistency). Velocities above the URDF limits
//! are recorded, or — with [`VelocityLimitPolicy::Scale`] — `F` is scaled uniformly by
//! `s = min(1, min_i v_max,i / |F_i|)` (a continuous map, so consistency holds), at the price of
//! task error, which is then reported.

#![allow(non_snake_case)]

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::algorithms::{forward_kinematics, frame_jacobian, position_jacobian_cols};
use crate::data::RobotData;
use crate::error::{check_finite, check_len, Result, RobotError};
use crate::ik::{ik_position, IkSettings, IkStatus};
use crate::model::{FrameId, RobotModel};

/// Step `h` (s) of the directional central difference that gives `q̈_d`.
const QDD_STEP: f64 = 1e-5;

/// What to do when `|q̇_d,i|` exceeds the URDF velocity limit of joint `i`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VelocityLimitPolicy {
    /// Keep the velocity law unchanged; count the samples in [`RedundancyStats::velocity_limit_hits`]
    /// and record the violations.
    Report,
    /// Scale `q̇_d` uniformly so that no joint exceeds its limit (task error then grows and is
    /// reported); hits are still counted.
    Scale,
}

/// Settings of [`resolve_redundancy`]. Checked by [`RedundancySettings::validate`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RedundancySettings {
    /// Task-error feedback gain `K_p` (1/s): the task error decays as `e^{−K_p t}`. Default 50.
    pub task_gain: f64,
    /// Singular-value threshold `ε` (m) below which damping starts. Default 0.04.
    pub singular_threshold: f64,
    /// Largest damping `λ_max` (m), reached at `σ_min = 0`. Default 0.04.
    pub max_damping: f64,
    /// Null-space gain `k_null` (1/s); 0 disables the secondary objective. Default 2.
    pub null_gain: f64,
    /// Posture weights `w_i` (dimensionless, ≥ 0), one per joint, or empty for all ones. Default empty.
    pub posture_weights: Vec<f64>,
    /// Weight `w_lim` (≥ 0) of the joint-limit band term. Default 1.
    pub limit_weight: f64,
    /// Width of the limit band as a fraction of each joint's range, in `(0, 0.5)`. Default 0.1.
    pub limit_band: f64,
    /// Fraction of the URDF velocity limit counted as the limit, in `(0, 1]`. Default 1.
    pub velocity_limit_fraction: f64,
    /// What to do with velocities above the limit. Default [`VelocityLimitPolicy::Report`].
    pub velocity_policy: VelocityLimitPolicy,
    /// Largest task error `‖x_d − p(q_d)‖` (m) still counted as tracked. Default 1e-4.
    pub task_tolerance: f64,
    /// Settings of the numeric IK that gives `q_d(0)` from `x_d(0)`.
    pub ik: IkSettings,
}

impl Default for RedundancySettings {
    fn default() -> Self {
        Self {
            task_gain: 50.0,
            singular_threshold: 0.04,
            max_damping: 0.04,
            null_gain: 2.0,
            posture_weights: Vec::new(),
            limit_weight: 1.0,
            limit_band: 0.1,
            velocity_limit_fraction: 1.0,
            velocity_policy: VelocityLimitPolicy::Report,
            task_tolerance: 1e-4,
            ik: IkSettings::default(),
        }
    }
}

fn invalid(name: &'static str, value: f64, reason: &'static str) -> RobotError {
    RobotError::InvalidParameter {
        name,
        value,
        reason,
    }
}

impl RedundancySettings {
    /// Checks every field; the error names the field.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("task_tolerance", self.task_tolerance),
            ("singular_threshold", self.singular_threshold),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(name, v, "must be finite and > 0"));
            }
        }
        let nonneg = [
            ("task_gain", self.task_gain),
            ("max_damping", self.max_damping),
            ("null_gain", self.null_gain),
            ("limit_weight", self.limit_weight),
        ];
        for (name, v) in nonneg {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(name, v, "must be finite and >= 0"));
            }
        }
        if !(self.limit_band > 0.0 && self.limit_band < 0.5) {
            return Err(invalid(
                "limit_band",
                self.limit_band,
                "must be in (0, 0.5)",
            ));
        }
        if !(self.velocity_limit_fraction > 0.0 && self.velocity_limit_fraction <= 1.0) {
            return Err(invalid(
                "velocity_limit_fraction",
                self.velocity_limit_fraction,
                "must be in (0, 1]",
            ));
        }
        if let Some(&w) = self
            .posture_weights
            .iter()
            .find(|w| !(w.is_finite() && **w >= 0.0))
        {
            return Err(invalid("posture_weights", w, "must be finite and >= 0"));
        }
        self.ik.validate()
    }
}

/// Task-space reference sampled at a fixed rate: `x_d(t_k), ẋ_d(t_k), ẍ_d(t_k)` at
/// `t_k = t0 + k Δt`, `k = 0 … N−1`, each a vector of length `n_e` (m, m/s, m/s²).
#[derive(Debug, Clone, PartialEq)]
pub struct TaskSamples {
    /// First sample time `t0` (s).
    pub t0: f64,
    /// Sample step `Δt` (s), > 0.
    pub dt: f64,
    /// Positions `x_d` (m).
    pub x: Vec<DVector<f64>>,
    /// Velocities `ẋ_d` (m/s).
    pub xd: Vec<DVector<f64>>,
    /// Accelerations `ẍ_d` (m/s²).
    pub xdd: Vec<DVector<f64>>,
}

impl TaskSamples {
    /// Samples `f(t) = (x_d, ẋ_d, ẍ_d)` at `t0, t0 + dt, …` up to and including `tf` (the last
    /// sample is the first one at or after `tf − dt/2`, so `N = round((tf − t0)/dt) + 1`).
    pub fn from_fn<F>(t0: f64, tf: f64, dt: f64, mut f: F) -> Result<Self>
    where
        F: FnMut(f64) -> (DVector<f64>, DVector<f64>, DVector<f64>),
    {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(invalid("dt", dt, "must be finite and > 0"));
        }
        if !(t0.is_finite() && tf.is_finite() && tf > t0) {
            return Err(invalid("tf", tf, "must be finite and > t0"));
        }
        let n = ((tf - t0) / dt).round() as usize + 1;
        let mut s = Self {
            t0,
            dt,
            x: Vec::with_capacity(n),
            xd: Vec::with_capacity(n),
            xdd: Vec::with_capacity(n),
        };
        for k in 0..n {
            let (x, xd, xdd) = f(t0 + k as f64 * dt);
            s.x.push(x);
            s.xd.push(xd);
            s.xdd.push(xdd);
        }
        Ok(s)
    }

    /// Number of samples `N`.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// `true` if there is no sample.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Task dimension `n_e` (length of the first sample, 0 if empty).
    pub fn task_dim(&self) -> usize {
        self.x.first().map_or(0, |v| v.len())
    }

    /// Time of sample `k` (s).
    pub fn time(&self, k: usize) -> f64 {
        self.t0 + k as f64 * self.dt
    }

    fn validate(&self) -> Result<()> {
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(invalid("samples.dt", self.dt, "must be finite and > 0"));
        }
        if !self.t0.is_finite() {
            return Err(invalid("samples.t0", self.t0, "must be finite"));
        }
        let n = self.len();
        if n < 2 {
            return Err(RobotError::DimensionMismatch {
                what: "samples.x (at least 2 samples)",
                expected: 2,
                found: n,
            });
        }
        for (what, v) in [("samples.xd", &self.xd), ("samples.xdd", &self.xdd)] {
            if v.len() != n {
                return Err(RobotError::DimensionMismatch {
                    what,
                    expected: n,
                    found: v.len(),
                });
            }
        }
        let n_e = self.task_dim();
        if !(1..=3).contains(&n_e) {
            return Err(invalid(
                "n_e",
                n_e as f64,
                "position task dimension must be in 1..=3",
            ));
        }
        for (what, v) in [
            ("samples.x", &self.x),
            ("samples.xd", &self.xd),
            ("samples.xdd", &self.xdd),
        ] {
            for s in v {
                check_len(what, s.as_slice(), n_e)?;
            }
        }
        Ok(())
    }

    /// Quintic Hermite interpolant `(x_d, ẋ_d)` at `t` (extrapolated by the end pieces).
    fn eval(&self, t: f64, x: &mut DVector<f64>, xd: &mut DVector<f64>) {
        let n = self.len();
        let u = (t - self.t0) / self.dt;
        let k = (u.floor().max(0.0) as usize).min(n - 2);
        let s = u - k as f64;
        let h = self.dt;
        for r in 0..x.len() {
            let p0 = self.x[k][r];
            let p1 = self.x[k + 1][r];
            let v0 = self.xd[k][r] * h;
            let v1 = self.xd[k + 1][r] * h;
            let a0 = self.xdd[k][r] * h * h;
            let a1 = self.xdd[k + 1][r] * h * h;
            let dp = p1 - p0;
            let c3 = 10.0 * dp - 6.0 * v0 - 4.0 * v1 - 0.5 * (3.0 * a0 - a1);
            let c4 = -15.0 * dp + 8.0 * v0 + 7.0 * v1 + 0.5 * (3.0 * a0 - 2.0 * a1);
            let c5 = 6.0 * dp - 3.0 * v0 - 3.0 * v1 - 0.5 * (a0 - a1);
            let c2 = 0.5 * a0;
            x[r] = p0 + s * (v0 + s * (c2 + s * (c3 + s * (c4 + s * c5))));
            xd[r] = (v0 + s * (2.0 * c2 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)))) / h;
        }
    }
}

/// The redundancy-resolution problem: a task frame, its reference samples and the postures.
#[derive(Debug, Clone, PartialEq)]
pub struct RedundancyProblem {
    /// Task frame (e.g. [`RobotModel::ee_frame`]); its origin follows `x_d` (first `n_e` world axes).
    pub frame: FrameId,
    /// Task reference.
    pub samples: TaskSamples,
    /// Warm start of the numeric IK of `x_d(t0)` that gives `q_d(t0)` (length n, rad or m).
    pub q_start: DVector<f64>,
    /// Comfortable posture `q_rest` of the null-space objective (length n, rad or m).
    pub q_rest: DVector<f64>,
}

/// Numerical outcome of [`resolve_redundancy`], worst first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RedundancyStatus {
    /// A non-finite value appeared (not expected with damping); from that sample on `q_d` is held
    /// with `q̇_d = q̈_d = 0`.
    NumericalFailure,
    /// The IK of `x_d(t0)` did not converge; the run started from its best `q`.
    InitialIkNotConverged,
    /// `max_task_error > task_tolerance` (unreachable or singular path, or velocity scaling).
    TaskErrorExceeded,
    /// A position or velocity limit was exceeded (see [`RedundancyStats::limit_violations`]).
    LimitsViolated,
    /// The task was tracked within tolerance and all limits hold.
    Tracked,
}

/// Which limit a [`LimitViolation`] concerns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitKind {
    /// Joint position (rad or m).
    Position,
    /// Joint velocity (rad/s or m/s).
    Velocity,
}

/// One excursion beyond a limit: the worst value of a contiguous run of violating samples.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LimitViolation {
    /// Joint index (0-based).
    pub joint: usize,
    /// Position or velocity.
    pub kind: LimitKind,
    /// Time of the worst value (s).
    pub t: f64,
    /// The worst value (rad, m, rad/s or m/s; velocity: before any scaling).
    pub value: f64,
    /// The limit it exceeds (the nearer bound; velocity: `± v_max·fraction`).
    pub limit: f64,
}

/// Statistics of a redundancy resolution.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RedundancyStats {
    /// `max_k ‖x_d(t_k) − p(q_d,k)‖` (m).
    pub max_task_error: f64,
    /// Time of the largest task error (s).
    pub max_task_error_t: f64,
    /// IK residual of `q_d(t0)` (m).
    pub initial_ik_residual: f64,
    /// Smallest singular value of `J` met at the samples (m).
    pub min_singular_value: f64,
    /// Time of the smallest singular value (s).
    pub min_singular_value_t: f64,
    /// Samples where the damping was active (`σ_min < ε`).
    pub damped_samples: usize,
    /// Smallest distance of any joint to its nearer position limit (rad or m; negative = beyond).
    pub min_limit_margin: f64,
    /// Joint of that smallest margin.
    pub min_limit_margin_joint: usize,
    /// Largest `|q̇_d,i| / v_max,i` (before scaling).
    pub max_velocity_ratio: f64,
    /// Samples where some `|q̇_d,i|` exceeded its limit (before scaling).
    pub velocity_limit_hits: usize,
    /// Smallest velocity scale applied (1 if never scaled).
    pub min_velocity_scale: f64,
    /// Every excursion beyond a position or velocity limit.
    pub limit_violations: Vec<LimitViolation>,
    /// Largest task-space velocity of the null-space term, `max_k ‖J (I − J⁺J) q̇_0‖` (m/s):
    /// 0 up to rounding where the damping is off.
    pub max_null_task_velocity: f64,
    /// Mean posture cost `½ Σ w_i ((q_i − q_rest,i)/r_i)²` over the samples.
    pub mean_posture_cost: f64,
    /// Right-hand-side evaluations `F(t, q)`.
    pub evaluations: usize,
}

/// Joint reference produced by [`resolve_redundancy`].
#[derive(Debug, Clone, PartialEq)]
pub struct RedundancyResult {
    /// Sample times `t_k` (s).
    pub t: Vec<f64>,
    /// `q_d(t_k)` (rad or m), length n each.
    pub q: Vec<DVector<f64>>,
    /// `q̇_d(t_k)` (rad/s or m/s).
    pub qd: Vec<DVector<f64>>,
    /// `q̈_d(t_k)` (rad/s² or m/s²).
    pub qdd: Vec<DVector<f64>>,
    /// How it went.
    pub status: RedundancyStatus,
    /// Statistics.
    pub stats: RedundancyStats,
}

/// Posture cost `H_posture(q) = ½ Σ w_i ((q_i − q_rest,i)/r_i)²` (dimensionless), the first term of
/// the null-space objective; `weights` empty means all ones. Joints with infinite range get
/// `r_i = 2π`.
pub fn posture_cost(model: &RobotModel, q: &[f64], q_rest: &[f64], weights: &[f64]) -> Result<f64> {
    let n = model.dof();
    check_len("q", q, n)?;
    check_len("q_rest", q_rest, n)?;
    if !weights.is_empty() {
        check_len("posture_weights", weights, n)?;
    }
    let mut h = 0.0;
    for i in 0..n {
        let w = weights.get(i).copied().unwrap_or(1.0);
        let e = (q[i] - q_rest[i]) / range(model, i);
        h += 0.5 * w * e * e;
    }
    Ok(h)
}

fn range(model: &RobotModel, i: usize) -> f64 {
    let r = model.upper[i] - model.lower[i];
    if r.is_finite() && r > 0.0 {
        r
    } else {
        2.0 * std::f64::consts::PI
    }
}

/// Smallest eigenvalue of a symmetric 3×3 matrix in closed form (trigonometric solution of the
/// characteristic cubic; O. K. Smith, "Eigenvalues of a symmetric 3 × 3 matrix", CACM 4, 1961).
fn min_eigenvalue_sym3(a: &Matrix3<f64>) -> f64 {
    let p1 = a[(0, 1)].powi(2) + a[(0, 2)].powi(2) + a[(1, 2)].powi(2);
    if p1 == 0.0 {
        return a[(0, 0)].min(a[(1, 1)]).min(a[(2, 2)]);
    }
    let q = (a[(0, 0)] + a[(1, 1)] + a[(2, 2)]) / 3.0;
    let p2 = (a[(0, 0)] - q).powi(2) + (a[(1, 1)] - q).powi(2) + (a[(2, 2)] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    if p == 0.0 {
        return q;
    }
    let b = (a - Matrix3::identity() * q) / p;
    let r = (b.determinant() / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos()
}

/// Per-joint constants of the null-space velocity `q̇_0` (see [`Law::null_objective_velocity`]).
#[derive(Clone, Copy)]
struct NullTerm {
    rest: f64,
    /// `−k_null w_i`.
    posture: f64,
    /// `−k_null (r_i/δ_i)² w_lim`.
    limit: f64,
    /// Inner band edges (±∞ for a joint without finite limits).
    band_lo: f64,
    band_hi: f64,
}

impl NullTerm {
    fn all(model: &RobotModel, s: &RedundancySettings, q_rest: &DVector<f64>) -> Vec<Self> {
        (0..model.dof())
            .map(|i| {
                let r = range(model, i);
                let w = s.posture_weights.get(i).copied().unwrap_or(1.0);
                let (lo, hi) = (model.lower[i], model.upper[i]);
                let d = s.limit_band * r;
                let finite = lo.is_finite() && hi.is_finite();
                NullTerm {
                    rest: q_rest[i],
                    posture: -s.null_gain * w,
                    limit: -s.null_gain * r * r * s.limit_weight / (d * d),
                    band_lo: if finite { lo + d } else { f64::NEG_INFINITY },
                    band_hi: if finite { hi - d } else { f64::INFINITY },
                }
            })
            .collect()
    }
}

/// Scratch and constants of the velocity law.
struct Law<'a> {
    model: &'a RobotModel,
    s: &'a RedundancySettings,
    frame: FrameId,
    n_e: usize,
    samples: &'a TaskSamples,
    vmax: DVector<f64>,
    x: DVector<f64>,
    xd: DVector<f64>,
    J: DMatrix<f64>,
    /// Scratch for the null-space velocity `q̇_0` (length n).
    qd0: DVector<f64>,
    null_terms: Vec<NullTerm>,
    /// The columns of the 3×n position Jacobian (3-D tasks).
    cols: Vec<Vector3<f64>>,
    evaluations: usize,
}

/// What one evaluation of `F` measured.
#[derive(Clone, Copy, Default)]
struct Eval {
    task_error: f64,
    sigma_min: f64,
    damped: bool,
    null_task_velocity: f64,
    velocity_ratio: f64,
    scale: f64,
}

impl Law<'_> {
    /// `out = F(t, q)`. Returns the measurements; with `stats = false` (the RK stages and the
    /// difference points, whose measurements are discarded) the exact `σ_min` is only computed
    /// where the damping needs it (`σ_min < ε`), and `Eval::sigma_min` is otherwise a lower
    /// bound (`ε`).
    fn eval(
        &mut self,
        data: &mut RobotData,
        t: f64,
        q: &DVector<f64>,
        out: &mut DVector<f64>,
        stats: bool,
    ) -> Eval {
        self.evaluations += 1;
        let n_e = self.n_e;
        self.samples.eval(t, &mut self.x, &mut self.xd);
        let p = if n_e == 3 {
            position_jacobian_cols(self.model, data, q.as_slice(), self.frame, &mut self.cols)
        } else {
            let jac = frame_jacobian(self.model, data, q.as_slice(), self.frame)
                .expect("sizes checked at the boundary");
            self.J.copy_from(&jac.rows(0, n_e));
            // Task-frame position from the same kinematics pass.
            let f = &self.model.frames[self.frame.0];
            match f.body {
                None => f.placement.trans,
                Some(b) => data.o_m_i[b].act_point(&f.placement.trans),
            }
        };
        let mut e3 = Vector3::zeros();
        for r in 0..n_e {
            e3[r] = self.x[r] - p[r];
        }
        let task_error = e3.norm();
        if n_e == 3 {
            return self.eval_3d(q, &e3, task_error, out, stats);
        }
        let e = DVector::from_column_slice(&e3.as_slice()[..n_e]);
        // Damped pseudo-inverse via A = J Jᵀ + λ² I (n_e × n_e, SPD when λ > 0 or J full rank).
        let eig = (&self.J * self.J.transpose()).symmetric_eigen();
        let sigma_min = eig.eigenvalues.min().max(0.0).sqrt();
        let lambda2 = self.damping2(sigma_min);
        // (J Jᵀ + λ² I)⁻¹ b through the eigen-decomposition: robust even if J is singular.
        let solve = |b: &DVector<f64>| -> DVector<f64> {
            let mut y = eig.eigenvectors.transpose() * b;
            for r in 0..n_e {
                let d = eig.eigenvalues[r].max(0.0) + lambda2;
                y[r] = if d > 1e-14 { y[r] / d } else { 0.0 };
            }
            &eig.eigenvectors * y
        };
        // Primary task.
        let v_task = &self.xd + e * self.s.task_gain;
        let mut qd = self.J.transpose() * solve(&v_task);
        // Secondary objective q̇_0 = −k_null Λ ∇H.
        let mut null_task_velocity = 0.0;
        if self.s.null_gain > 0.0 {
            self.null_objective_velocity(q);
            let qd0 = &self.qd0;
            // (I − J⁺J) q̇_0
            let jq0 = &self.J * qd0;
            let proj = qd0 - self.J.transpose() * solve(&jq0);
            null_task_velocity = (&self.J * &proj).norm();
            qd += proj;
        }
        out.copy_from(&qd);
        let (velocity_ratio, scale) = self.velocity_policy(out);
        Eval {
            task_error,
            sigma_min,
            damped: lambda2 > 0.0,
            null_task_velocity,
            velocity_ratio,
            scale,
        }
    }

    /// The damping `λ²` of the pseudo-inverse for the smallest singular value `σ_min` of `J`:
    /// zero above `singular_threshold` ε, ramping to `max_damping²` as `σ_min → 0`.
    fn damping2(&self, sigma_min: f64) -> f64 {
        crate::dls::damping2(sigma_min, self.s.singular_threshold, self.s.max_damping)
    }

    /// The secondary-objective velocity `q̇_0 = −k_null Λ ∇H(q)` (posture plus limit band) into
    /// `self.qd0`: per joint `q̇_0,i = −k_null w_i (q_i − q_rest,i) − k_null (r_i/δ_i)² w_lim (q_i − b_i)`,
    /// the second term only on the limit bands (constants in [`NullTerm`]).
    fn null_objective_velocity(&mut self, q: &DVector<f64>) {
        for (i, c) in self.null_terms.iter().enumerate() {
            let mut v = c.posture * (q[i] - c.rest);
            if q[i] > c.band_hi {
                v += c.limit * (q[i] - c.band_hi);
            } else if q[i] < c.band_lo {
                v += c.limit * (q[i] - c.band_lo);
            }
            self.qd0[i] = v;
        }
    }

    /// The largest `|q̇_i| / q̇_max,i`, and the scale applied to `qd` under
    /// [`VelocityLimitPolicy::Scale`] (1 otherwise).
    fn velocity_policy(&self, qd: &mut DVector<f64>) -> (f64, f64) {
        let ratio = qd
            .iter()
            .zip(self.vmax.iter())
            .fold(0.0f64, |m, (v, vmax)| m.max(v.abs() / vmax));
        if self.s.velocity_policy == VelocityLimitPolicy::Scale && ratio > 1.0 {
            *qd *= 1.0 / ratio;
            (ratio, 1.0 / ratio)
        } else {
            (ratio, 1.0)
        }
    }

    /// [`Law::eval`] for a 3-D position task with fixed-size 3×3 algebra (no allocation): the same
    /// damped pseudo-inverse, null-space term and velocity policy.
    ///
    /// The damping is off when `σ_min > ε`, i.e. when `A − ε² 1` (`A = J Jᵀ`) is positive
    /// definite; that is decided by its leading principal minors (Sylvester; at `σ_min = ε` the
    /// eigenvalue path gives the same zero damping), and the
    /// closed-form smallest eigenvalue is only needed inside the damped band or for `stats`.
    #[allow(non_snake_case)]
    fn eval_3d(
        &mut self,
        q: &DVector<f64>,
        e: &Vector3<f64>,
        task_error: f64,
        out: &mut DVector<f64>,
        stats: bool,
    ) -> Eval {
        if self.s.null_gain > 0.0 {
            self.null_objective_velocity(q);
        }
        let cols = &self.cols;
        let mut a = Matrix3::zeros();
        for c in cols {
            a += c * c.transpose();
        }
        let eps2 = self.s.singular_threshold * self.s.singular_threshold;
        let undamped = {
            let b = a - Matrix3::identity() * eps2;
            b[(0, 0)] > 0.0
                && b[(0, 0)] * b[(1, 1)] - b[(0, 1)] * b[(0, 1)] > 0.0
                && b.determinant() > 0.0
        };
        let sigma_min = if stats || !undamped {
            min_eigenvalue_sym3(&a).max(0.0).sqrt()
        } else {
            self.s.singular_threshold
        };
        let lambda2 = if undamped {
            0.0
        } else {
            self.damping2(sigma_min)
        };
        // (J Jᵀ + λ² I)⁻¹: its smallest eigenvalue σ_min² + λ² is ≥ min(ε², λ²) > 0 unless
        // max_damping = 0 at a singularity, where the eigen-decomposition (pseudo-inverse) is used.
        let damped = a + Matrix3::identity() * lambda2;
        let inv = if (undamped && eps2 > 1e-14) || sigma_min * sigma_min + lambda2 > 1e-14 {
            damped.try_inverse()
        } else {
            None
        };
        let eig = if inv.is_none() {
            Some(a.symmetric_eigen())
        } else {
            None
        };
        let solve = |b: Vector3<f64>| -> Vector3<f64> {
            if let Some(m) = &inv {
                return m * b;
            }
            match &eig {
                Some(eig) => {
                    let mut y = eig.eigenvectors.transpose() * b;
                    for r in 0..3 {
                        let d = eig.eigenvalues[r].max(0.0) + lambda2;
                        y[r] = if d > 1e-14 { y[r] / d } else { 0.0 };
                    }
                    eig.eigenvectors * y
                }
                None => Vector3::zeros(),
            }
        };
        let k = self.s.task_gain;
        let v_task = Vector3::new(
            self.xd[0] + k * e[0],
            self.xd[1] + k * e[1],
            self.xd[2] + k * e[2],
        );
        let y = solve(v_task);
        for (o, c) in out.iter_mut().zip(cols) {
            *o = c.dot(&y);
        }
        let mut null_task_velocity = 0.0;
        if self.s.null_gain > 0.0 {
            let mut jq0 = Vector3::<f64>::zeros();
            for (c, q0) in cols.iter().zip(self.qd0.iter()) {
                jq0 += c * *q0;
            }
            let z = solve(jq0);
            let mut jp = Vector3::<f64>::zeros();
            for ((o, c), q0) in out.iter_mut().zip(cols).zip(self.qd0.iter()) {
                let p = q0 - c.dot(&z);
                *o += p;
                jp += c * p;
            }
            null_task_velocity = jp.norm();
        }
        let (velocity_ratio, scale) = self.velocity_policy(out);
        Eval {
            task_error,
            sigma_min,
            damped: lambda2 > 0.0,
            null_task_velocity,
            velocity_ratio,
            scale,
        }
    }
}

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
    let samples = &problem.samples;
    samples.validate()?;
    let n_e = samples.task_dim();
    let n_s = samples.len();
    let dt = samples.dt;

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

    let vmax = DVector::from_fn(n, |i, _| {
        let v = model.velocity[i];
        if v.is_finite() && v > 0.0 {
            v * settings.velocity_limit_fraction
        } else {
            f64::INFINITY
        }
    });
    let mut law = Law {
        model,
        s: settings,
        frame: problem.frame,
        n_e,
        samples,
        vmax,
        x: DVector::zeros(n_e),
        xd: DVector::zeros(n_e),
        J: DMatrix::zeros(n_e, n),
        qd0: DVector::zeros(n),
        null_terms: NullTerm::all(model, settings, &problem.q_rest),
        cols: vec![Vector3::zeros(); n],
        evaluations: 0,
    };

    let mut stats = RedundancyStats {
        max_task_error: 0.0,
        max_task_error_t: samples.t0,
        initial_ik_residual: ik.residual,
        min_singular_value: f64::INFINITY,
        min_singular_value_t: samples.t0,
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
    };
    let mut out = Traj {
        t: Vec::with_capacity(n_s),
        q: Vec::with_capacity(n_s),
        qd: Vec::with_capacity(n_s),
        qdd: Vec::with_capacity(n_s),
        status: RedundancyStatus::Tracked,
    };
    // Open violation episodes: index into stats.limit_violations per (joint, kind).
    let mut open_pos: Vec<Option<usize>> = vec![None; n];
    let mut open_vel: Vec<Option<usize>> = vec![None; n];
    let (mut k1, mut k2, mut k3, mut k4) = (
        DVector::zeros(n),
        DVector::zeros(n),
        DVector::zeros(n),
        DVector::zeros(n),
    );
    let (mut fp, mut fm, mut qtmp) = (DVector::zeros(n), DVector::zeros(n), DVector::zeros(n));
    let h = QDD_STEP.min(dt / 4.0);
    let mut failed = false;
    let mut posture_sum = 0.0;
    for k in 0..n_s {
        let t = samples.time(k);
        if failed {
            out.t.push(t);
            out.q.push(q.clone());
            out.qd.push(DVector::zeros(n));
            out.qdd.push(DVector::zeros(n));
            continue;
        }
        let ev = law.eval(data, t, &q, &mut k1, true);
        // q̈ by the directional central difference along the flow.
        qtmp.copy_from(&q);
        qtmp.axpy(h, &k1, 1.0);
        law.eval(data, t + h, &qtmp, &mut fp, false);
        qtmp.copy_from(&q);
        qtmp.axpy(-h, &k1, 1.0);
        law.eval(data, t - h, &qtmp, &mut fm, false);
        let qdd = (&fp - &fm) / (2.0 * h);
        if !(k1.iter().all(|v| v.is_finite())
            && qdd.iter().all(|v| v.is_finite())
            && ev.task_error.is_finite())
        {
            failed = true;
            out.status = RedundancyStatus::NumericalFailure;
            out.t.push(t);
            out.q.push(q.clone());
            out.qd.push(DVector::zeros(n));
            out.qdd.push(DVector::zeros(n));
            continue;
        }
        // Statistics at the sample.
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
        posture_sum += posture_cost(
            model,
            q.as_slice(),
            problem.q_rest.as_slice(),
            &settings.posture_weights,
        )?;
        for i in 0..n {
            let (lo, hi) = (model.lower[i], model.upper[i]);
            let margin = (q[i] - lo).min(hi - q[i]);
            if margin < stats.min_limit_margin {
                stats.min_limit_margin = margin;
                stats.min_limit_margin_joint = i;
            }
            let limit = if q[i] - lo < hi - q[i] { lo } else { hi };
            track(
                &mut stats.limit_violations,
                &mut open_pos[i],
                margin < 0.0,
                LimitViolation {
                    joint: i,
                    kind: LimitKind::Position,
                    t,
                    value: q[i],
                    limit,
                },
            );
            let v_raw = k1[i] / ev.scale;
            track(
                &mut stats.limit_violations,
                &mut open_vel[i],
                v_raw.abs() > law.vmax[i],
                LimitViolation {
                    joint: i,
                    kind: LimitKind::Velocity,
                    t,
                    value: v_raw,
                    limit: law.vmax[i].copysign(v_raw),
                },
            );
        }
        out.t.push(t);
        out.q.push(q.clone());
        out.qd.push(k1.clone());
        out.qdd.push(qdd);
        // RK4 step to t + Δt.
        if k + 1 < n_s {
            qtmp.copy_from(&q);
            qtmp.axpy(0.5 * dt, &k1, 1.0);
            law.eval(data, t + 0.5 * dt, &qtmp, &mut k2, false);
            qtmp.copy_from(&q);
            qtmp.axpy(0.5 * dt, &k2, 1.0);
            law.eval(data, t + 0.5 * dt, &qtmp, &mut k3, false);
            qtmp.copy_from(&q);
            qtmp.axpy(dt, &k3, 1.0);
            law.eval(data, t + dt, &qtmp, &mut k4, false);
            for i in 0..n {
                q[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
    }
    stats.mean_posture_cost = posture_sum / n_s as f64;
    stats.evaluations = law.evaluations;
    // Final FK so that `data` reflects the last sample.
    forward_kinematics(model, data, q.as_slice())?;
    if out.status != RedundancyStatus::NumericalFailure {
        out.status = if ik.status != IkStatus::Converged {
            RedundancyStatus::InitialIkNotConverged
        } else if stats.max_task_error > settings.task_tolerance {
            RedundancyStatus::TaskErrorExceeded
        } else if !stats.limit_violations.is_empty() {
            RedundancyStatus::LimitsViolated
        } else {
            RedundancyStatus::Tracked
        };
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

struct Traj {
    t: Vec<f64>,
    q: Vec<DVector<f64>>,
    qd: Vec<DVector<f64>>,
    qdd: Vec<DVector<f64>>,
    status: RedundancyStatus,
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

#[cfg(test)]
mod sym3_tests {
    use super::*;

    #[test]
    fn closed_form_min_eigenvalue_matches_the_eigen_decomposition() {
        let mut seed = 1u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for _ in 0..1000 {
            let j = nalgebra::Matrix3x4::from_fn(|_, _| rnd());
            let a = j * j.transpose();
            let reference = a.symmetric_eigen().eigenvalues.min();
            assert!((min_eigenvalue_sym3(&a) - reference).abs() < 1e-12 * a.norm().max(1.0));
        }
        assert_eq!(
            min_eigenvalue_sym3(&Matrix3::from_diagonal(&Vector3::new(3.0, 1.0, 2.0))),
            1.0
        );
        assert_eq!(min_eigenvalue_sym3(&(Matrix3::identity() * 2.0)), 2.0);
    }
}
