//! The sample times of a plan, `t0, t0 + dt, …, tf`, described by four numbers and evaluated on
//! demand: a plan sampled at 1 kHz over 10⁴ s is 10⁷ times that need not be held
//! ([`crate::time_grid`] collects them).

use serde::Serialize;

use crate::PlanError;

/// The sample times `t0 + k dt` for `k = 0, 1, …` and `tf` last (exactly `tf`; a last interval
/// shorter than `dt` is kept), without storing them: [`SampleGrid::time`] is bit for bit the `k`-th
/// entry of [`crate::time_grid`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SampleGrid {
    /// First time, s.
    pub t0: f64,
    /// Last time, s.
    pub tf: f64,
    /// Sample period, s.
    pub dt: f64,
    /// Whole periods in the span (`⌊(tf − t0)/dt⌋` up to a relative 10⁻¹²).
    periods: usize,
    /// True when `tf` follows `t0 + periods·dt` as one more (shorter) interval; false when it
    /// replaces that time (they agree within 10⁻⁹ dt).
    extra: bool,
}

impl SampleGrid {
    /// The grid from `t0` to `tf` with period `dt`: `dt` must be finite and positive, and give at
    /// most 10⁸ samples (the error names `--dt`).
    pub fn new(t0: f64, tf: f64, dt: f64) -> Result<Self, PlanError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(PlanError::InvalidSampling {
                what: "--dt".into(),
                expected: "a finite sample period > 0 s".into(),
                found: dt.to_string(),
            });
        }
        let span = tf - t0;
        let n = (span / dt * (1.0 + 1e-12)).floor();
        if n > 1e8 {
            return Err(PlanError::InvalidSampling {
                what: "--dt".into(),
                expected: format!("at most 1e8 samples over {span} s"),
                found: format!("{dt} s ({n:.0} samples)"),
            });
        }
        // Saturating: a span below zero gives no whole period (the grid is `[tf]`).
        let periods = n as usize;
        let last = t0 + periods as f64 * dt;
        Ok(Self {
            t0,
            tf,
            dt,
            periods,
            extra: tf - last > 1e-9 * dt,
        })
    }

    /// Number of sample times.
    pub fn len(&self) -> usize {
        self.periods + 1 + usize::from(self.extra)
    }

    /// Never true: a grid has at least one time.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The `k`-th time (`k < len()`; later `k` give `tf`), s.
    #[inline]
    pub fn time(&self, k: usize) -> f64 {
        if k < self.periods || (k == self.periods && self.extra) {
            self.t0 + k as f64 * self.dt
        } else {
            self.tf
        }
    }

    /// The times in increasing order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = f64> + '_ {
        (0..self.len()).map(|k| self.time(k))
    }

    /// At most about `max` indices spread evenly over the grid, the first and the last always
    /// included (every index when the grid has at most `max` times): the rows a figure draws.
    pub fn picks(&self, max: usize) -> impl Iterator<Item = usize> {
        let n = self.len();
        let stride = n.div_ceil(max.max(2) - 1).max(1);
        let stride = if n <= max { 1 } else { stride };
        (0..n)
            .step_by(stride)
            .chain(((n - 1) % stride != 0).then_some(n - 1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_is_the_collected_times() {
        for (t0, tf, dt) in [
            (0.0, 1.0, 0.3),
            (0.0, 2.0, 0.001),
            (0.5, 10.5, 1e-3),
            (0.0, 1e4, 1e-3),
            (1.0, 1.0, 0.1),
            (0.0, 0.05, 0.1),
        ] {
            let g = SampleGrid::new(t0, tf, dt).unwrap();
            let ts = crate::time_grid(t0, tf, dt).unwrap();
            assert_eq!(g.len(), ts.len());
            assert!(g.iter().zip(&ts).all(|(a, b)| a.to_bits() == b.to_bits()));
        }
    }

    #[test]
    fn picks_cover_the_ends_and_stay_bounded() {
        let g = SampleGrid::new(0.0, 10.0, 1e-3).unwrap();
        assert_eq!(g.picks(20_000).count(), 10_001);
        let p: Vec<usize> = SampleGrid::new(0.0, 1e4, 1e-3)
            .unwrap()
            .picks(1000)
            .collect();
        assert!(p.len() <= 1001 && p.len() >= 999, "{}", p.len());
        assert_eq!((p[0], *p.last().unwrap()), (0, 10_000_000));
    }
}
