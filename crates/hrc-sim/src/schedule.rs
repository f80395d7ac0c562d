//! The one time grid of a closed-loop run ([`Schedule`]): plant steps, `dt` and the controller's
//! decimation, computed here and nowhere else (the offline run, the online run and its replay,
//! sweeps, the facade's memory estimates, and through them the CLI, Python and C doors).

use serde::Serialize;

use crate::error::{bad, SimError};

/// The most plant steps of one run (`sim.duration / sim.dt`).
pub const MAX_STEPS: usize = 100_000_000;

/// The time grid of a run: plant steps `k = 0 … steps` at `t = t0 + k·dt` (the run ends at
/// `t0 + steps·dt`; `steps + 1` ticks), the controller every `decimation` steps (period
/// `decimation · dt`, zero-order hold in between).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Schedule {
    /// Start time `t₀`, s.
    pub t0: f64,
    /// Plant step `dt`, s.
    pub dt: f64,
    /// Number of plant steps.
    pub steps: usize,
    /// Plant steps per controller period (`1 / (controller_rate_hz · dt)`, an integer ≥ 1).
    pub decimation: usize,
}

impl Schedule {
    /// Plant steps of `duration` at `dt`: `round(duration / dt)`, at least 1 — the one rounding
    /// rule, as a float and without the [`MAX_STEPS`] limit (for estimates and messages).
    pub fn step_count(duration: f64, dt: f64) -> f64 {
        (duration / dt).round().max(1.0)
    }

    /// Plant steps per controller period, `round(1 / (controller_rate_hz · dt))`, at least 1
    /// (checked by [`Schedule::check_rate`]).
    pub fn decimation_of(dt: f64, controller_rate_hz: f64) -> usize {
        (1.0 / (controller_rate_hz * dt)).round().max(1.0) as usize
    }

    /// Checks `dt` in (0, 0.1] s and a controller rate whose period is an integer multiple of
    /// it; the errors name `sim.dt` and `sim.controller_rate_hz`.
    pub fn check_rate(dt: f64, controller_rate_hz: f64) -> Result<(), SimError> {
        if !(dt.is_finite() && dt > 0.0 && dt <= 0.1) {
            return Err(bad("sim.dt", dt, "a value in (0, 0.1] s"));
        }
        if !(controller_rate_hz.is_finite() && controller_rate_hz > 0.0) {
            return Err(bad(
                "sim.controller_rate_hz",
                controller_rate_hz,
                "a finite value > 0 Hz",
            ));
        }
        let ratio = 1.0 / (controller_rate_hz * dt);
        if ratio < 1.0 - 1e-9 || (ratio - ratio.round()).abs() > 1e-6 * ratio {
            return Err(bad(
                "sim.controller_rate_hz",
                controller_rate_hz,
                format!(
                    "a rate whose period is an integer multiple of sim.dt = {dt} s (e.g. 1/dt = {} Hz)",
                    1.0 / dt
                ),
            ));
        }
        Ok(())
    }

    /// The grid of a run of `duration` s from `t0` at `dt` with the controller at
    /// `controller_rate_hz`. Errors name the key: `sim.dt`, `sim.controller_rate_hz`,
    /// `sim.duration` (not finite and > 0, or more than [`MAX_STEPS`] steps).
    pub fn new(t0: f64, duration: f64, dt: f64, controller_rate_hz: f64) -> Result<Self, SimError> {
        Self::check_rate(dt, controller_rate_hz)?;
        if !(duration.is_finite() && duration > 0.0 && t0.is_finite()) {
            return Err(bad(
                "sim.duration",
                duration,
                "a finite value > 0 s from a finite start time",
            ));
        }
        let steps = Self::step_count(duration, dt);
        if steps > MAX_STEPS as f64 {
            return Err(bad(
                "sim.duration",
                duration,
                format!("at most 1e8 steps of sim.dt = {dt} s"),
            ));
        }
        Ok(Self {
            t0,
            dt,
            steps: steps as usize,
            decimation: Self::decimation_of(dt, controller_rate_hz),
        })
    }

    /// Controller samples of the run: `steps / decimation + 1` (the first at `t0`).
    pub fn samples(&self) -> usize {
        self.steps / self.decimation + 1
    }

    /// The controller period `decimation · dt`, s.
    pub fn period(&self) -> f64 {
        self.decimation as f64 * self.dt
    }

    /// The time of the last controller sample, `t0 + (steps / decimation) · decimation · dt`, s.
    pub fn last_sample_time(&self) -> f64 {
        self.t0 + ((self.steps / self.decimation) * self.decimation) as f64 * self.dt
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_decimation_and_samples() {
        let s = Schedule::new(0.0, 10.0, 1e-3, 250.0).unwrap();
        assert_eq!((s.steps, s.decimation, s.samples()), (10_000, 4, 2501));
        assert_eq!(s.period(), 4e-3);
        // Rounded, at least one step.
        assert_eq!(Schedule::new(0.0, 1e-5, 1e-3, 1000.0).unwrap().steps, 1);
        assert_eq!(Schedule::new(0.0, 0.0104, 1e-3, 1000.0).unwrap().steps, 10);
        for (d, dt, rate, key) in [
            (1.0, 0.0, 1000.0, "sim.dt"),
            (1.0, 1e-3, 300.0, "sim.controller_rate_hz"),
            (1.0, 1e-3, 2000.0, "sim.controller_rate_hz"),
            (-1.0, 1e-3, 1000.0, "sim.duration"),
            (1e6, 1e-3, 1000.0, "sim.duration"),
        ] {
            let e = Schedule::new(0.0, d, dt, rate).unwrap_err().to_string();
            assert!(e.contains(key), "{e}");
        }
    }
}
