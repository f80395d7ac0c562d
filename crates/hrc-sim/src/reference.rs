//! The reference stage: plan `x*(t)` → joint reference `q_d, q̇_d, q̈_d` (ARCHITECTURE: "Reference").

use hrc_control::JointReference;
use hrc_planner::{AnyPlan, Cursor, TaskSeries};
use hrc_robot::dls::{damping2, min_singular_value2};
use hrc_robot::{ElbowBranch, IkSettings, Planar2, RobotModel};
use nalgebra::{DMatrix, DVector, Matrix2, Vector2};
use serde::Serialize;

use crate::error::SimError;
use crate::plant::planar2_params_of;
use crate::reach::{hold_in_reach, TimeSpan};
use crate::settings::SimSettings;

/// How the reference was computed and how close it came to a singularity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReferenceStats {
    /// True for the closed-form planar IK, false for the numeric damped-least-squares IK.
    pub analytic_ik: bool,
    /// Samples at which the Jacobian inverse was damped (`s_min < sim.singular_threshold`; for a
    /// redundant arm: knots of the redundancy resolution, below its own threshold, 0.04 m).
    pub damped_samples: usize,
    /// Smallest singular value of `J(q_d)` met (m/rad; redundant arms: at the knots).
    pub min_singular_value: f64,
    /// Largest change of `q_d` between neighbouring samples (rad): a jump means a branch switch.
    pub max_joint_step: f64,
    /// Largest IK position residual `‖x(q_d) − x*‖` (m).
    pub max_ik_residual: f64,
    /// Joint-limit violations of a redundant arm's reference: the excursions reported by the
    /// redundancy resolution at its knots plus the interpolated samples beyond a limit (0 for other arms).
    pub limit_violations: usize,
    /// Smallest distance of `q_d` to a joint position limit (rad; redundant arms only, else infinite).
    pub min_limit_margin: f64,
    /// Samples per redundancy-resolution knot actually used (1 = every sample; redundant arms).
    /// Larger than 1 only when the last knot is the last sample and the run ends at or before `tf`.
    pub redundancy_knot_every: usize,
    /// Samples whose planned point lay outside the arm's reach and were held at the closest
    /// reachable point (`sim.unreachable = "hold"`; planar arm).
    pub unreachable_samples: usize,
    /// The time span of those samples (plan time, s), if any.
    pub unreachable_span: Option<TimeSpan>,
    /// Largest distance of such a point outside the reach, m (0 without any).
    pub max_unreachable_excess: f64,
}

/// The joint reference on a uniform grid `s_k = k·spacing`, `k = 0 … K` (simulation time, s; plan
/// time `t = t0 + s`), stored flat (`n` values per sample), with the plan's task-space position and
/// human force at the same samples:
///
/// ```text
/// q_d   = IK(x*)                    (analytic planar IK on one elbow branch, unwrapped: continuous)
/// q̇_d   = J⁺(q_d) ẋ*                (J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹, λ = 0 away from singularities)
/// q̈_d   = J⁺(q_d) (ẍ* − J̇(q_d, q̇_d) q̇_d)
/// ```
///
/// `x*, ẋ*, ẍ*` and `f_h` come analytically from the plan (`Ẋ = AX + Bu`, eq. `xdot`); nothing is
/// finite-differenced. After `tf` the goal is held: `x* = x*(tf)`, `ẋ* = ẍ* = 0`, `f_h = f_h(tf)`.
#[derive(Debug, Clone)]
pub struct JointTrajectory {
    /// Joints n.
    pub n: usize,
    /// Task dimension `n_e`.
    pub n_e: usize,
    /// Grid spacing (s).
    pub spacing: f64,
    /// `q_d` (rad), `n` per sample.
    pub q_d: Vec<f64>,
    /// `q̇_d` (rad/s), `n` per sample.
    pub qd_d: Vec<f64>,
    /// `q̈_d` (rad/s²), `n` per sample.
    pub qdd_d: Vec<f64>,
    /// Planned position `x*` (m), `n_e` per sample.
    pub x: Vec<f64>,
    /// Planned human force `f_h` (N), `n_e` per sample.
    pub fh: Vec<f64>,
    /// Its rate `ḟ_h` (N/s, from `Ẋ = AX + Bu`; 0 after `tf`), `n_e` per sample.
    pub fh_rate: Vec<f64>,
    /// Diagnostics.
    pub stats: ReferenceStats,
}

/// Task-space samples of a plan at `times`, flat `n_e` per sample; held after `tf`.
fn task_samples(plan: &AnyPlan, times: &[f64]) -> TaskSeries {
    let ne = plan.task_dim();
    let (_, tf) = plan.horizon();
    let mut out = TaskSeries::with_capacity(times.len() * ne);
    let mut cur = Cursor::default();
    for &t in times {
        let hold = t > tf;
        plan.task_sample_into(t, &mut cur, &mut out);
        if hold {
            let l = out.xd.len();
            out.xd[l - ne..].fill(0.0);
            out.xdd[l - ne..].fill(0.0);
            out.fh_rate[l - ne..].fill(0.0);
        }
    }
    out
}

/// The quintic Hermite interpolant on `[0, h]` (s) of the end values `(p, ṗ, p̈)` at `s·h`,
/// `s ∈ [0, 1]`: returns `(p, ṗ, p̈)` there (exact for polynomials of degree ≤ 5; C² across knots).
#[inline]
fn quintic_hermite(a: [f64; 3], b: [f64; 3], h: f64, s: f64) -> (f64, f64, f64) {
    let (p0, v0, a0) = (a[0], a[1] * h, a[2] * h * h);
    let (p1, v1, a1) = (b[0], b[1] * h, b[2] * h * h);
    let dp = p1 - p0;
    let c2 = 0.5 * a0;
    let c3 = 10.0 * dp - 6.0 * v0 - 4.0 * v1 - 0.5 * (3.0 * a0 - a1);
    let c4 = -15.0 * dp + 8.0 * v0 + 7.0 * v1 + 0.5 * (3.0 * a0 - 2.0 * a1);
    let c5 = 6.0 * dp - 3.0 * v0 - 3.0 * v1 - 0.5 * (a0 - a1);
    let p = p0 + s * (v0 + s * (c2 + s * (c3 + s * (c4 + s * c5))));
    let v = v0 + s * (2.0 * c2 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)));
    let acc = 2.0 * c2 + s * (6.0 * c3 + s * (12.0 * c4 + s * 20.0 * c5));
    (p, v / h, acc / (h * h))
}

/// Options of [`JointTrajectory::build`] (usually [`ReferenceOptions::from_sim`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceOptions<'a> {
    /// Branch of the analytic planar IK.
    pub elbow: ElbowBranch,
    /// Smallest singular value of `J` (m/rad) below which the inverse is damped (planar and
    /// non-redundant arms; the redundancy resolution uses [`hrc_robot::RedundancySettings`]' own).
    pub singular_threshold: f64,
    /// Largest damping `λ_max` (m/rad) of the damped inverse (as `singular_threshold`).
    pub max_damping: f64,
    /// Warm start of the numeric IK (rad; empty = zeros).
    pub q_init: &'a [f64],
    /// Rest posture of the redundancy resolution (rad; empty = `q_init`).
    pub q_rest: &'a [f64],
    /// Resolve the redundancy at every `knot_every`-th sample and interpolate in between (≥ 1);
    /// used only when the last sample is a knot and the grid ends at or before `tf`
    /// ([`ReferenceStats::redundancy_knot_every`]).
    pub knot_every: usize,
    /// Hold planned points outside the planar arm's reach at the closest reachable point
    /// (`sim.unreachable = "hold"`) instead of failing.
    pub hold_unreachable: bool,
}

impl Default for ReferenceOptions<'_> {
    /// The [`SimSettings`] defaults: elbow down, threshold and damping 0.05, no warm start, every sample.
    fn default() -> Self {
        Self {
            elbow: ElbowBranch::Down,
            singular_threshold: 0.05,
            max_damping: 0.05,
            q_init: &[],
            q_rest: &[],
            knot_every: 1,
            hold_unreachable: true,
        }
    }
}

impl<'a> ReferenceOptions<'a> {
    /// The options of a simulator configuration for a grid of spacing `sim.dt`
    /// (`knot_every = sim.steps_per_redundancy_knot()`).
    pub fn from_sim(sim: &'a SimSettings) -> Self {
        Self {
            elbow: sim.elbow,
            singular_threshold: sim.singular_threshold,
            max_damping: sim.max_damping,
            q_init: &sim.q0,
            q_rest: &sim.q_rest,
            knot_every: sim.steps_per_redundancy_knot(),
            hold_unreachable: sim.unreachable == crate::Unreachable::Hold,
        }
    }
}

impl JointTrajectory {
    /// Builds the reference for `robot` (the nominal model) from `plan` at `samples` grid points
    /// spaced `spacing` s from the plan start, with [`ReferenceOptions`]: `elbow` selects the planar
    /// IK branch; `q_init` seeds the numeric IK of non-planar robots. A redundant arm (`n > n_e`, e.g. the Panda on a 3-D
    /// position task) is resolved by [`hrc_robot::resolve_redundancy`]: damped pseudo-inverse with
    /// task-error feedback and a null-space pull toward `q_rest` (empty = `q_init`) away from the joint
    /// limits, so that `q_d`, `q̇_d`, `q̈_d` are consistent. Errors on an unreachable plan point or a task
    /// dimension that does not fit the robot. `knot_every = k > 1` resolves the redundancy only at
    /// every k-th sample and fills the samples in between with the quintic Hermite interpolant of
    /// the knots' `(q_d, q̇_d, q̈_d)` (see [`crate::SimSettings::redundancy_rate_hz`]); the task error
    /// and the limit margins are then measured at every sample (forward kinematics), not only at
    /// the knots. Ignored for the planar and non-redundant paths.
    pub fn build(
        plan: &AnyPlan,
        robot: &RobotModel,
        spacing: f64,
        samples: usize,
        options: &ReferenceOptions<'_>,
    ) -> Result<Self, SimError> {
        let ReferenceOptions {
            elbow,
            singular_threshold,
            max_damping,
            q_init,
            q_rest,
            knot_every,
            hold_unreachable,
        } = *options;
        let n = robot.dof();
        let ne = plan.task_dim();
        if ne > n {
            return Err(SimError::DimensionMismatch {
                what: "task dimension n_e (must be <= robot dof)".into(),
                expected: n,
                found: ne,
            });
        }
        let t0 = plan.horizon().0;
        let times: Vec<f64> = (0..samples).map(|k| t0 + k as f64 * spacing).collect();
        let TaskSeries {
            x,
            mut xd,
            mut xdd,
            fh,
            fh_rate,
        } = task_samples(plan, &times);
        if let Some(i) = x
            .iter()
            .chain(&xd)
            .chain(&xdd)
            .chain(&fh)
            .position(|v| !v.is_finite())
        {
            return Err(SimError::Reference {
                t: times[(i % x.len()) / ne],
                message: "the plan is not finite".into(),
            });
        }
        let mut stats = ReferenceStats {
            analytic_ik: false,
            damped_samples: 0,
            min_singular_value: f64::INFINITY,
            max_joint_step: 0.0,
            max_ik_residual: 0.0,
            limit_violations: 0,
            min_limit_margin: f64::INFINITY,
            redundancy_knot_every: 1,
            unreachable_samples: 0,
            unreachable_span: None,
            max_unreachable_excess: 0.0,
        };
        let mut q_d = vec![0.0; samples * n];
        let mut qd_d = vec![0.0; samples * n];
        let mut qdd_d = vec![0.0; samples * n];
        let planar = if n == 2 && ne == 2 {
            planar2_params_of(robot)
        } else {
            None
        };
        if let Some(p) = planar {
            stats.analytic_ik = true;
            let arm = Planar2::new(p)?;
            let mut targets: Vec<Vector2<f64>> = x
                .chunks_exact(2)
                .map(|c| Vector2::new(c[0], c[1]))
                .collect();
            if hold_unreachable {
                let held = hold_in_reach(&times, p.reach(), &mut targets, &mut xd, &mut xdd);
                stats.unreachable_samples = held.count;
                stats.unreachable_span = held.span;
                stats.max_unreachable_excess = held.max_excess;
            }
            let qs = arm.ik_path(&targets, elbow).map_err(|e| {
                let k = targets
                    .iter()
                    .position(|t| arm.inverse_kinematics(t, elbow).is_err())
                    .unwrap_or(0);
                SimError::Reference {
                    t: times[k],
                    message: e.to_string(),
                }
            })?;
            for k in 0..samples {
                let q = qs[k];
                let j = arm.jacobian(&q);
                let s = min_singular_value2(&j);
                stats.min_singular_value = stats.min_singular_value.min(s);
                let l2 = damping2(s, singular_threshold, max_damping);
                if l2 > 0.0 {
                    stats.damped_samples += 1;
                }
                let jinv = j.transpose()
                    * (j * j.transpose() + Matrix2::identity() * l2)
                        .try_inverse()
                        .unwrap_or(Matrix2::zeros());
                let v = jinv * Vector2::new(xd[2 * k], xd[2 * k + 1]);
                let a = jinv * (Vector2::new(xdd[2 * k], xdd[2 * k + 1]) - arm.jdot_qdot(&q, &v));
                stats.max_ik_residual = stats
                    .max_ik_residual
                    .max((arm.forward_kinematics(&q) - targets[k]).norm());
                q_d[2 * k..2 * k + 2].copy_from_slice(q.as_slice());
                qd_d[2 * k..2 * k + 2].copy_from_slice(v.as_slice());
                qdd_d[2 * k..2 * k + 2].copy_from_slice(a.as_slice());
            }
        } else if n > ne {
            let mut data = robot.create_data();
            let seed: Vec<f64> = if q_init.len() == n {
                q_init.to_vec()
            } else {
                vec![0.0; n]
            };
            let rest: Vec<f64> = if q_rest.len() == n {
                q_rest.to_vec()
            } else {
                seed.clone()
            };
            // Knots every k samples, only when the last knot is the last sample and the grid ends
            // at or before tf: after tf the held plan has a kink in ẍ, which a knot's q̈ (a central
            // difference) and the interpolant would smear over a whole knot interval. Otherwise
            // every sample.
            let tf_idx = (plan.horizon().1 - t0) / spacing;
            let aligned =
                |k: usize| (samples - 1) % k == 0 && tf_idx >= (samples - 1) as f64 - 1e-6;
            let k = if knot_every > 1 && samples > 1 && aligned(knot_every) {
                knot_every
            } else {
                1
            };
            stats.redundancy_knot_every = k;
            // The knots are the grid samples 0, k, 2k, … (all of them for k = 1).
            let knots = |v: &[f64]| {
                (0..samples)
                    .step_by(k)
                    .map(|j| DVector::from_column_slice(&v[j * ne..(j + 1) * ne]))
                    .collect::<Vec<_>>()
            };
            let (kx, kxd, kxdd) = (knots(&x), knots(&xd), knots(&xdd));
            let problem = hrc_robot::RedundancyProblem {
                frame: robot.ee_frame(),
                samples: hrc_robot::TaskSamples {
                    t0,
                    dt: spacing * k as f64,
                    x: kx,
                    xd: kxd,
                    xdd: kxdd,
                },
                q_start: DVector::from_vec(seed),
                q_rest: DVector::from_vec(rest),
            };
            let res = hrc_robot::resolve_redundancy(
                robot,
                &mut data,
                &problem,
                &hrc_robot::RedundancySettings::default(),
            )?;
            use hrc_robot::RedundancyStatus as R;
            if matches!(
                res.status,
                R::NumericalFailure | R::InitialIkNotConverged | R::TaskErrorExceeded
            ) {
                return Err(SimError::Reference {
                    t: res.stats.max_task_error_t,
                    message: format!(
                        "redundancy resolution failed ({:?}): task error {:.3e} m, smallest singular value {:.3e}",
                        res.status, res.stats.max_task_error, res.stats.min_singular_value
                    ),
                });
            }
            stats.min_singular_value = res.stats.min_singular_value;
            stats.damped_samples = res.stats.damped_samples;
            stats.max_ik_residual = res.stats.max_task_error;
            stats.limit_violations = res.stats.limit_violations.len();
            stats.min_limit_margin = res.stats.min_limit_margin;
            // Knot samples are copied; the ones in between (k > 1) are interpolated and checked.
            let h = spacing * k as f64;
            let ee = robot.ee_frame();
            let mut interpolated_beyond = 0usize;
            for j in 0..samples {
                let (kn, r) = (j / k, j % k);
                let row = j * n..(j + 1) * n;
                if r == 0 {
                    q_d[row.clone()].copy_from_slice(res.q[kn].as_slice());
                    qd_d[row.clone()].copy_from_slice(res.qd[kn].as_slice());
                    qdd_d[row].copy_from_slice(res.qdd[kn].as_slice());
                    continue;
                }
                let s = r as f64 / k as f64;
                for i in 0..n {
                    let (p, v, a) = quintic_hermite(
                        [res.q[kn][i], res.qd[kn][i], res.qdd[kn][i]],
                        [res.q[kn + 1][i], res.qd[kn + 1][i], res.qdd[kn + 1][i]],
                        h,
                        s,
                    );
                    q_d[j * n + i] = p;
                    qd_d[j * n + i] = v;
                    qdd_d[j * n + i] = a;
                }
                // Task error and limit margins of the interpolated samples.
                let q = &q_d[row];
                let pe = hrc_robot::frame_position(robot, &mut data, q, ee)?;
                let err = (0..ne)
                    .map(|c| (pe[c] - x[j * ne + c]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                stats.max_ik_residual = stats.max_ik_residual.max(err);
                let mut beyond = false;
                for (i, qi) in q.iter().enumerate() {
                    let (lo, hi) = (robot.lower_limits()[i], robot.upper_limits()[i]);
                    let m = (qi - lo).min(hi - qi);
                    stats.min_limit_margin = stats.min_limit_margin.min(m);
                    beyond |= m < 0.0;
                }
                interpolated_beyond += beyond as usize;
            }
            stats.limit_violations += interpolated_beyond;
            let tol = hrc_robot::RedundancySettings::default().task_tolerance;
            if stats.max_ik_residual > tol {
                return Err(SimError::Reference {
                        t: t0,
                        message: format!(
                            "the interpolated redundancy reference leaves the path by {:.3e} m (> {tol:.1e} m); use a higher sim.redundancy_rate_hz",
                            stats.max_ik_residual
                        ),
                    });
            }
        } else {
            let mut data = robot.create_data();
            let ee = robot.ee_frame();
            let targets: Vec<&[f64]> = x.chunks_exact(ne).collect();
            let seed = if q_init.len() == n {
                q_init.to_vec()
            } else {
                vec![0.0; n]
            };
            let path = hrc_robot::ik_path(
                robot,
                &mut data,
                ee,
                &targets,
                &seed,
                &IkSettings::default(),
            )?;
            for k in 0..samples {
                let q = path.q[k].as_slice();
                stats.max_ik_residual = stats.max_ik_residual.max(path.residual[k]);
                let jf = hrc_robot::frame_task_jacobian(robot, &mut data, q, ee, ne)?.into_owned();
                let sv = jf.clone().svd(false, false).singular_values;
                let s = sv.min();
                stats.min_singular_value = stats.min_singular_value.min(s);
                let l2 = damping2(s, singular_threshold, max_damping);
                if l2 > 0.0 {
                    stats.damped_samples += 1;
                }
                let jjt = &jf * jf.transpose() + DMatrix::identity(ne, ne) * l2;
                let jinv =
                    jf.transpose() * jjt.try_inverse().unwrap_or_else(|| DMatrix::zeros(ne, ne));
                let v = &jinv * DVector::from_column_slice(&xd[k * ne..(k + 1) * ne]);
                let drift = hrc_robot::frame_jdot_qdot(robot, &mut data, q, v.as_slice(), ee)?;
                let mut rhs = DVector::from_column_slice(&xdd[k * ne..(k + 1) * ne]);
                for r in 0..ne {
                    rhs[r] -= drift.lin[r];
                }
                let a = &jinv * rhs;
                q_d[k * n..(k + 1) * n].copy_from_slice(q);
                qd_d[k * n..(k + 1) * n].copy_from_slice(v.as_slice());
                qdd_d[k * n..(k + 1) * n].copy_from_slice(a.as_slice());
            }
        }
        for k in 1..samples {
            for i in 0..n {
                stats.max_joint_step = stats
                    .max_joint_step
                    .max((q_d[k * n + i] - q_d[(k - 1) * n + i]).abs());
            }
        }
        Ok(Self {
            n,
            n_e: ne,
            spacing,
            q_d,
            qd_d,
            qdd_d,
            x,
            fh,
            fh_rate,
            stats,
        })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.q_d.len() / self.n.max(1)
    }
    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The reference at sample `k` as the controller sees it.
    #[inline]
    pub fn at(&self, k: usize) -> JointReference<'_> {
        let r = k * self.n..(k + 1) * self.n;
        JointReference {
            q_d: &self.q_d[r.clone()],
            qd_d: &self.qd_d[r.clone()],
            qdd_d: &self.qdd_d[r],
        }
    }
    /// The planned human force at sample `k` (N, length `n_e`).
    #[inline]
    pub fn force(&self, k: usize) -> &[f64] {
        &self.fh[k * self.n_e..(k + 1) * self.n_e]
    }
    /// The plan's force rate `ḟ_h` at sample `k` (N/s, length `n_e`; 0 after `tf`).
    #[inline]
    pub fn force_rate(&self, k: usize) -> &[f64] {
        &self.fh_rate[k * self.n_e..(k + 1) * self.n_e]
    }
    /// The force half-way between samples `k` and `k+1` by cubic Hermite interpolation with the
    /// plan's exact rates: `f(s_k + δ/2) ≈ (f_k + f_{k+1})/2 + δ (ḟ_k − ḟ_{k+1})/8` (error O(δ⁴)).
    /// Falls back to the mean where the rate is not finite. Writes `out`.
    #[inline]
    pub fn force_mid(&self, k: usize, out: &mut [f64]) {
        let ne = self.n_e;
        for i in 0..ne {
            let (a, b) = (self.fh[k * ne + i], self.fh[(k + 1) * ne + i]);
            let (da, db) = (self.fh_rate[k * ne + i], self.fh_rate[(k + 1) * ne + i]);
            let corr = self.spacing * (da - db) / 8.0;
            out[i] = 0.5 * (a + b) + if corr.is_finite() { corr } else { 0.0 };
        }
    }
}
