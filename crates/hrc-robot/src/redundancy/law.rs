//! The velocity law `q̇_d = F(t, q_d)` (module documentation of [`super`]): damped pseudo-inverse
//! with task-error feedback, the null-space objective and the velocity policy.

#![allow(non_snake_case)]

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use super::samples::{Quintic, TaskReferenceSamples};
use super::settings::{RedundancySettings, VelocityLimitPolicy};
use crate::algorithms::{
    frame_jacobian, frame_position, position_jacobian_cols, position_jacobian_cols_after_fk,
};
use crate::data::RobotData;
use crate::error::{check_len, Result};
use crate::model::{FrameId, RobotModel};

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
#[derive(Debug, Clone, Copy)]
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

/// The scalar settings the law reads at every evaluation (copied from [`RedundancySettings`]).
#[derive(Debug, Clone, Copy)]
struct Gains {
    task_gain: f64,
    singular_threshold: f64,
    max_damping: f64,
    null_gain: f64,
    velocity_policy: VelocityLimitPolicy,
}

/// What an evaluation of the law reads besides its own buffers: the robot and the task reference
/// (with, for two samples, the coefficients of its one piece).
#[derive(Clone, Copy)]
pub(super) struct Env<'a> {
    pub model: &'a RobotModel,
    pub samples: &'a TaskReferenceSamples,
    pub piece: Option<&'a [Quintic]>,
}

/// [`Law::eval`] as an operation of the runtime target-feature dispatch.
struct EvalOp<'a, 'e> {
    law: &'a mut Law,
    env: Env<'e>,
    data: &'a mut RobotData,
    t: f64,
    q: &'a DVector<f64>,
    out: &'a mut DVector<f64>,
    stats: bool,
}

impl pulp::WithSimd for EvalOp<'_, '_> {
    type Output = Eval;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) -> Eval {
        self.law
            .eval_body(self.env, self.data, self.t, self.q, self.out, self.stats)
    }
}

/// Scratch and constants of the velocity law, sized once by `n` and `n_e` (no allocation per
/// evaluation for `n_e = 3`).
#[derive(Debug, Clone)]
pub(super) struct Law {
    s: Gains,
    frame: FrameId,
    n_e: usize,
    /// Velocity limits `v_max,i · fraction` (∞ where the URDF gives none).
    pub vmax: DVector<f64>,
    x: DVector<f64>,
    xd: DVector<f64>,
    J: DMatrix<f64>,
    /// Scratch for the null-space velocity `q̇_0` (length n).
    dq0: DVector<f64>,
    null_terms: Vec<NullTerm>,
    /// The columns of the 3×n position Jacobian (3-D tasks).
    cols: Vec<Vector3<f64>>,
    /// Right-hand-side evaluations so far.
    pub evaluations: usize,
    /// `data` holds the kinematics pass of the `q` of the next evaluation (which then skips it).
    pub kinematics_current: bool,
}

/// What one evaluation of `F` measured.
#[derive(Clone, Copy, Default)]
pub(super) struct Eval {
    pub task_error: f64,
    pub sigma_min: f64,
    pub damped: bool,
    pub null_task_velocity: f64,
    pub velocity_ratio: f64,
    pub scale: f64,
}

impl Law {
    /// The law of `settings` for the task `frame` of dimension `n_e` with rest posture `q_rest`
    /// (sizes are the caller's: `q_rest` of length `model.dof()`).
    pub fn new(
        model: &RobotModel,
        settings: &RedundancySettings,
        frame: FrameId,
        n_e: usize,
        q_rest: &DVector<f64>,
    ) -> Self {
        let n = model.dof();
        let vmax = DVector::from_fn(n, |i, _| {
            let v = model.velocity[i];
            if v.is_finite() && v > 0.0 {
                v * settings.velocity_limit_fraction
            } else {
                f64::INFINITY
            }
        });
        Self {
            s: Gains {
                task_gain: settings.task_gain,
                singular_threshold: settings.singular_threshold,
                max_damping: settings.max_damping,
                null_gain: settings.null_gain,
                velocity_policy: settings.velocity_policy,
            },
            frame,
            n_e,
            vmax,
            x: DVector::zeros(n_e),
            xd: DVector::zeros(n_e),
            J: DMatrix::zeros(n_e, n),
            dq0: DVector::zeros(n),
            null_terms: NullTerm::all(model, settings, q_rest),
            cols: vec![Vector3::zeros(); n],
            evaluations: 0,
            kinematics_current: false,
        }
    }

    /// `out = F(t, q)`. Returns the measurements; with `stats = false` (the RK stages and the
    /// difference points, whose measurements are discarded) the exact `σ_min` is only computed
    /// where the damping needs it (`σ_min < ε`), and `Eval::sigma_min` is otherwise a lower
    /// bound (`ε`); under [`VelocityLimitPolicy::Report`] `Eval::velocity_ratio` is then 0.
    ///
    /// Runs through the runtime target-feature dispatch (`hrc_model::simd`; the same bits on
    /// every arch): the reference, the position Jacobian and the 3-D law inline into its AVX2
    /// copy (they were the baseline build's largest part of the Panda tick).
    pub fn eval(
        &mut self,
        env: Env<'_>,
        data: &mut RobotData,
        t: f64,
        q: &DVector<f64>,
        out: &mut DVector<f64>,
        stats: bool,
    ) -> Eval {
        hrc_model::simd::dispatch(EvalOp {
            law: self,
            env,
            data,
            t,
            q,
            out,
            stats,
        })
    }

    /// [`Law::eval`]'s body, compiled into each copy of the dispatch.
    #[inline(always)]
    fn eval_body(
        &mut self,
        env: Env<'_>,
        data: &mut RobotData,
        t: f64,
        q: &DVector<f64>,
        out: &mut DVector<f64>,
        stats: bool,
    ) -> Eval {
        self.evaluations += 1;
        let n_e = self.n_e;
        if n_e != 3 {
            self.kinematics_current = false;
        }
        self.reference_at(env, t);
        let p = if n_e == 3 {
            if std::mem::take(&mut self.kinematics_current) {
                position_jacobian_cols_after_fk(env.model, data, self.frame, &mut self.cols)
            } else {
                position_jacobian_cols(env.model, data, q.as_slice(), self.frame, &mut self.cols)
            }
        } else {
            let jac = frame_jacobian(env.model, data, q.as_slice(), self.frame)
                .expect("sizes checked at the boundary");
            self.J.copy_from(&jac.rows(0, n_e));
            // Task-frame position from the same kinematics pass.
            let f = &env.model.frames[self.frame.0];
            match f.body {
                None => f.placement.trans,
                Some(b) => data.o_m_i[b].act_point(&f.placement.trans),
            }
        };
        let (e3, task_error) = self.error_to(&p);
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
        let mut dq = self.J.transpose() * solve(&v_task);
        // Secondary objective q̇_0 = −k_null Λ ∇H.
        let mut null_v = 0.0;
        if self.s.null_gain > 0.0 {
            self.null_objective_velocity(q);
            let dq0 = &self.dq0;
            // (I − J⁺J) q̇_0
            let jq0 = &self.J * dq0;
            let proj = dq0 - self.J.transpose() * solve(&jq0);
            null_v = (&self.J * &proj).norm();
            dq += proj;
        }
        out.copy_from(&dq);
        self.finish(out, stats, task_error, sigma_min, lambda2 > 0.0, null_v)
    }

    /// `x_d(t), ẋ_d(t)` into the law's buffers.
    #[inline(always)]
    fn reference_at(&mut self, env: Env<'_>, t: f64) {
        match env.piece {
            Some(p) => env
                .samples
                .eval_first_piece(p, t, &mut self.x, &mut self.xd),
            None => env.samples.eval(t, &mut self.x, &mut self.xd),
        }
    }

    /// The task error `e = x_d − p` (first `n_e` rows, the rest 0) and `‖e‖` (m) for the frame
    /// position `p`, with `x_d` from [`Law::reference_at`].
    #[inline(always)]
    fn error_to(&self, p: &Vector3<f64>) -> (Vector3<f64>, f64) {
        let mut e3 = Vector3::zeros();
        for r in 0..self.n_e {
            e3[r] = self.x[r] - p[r];
        }
        (e3, e3.norm())
    }

    /// The task error `‖x_d(t) − p(q)‖` (m) alone, from one kinematics pass (NaN for a
    /// non-finite `q`).
    pub fn task_error(
        &mut self,
        env: Env<'_>,
        data: &mut RobotData,
        t: f64,
        q: &DVector<f64>,
    ) -> f64 {
        self.kinematics_current = false;
        self.reference_at(env, t);
        match frame_position(env.model, data, q.as_slice(), self.frame) {
            Ok(p) => self.error_to(&p).1,
            Err(_) => f64::NAN,
        }
    }

    /// The damping `λ²` of the pseudo-inverse for the smallest singular value `σ_min` of `J`:
    /// zero above `singular_threshold` ε, ramping to `max_damping²` as `σ_min → 0`.
    #[inline(always)]
    fn damping2(&self, sigma_min: f64) -> f64 {
        crate::dls::damping2(sigma_min, self.s.singular_threshold, self.s.max_damping)
    }

    /// The secondary-objective velocity `q̇_0 = −k_null Λ ∇H(q)` (posture plus limit band) into
    /// `self.dq0`: per joint `q̇_0,i = −k_null w_i (q_i − q_rest,i) − k_null (r_i/δ_i)² w_lim (q_i − b_i)`,
    /// the second term only on the limit bands (constants in [`NullTerm`]).
    #[inline(always)]
    fn null_objective_velocity(&mut self, q: &DVector<f64>) {
        for (i, c) in self.null_terms.iter().enumerate() {
            let mut v = c.posture * (q[i] - c.rest);
            if q[i] > c.band_hi {
                v += c.limit * (q[i] - c.band_hi);
            } else if q[i] < c.band_lo {
                v += c.limit * (q[i] - c.band_lo);
            }
            self.dq0[i] = v;
        }
    }

    /// Applies the velocity policy to `out = F` and collects the measurements.
    #[inline(always)]
    fn finish(
        &self,
        out: &mut DVector<f64>,
        stats: bool,
        task_error: f64,
        sigma_min: f64,
        damped: bool,
        null_task_velocity: f64,
    ) -> Eval {
        let (velocity_ratio, scale) = self.velocity_policy(out, stats);
        Eval {
            task_error,
            sigma_min,
            damped,
            null_task_velocity,
            velocity_ratio,
            scale,
        }
    }

    /// The largest `|q̇_i| / q̇_max,i`, and the scale applied to `dq` under
    /// [`VelocityLimitPolicy::Scale`] (1 otherwise). Under [`VelocityLimitPolicy::Report`]
    /// without `stats` the ratio is not needed and is returned as 0.
    #[inline(always)]
    fn velocity_policy(&self, dq: &mut DVector<f64>, stats: bool) -> (f64, f64) {
        if !stats && self.s.velocity_policy == VelocityLimitPolicy::Report {
            return (0.0, 1.0);
        }
        // On slices, as the planner's checks (nalgebra's matrix iterators cost about 15
        // instructions an entry there).
        let ratio = dq
            .as_slice()
            .iter()
            .zip(self.vmax.as_slice())
            .fold(0.0f64, |m, (v, vmax)| m.max(v.abs() / vmax));
        if self.s.velocity_policy == VelocityLimitPolicy::Scale && ratio > 1.0 {
            *dq *= 1.0 / ratio;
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
    #[inline(always)]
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
        for (o, c) in out.as_mut_slice().iter_mut().zip(cols) {
            *o = c.dot(&y);
        }
        let mut null_v = 0.0;
        if self.s.null_gain > 0.0 {
            let mut jq0 = Vector3::<f64>::zeros();
            for (c, q0) in cols.iter().zip(self.dq0.as_slice()) {
                jq0 += c * *q0;
            }
            let z = solve(jq0);
            let mut jp = Vector3::<f64>::zeros();
            for ((o, c), q0) in out
                .as_mut_slice()
                .iter_mut()
                .zip(cols)
                .zip(self.dq0.as_slice())
            {
                let p = q0 - c.dot(&z);
                *o += p;
                jp += c * p;
            }
            null_v = jp.norm();
        }
        self.finish(out, stats, task_error, sigma_min, lambda2 > 0.0, null_v)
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

#[cfg(all(test, target_arch = "x86_64"))]
mod arch_tests;
