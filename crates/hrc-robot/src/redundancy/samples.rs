//! The task reference of the redundancy resolution: samples `x_d, ẋ_d, ẍ_d` at a fixed rate and
//! their quintic Hermite interpolant.

use nalgebra::DVector;

use super::settings::invalid;
use crate::error::{check_len, Result, RobotError};

/// Task-space reference sampled at a fixed rate: `x_d(t_k), ẋ_d(t_k), ẍ_d(t_k)` at
/// `t_k = t0 + k Δt`, `k = 0 … N−1`, each a vector of length `n_e` (m, m/s, m/s²).
#[derive(Debug, Clone, PartialEq)]
pub struct TaskReferenceSamples {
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

impl TaskReferenceSamples {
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

    pub(super) fn validate(&self) -> Result<()> {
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

    /// The piece `k ∈ [lo, hi]` and the local coordinate `s = (t − t_k)/Δt` of time `t`
    /// (`k = ⌊(t − t0)/Δt⌋` clamped; the end pieces extrapolate).
    fn locate(&self, t: f64, lo: usize, hi: usize) -> (usize, f64) {
        let u = (t - self.t0) / self.dt;
        let k = (u.floor().max(0.0) as usize).clamp(lo, hi);
        (k, u - k as f64)
    }

    /// Quintic Hermite interpolant `(x_d, ẋ_d)` at `t` (extrapolated by the end pieces).
    #[inline]
    pub(super) fn eval(&self, t: f64, x: &mut DVector<f64>, xd: &mut DVector<f64>) {
        let (k, s) = self.locate(t, 0, self.len() - 2);
        for r in 0..x.len() {
            (x[r], xd[r]) = Quintic::of(self, k, r).at(s);
        }
    }

    /// [`TaskReferenceSamples::eval`] with the coefficients of the pieces given: `pieces` holds the rows
    /// (`n_e` = `x.len()` per piece) of the consecutive pieces `k_a … k_b` of the grid
    /// `t0 + k Δt` of `self` (whose samples are not read), and `t` is located among them,
    /// `k = ⌊(t − t0)/Δt⌋` clamped to `[k_a, k_b]`. With the pieces `max(0, j−1) … min(j+1, N−2)`
    /// this equals [`TaskReferenceSamples::eval`] bit for bit at every `t` within a quarter step of
    /// `[t_j, t_{j+1}]` (with a single piece 0 of two samples, at every `t`).
    #[inline(always)]
    pub(super) fn eval_first_piece(
        &self,
        pieces: &[Quintic],
        t: f64,
        x: &mut DVector<f64>,
        xd: &mut DVector<f64>,
    ) {
        let n_e = x.len();
        let (lo, hi) = (pieces[0].k, pieces[pieces.len() - n_e].k);
        let (k, s) = self.locate(t, lo, hi);
        let row = (k - lo) * n_e;
        for r in 0..n_e {
            (x[r], xd[r]) = pieces[row + r].at(s);
        }
    }
}

/// One row of one piece of the quintic Hermite interpolant: the polynomial
/// `x(s) = p0 + v0 s + c2 s² + … + c5 s⁵` in `s = (t − t_k)/Δt` (velocities scaled by `Δt`).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Quintic {
    p0: f64,
    v0: f64,
    c2: f64,
    c3: f64,
    c4: f64,
    c5: f64,
    h: f64,
    /// The piece index `k`.
    pub k: usize,
}

impl Quintic {
    /// Row `r` of piece `k` of `samples`, matching `(x, ẋ, ẍ)` at both ends.
    pub fn of(samples: &TaskReferenceSamples, k: usize, r: usize) -> Self {
        let end = |j: usize| [samples.x[j][r], samples.xd[j][r], samples.xdd[j][r]];
        Self::between(k, samples.dt, end(k), end(k + 1))
    }

    /// Piece `k` of step `h` (s) between the samples `a = (x, ẋ, ẍ)(t_k)` and
    /// `b = (x, ẋ, ẍ)(t_{k+1})` of one row.
    pub fn between(k: usize, h: f64, a: [f64; 3], b: [f64; 3]) -> Self {
        let (p0, p1) = (a[0], b[0]);
        let v0 = a[1] * h;
        let v1 = b[1] * h;
        let a0 = a[2] * h * h;
        let a1 = b[2] * h * h;
        let dp = p1 - p0;
        Self {
            p0,
            v0,
            c2: 0.5 * a0,
            c3: 10.0 * dp - 6.0 * v0 - 4.0 * v1 - 0.5 * (3.0 * a0 - a1),
            c4: -15.0 * dp + 8.0 * v0 + 7.0 * v1 + 0.5 * (3.0 * a0 - 2.0 * a1),
            c5: 6.0 * dp - 3.0 * v0 - 3.0 * v1 - 0.5 * (a0 - a1),
            h,
            k,
        }
    }

    /// `(x, ẋ)` at the local coordinate `s`.
    #[inline]
    fn at(&self, s: f64) -> (f64, f64) {
        let Self {
            p0,
            v0,
            c2,
            c3,
            c4,
            c5,
            h,
            ..
        } = *self;
        (
            p0 + s * (v0 + s * (c2 + s * (c3 + s * (c4 + s * c5)))),
            (v0 + s * (2.0 * c2 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)))) / h,
        )
    }
}
