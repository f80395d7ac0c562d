//! The reference of a redundant arm (`n > n_e`): [`hrc_robot::resolve_redundancy`] at the knots
//! (every `k`-th grid sample), the quintic Hermite interpolant of the knots' `(q_d, q̇_d, q̈_d)` in
//! between, and the task error and limit margins of the interpolated samples.

use hrc_planner::{AnyPlan, Cursor, TaskSeries};
use hrc_robot::{FrameId, RobotData, RobotModel};
use nalgebra::DVector;

use crate::error::SimError;
use crate::reference::{JointTrajectory, ReferenceStats};
use crate::reference_stream::task_samples_into;

/// The grid of a reference: `samples` points spaced `spacing` s, knots every `knot_every` samples.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Grid {
    pub spacing: f64,
    pub samples: usize,
    pub knot_every: usize,
}

/// The resolved knots, flat (`n` values per knot), and the state of the interpolation checks.
pub(crate) struct Knots {
    /// Samples per knot actually used.
    k: usize,
    /// Knot spacing `k·spacing` (s).
    h: f64,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    data: RobotData,
    ee: FrameId,
    /// Interpolated samples with a joint beyond a limit.
    interpolated_beyond: usize,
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

impl Knots {
    /// Resolves the redundancy at the knots of `grid` ([`hrc_robot::resolve_redundancy`]: damped
    /// pseudo-inverse with task-error feedback and a null-space pull toward `q_rest`, empty =
    /// `seed`) and records its statistics in `stats`. Knots every `grid.knot_every` samples only
    /// when the last knot is the last sample and the grid ends at or before `tf`: after `tf` the
    /// held plan has a kink in `ẍ`, which a knot's `q̈` (a central difference) and the
    /// interpolant would smear over a whole knot interval. Otherwise every sample is a knot.
    pub fn resolve(
        plan: &AnyPlan,
        robot: &RobotModel,
        grid: &Grid,
        seed: Vec<f64>,
        q_rest: &[f64],
        stats: &mut ReferenceStats,
    ) -> Result<Self, SimError> {
        let Grid {
            spacing,
            samples,
            knot_every,
        } = *grid;
        let (n, ne) = (robot.dof(), plan.task_dim());
        let (t0, tf) = plan.horizon();
        let rest: Vec<f64> = if q_rest.len() == n {
            q_rest.to_vec()
        } else {
            seed.clone()
        };
        let tf_idx = (tf - t0) / spacing;
        let aligned = |k: usize| (samples - 1) % k == 0 && tf_idx >= (samples - 1) as f64 - 1e-6;
        let k = if knot_every > 1 && samples > 1 && aligned(knot_every) {
            knot_every
        } else {
            1
        };
        stats.redundancy_knot_every = k;
        // The knots are the grid samples 0, k, 2k, … (all of them for k = 1).
        let times: Vec<f64> = (0..samples)
            .step_by(k)
            .map(|j| t0 + j as f64 * spacing)
            .collect();
        let mut task = TaskSeries::with_capacity(times.len() * ne);
        task_samples_into(plan, &times, &mut Cursor::default(), &mut task)?;
        let knots = |v: &[f64]| {
            v.chunks_exact(ne)
                .map(DVector::from_column_slice)
                .collect::<Vec<_>>()
        };
        let problem = hrc_robot::RedundancyProblem {
            frame: robot.ee_frame(),
            samples: hrc_robot::TaskSamples {
                t0,
                dt: spacing * k as f64,
                x: knots(&task.x),
                xd: knots(&task.xd),
                xdd: knots(&task.xdd),
            },
            q_start: DVector::from_vec(seed),
            q_rest: DVector::from_vec(rest),
        };
        drop(task);
        let mut data = robot.create_data();
        let res = hrc_robot::resolve_redundancy(
            robot,
            &mut data,
            &problem,
            &hrc_robot::RedundancySettings::default(),
        )?;
        drop(problem);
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
        let flat = |v: &[DVector<f64>]| v.iter().flat_map(|r| r.iter().copied()).collect();
        Ok(Self {
            k,
            h: spacing * k as f64,
            q: flat(&res.q),
            qd: flat(&res.qd),
            qdd: flat(&res.qdd),
            data,
            ee: robot.ee_frame(),
            interpolated_beyond: 0,
        })
    }

    /// Appends the samples `first …` (one per task sample of `task`) to `out`: knot samples are
    /// copied, the ones in between (k > 1) interpolated, and their task error and limit margins
    /// recorded in `out`'s statistics.
    pub fn fill(
        &mut self,
        robot: &RobotModel,
        first: usize,
        task: &TaskSeries,
        out: &mut JointTrajectory,
        stats: &mut ReferenceStats,
    ) -> Result<(), SimError> {
        let (n, ne, k) = (robot.dof(), out.n_e, self.k);
        let count = task.x.len() / ne.max(1);
        let mut q = vec![0.0; n];
        for (row, j) in (first..first + count).enumerate() {
            let (kn, r) = (j / k, j % k);
            if r == 0 {
                let knot = kn * n..(kn + 1) * n;
                out.q_d.extend_from_slice(&self.q[knot.clone()]);
                out.qd_d.extend_from_slice(&self.qd[knot.clone()]);
                out.qdd_d.extend_from_slice(&self.qdd[knot]);
                continue;
            }
            let s = r as f64 / k as f64;
            for (i, qi) in q.iter_mut().enumerate() {
                let (a, b) = (kn * n + i, (kn + 1) * n + i);
                let (p, v, acc) = quintic_hermite(
                    [self.q[a], self.qd[a], self.qdd[a]],
                    [self.q[b], self.qd[b], self.qdd[b]],
                    self.h,
                    s,
                );
                *qi = p;
                out.qd_d.push(v);
                out.qdd_d.push(acc);
            }
            out.q_d.extend_from_slice(&q);
            // Task error and limit margins of the interpolated samples.
            let pe = hrc_robot::frame_position(robot, &mut self.data, &q, self.ee)?;
            let err = (0..ne)
                .map(|c| (pe[c] - task.x[row * ne + c]).powi(2))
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
            self.interpolated_beyond += beyond as usize;
        }
        Ok(())
    }

    /// Adds the interpolated samples beyond a limit to `stats` and errors when the interpolated
    /// reference left the path by more than the resolution's task tolerance (`t0`: plan start).
    pub fn finish(&self, stats: &mut ReferenceStats, t0: f64) -> Result<(), SimError> {
        stats.limit_violations += self.interpolated_beyond;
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
        Ok(())
    }
}
