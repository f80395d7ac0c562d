//! What a solve holds at its peak, estimated before it runs: the dense-output steps of its two
//! integrations (a Riccati sweep, and the costate or the second sweep) when both are stored (a
//! solve into buffers with a capacity: the online planner), or, for [`crate::solve`] with the
//! default [`Method::Forward`], the costate's steps and the forward sweep's checkpoints
//! (`checkpoint.rs`). The caller's memory budget refuses a request whose estimate does not fit
//! (`hrc::memory_budget`).

use crate::dopri5::DenseStep;
use crate::settings::{Method, RiccatiSettings, StepControl};
use crate::sweep::{CostatePair, SweepState};

/// The estimate of [`solve_memory`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveMemory {
    /// Steps each integration stores: with fixed steps the count the horizon needs (one more per
    /// breakpoint); with adaptive steps the count reserved up front (one per 10 ms, at most 10⁵,
    /// and the budget `max_steps`), which the adaptive steps of the shipped scenarios stay below.
    pub steps_per_integration: f64,
    /// Bytes of both integrations' steps (the layout of a solve into buffers with a capacity,
    /// [`crate::solve_into`], and of [`Method::TwoSweep`] and [`Method::Backward`]).
    pub bytes: f64,
    /// Bytes [`crate::solve`] holds at its peak: for [`Method::Forward`] the costate's steps, 16
    /// bytes per forward step, a checkpoint per 256 forward steps and three chunks of 257 forward
    /// steps; for the other methods [`SolveMemory::bytes`].
    pub plan_bytes: f64,
}

/// Bytes of one stored step of the Riccati sweep and of the costate integration, for `n_e`.
fn step_bytes(n_e: usize) -> (usize, usize) {
    fn sizes<const N: usize>() -> (usize, usize) {
        (
            std::mem::size_of::<DenseStep<SweepState<N>>>(),
            std::mem::size_of::<DenseStep<CostatePair<N>>>(),
        )
    }
    match n_e {
        1 => sizes::<3>(),
        2 => sizes::<6>(),
        _ => sizes::<9>(),
    }
}

/// The memory a solve over `span` seconds (with `breakpoints` parameter knots inside it) of a task of
/// dimension `n_e` needs to complete with `settings`. Not capped by `max_steps`: a fixed step that
/// would need more steps than the budget is counted at what it needs (the solve would stop at
/// `max_steps` with status `max-steps-reached`).
pub fn solve_memory(
    settings: &RiccatiSettings,
    span: f64,
    n_e: usize,
    breakpoints: usize,
) -> SolveMemory {
    let steps = estimated_steps(settings, span, breakpoints);
    let (sweep, costate) = step_bytes(n_e);
    let second = match settings.method {
        Method::TwoSweep => sweep,
        Method::Forward | Method::Backward => costate,
    };
    let bytes = steps * (sweep + second) as f64;
    let plan_bytes = match settings.method {
        Method::Forward if !holds_forward_sweep(steps, sweep) => {
            let chunk = crate::checkpoint::CHUNK as f64;
            let (mark, span) = checkpoint_bytes(n_e);
            steps * (costate + span) as f64
                + (steps / chunk).ceil() * mark as f64
                + 3.0 * (chunk + 1.0) * sweep as f64
        }
        Method::Forward | Method::TwoSweep | Method::Backward => bytes,
    };
    SolveMemory {
        steps_per_integration: steps,
        bytes,
        plan_bytes,
    }
}

/// A forward sweep whose estimated steps take at most this many bytes is held whole, as the
/// costate integration reads it (one integration); a longer one is kept as checkpoints and
/// recomputed a chunk at a time while the costate is integrated (`crate::checkpoint`: flat memory,
/// one more forward integration). 16 MiB: the paper scenario (tf = 10 s, about 10³ steps of
/// 1.7 kB) is held, so its solve costs what it did; tf ≥ 100 s is checkpointed.
pub(crate) const HOLD_SWEEP_BYTES: f64 = 16.0 * 1024.0 * 1024.0;

/// The steps an integration over `span` seconds (with `breakpoints` knots) is estimated to take:
/// exact for a fixed step, one per 10 ms (at most 10⁵ and `max_steps`) for the adaptive one.
pub(crate) fn estimated_steps(settings: &RiccatiSettings, span: f64, breakpoints: usize) -> f64 {
    let cuts = 1.0 + breakpoints as f64;
    match settings.step {
        StepControl::Fixed { h } => (span / h).ceil() + cuts,
        StepControl::Adaptive { .. } => {
            ((span / 1e-2).min(1e5).floor() + cuts).min(settings.max_steps as f64)
        }
    }
}

/// True when a forward sweep of `steps` estimated steps of `step_bytes` each is held whole
/// ([`HOLD_SWEEP_BYTES`]).
pub(crate) fn holds_forward_sweep(steps: f64, step_bytes: usize) -> bool {
    steps * step_bytes as f64 <= HOLD_SWEEP_BYTES
}

/// Bytes of one checkpoint of the forward sweep and of one step's span, for `n_e`.
fn checkpoint_bytes(n_e: usize) -> (usize, usize) {
    match n_e {
        1 => crate::checkpoint::sizes::<3>(),
        2 => crate::checkpoint::sizes::<6>(),
        _ => crate::checkpoint::sizes::<9>(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_step_sizes_are_those_of_the_stored_steps() {
        // n_e = 2: 16 + 5 (36 + 6) 8 = 1696 bytes a sweep step (the 7.1 GB of issue #30 was the
        // old 2²² step reservation at this size).
        assert_eq!(step_bytes(2), (1696, 16 + 5 * 12 * 8));
    }

    #[test]
    fn a_tiny_fixed_step_is_counted_at_what_the_horizon_needs() {
        let s = RiccatiSettings {
            step: StepControl::Fixed { h: 1e-7 },
            ..Default::default()
        };
        let m = solve_memory(&s, 10.0, 2, 0);
        assert_eq!(m.steps_per_integration, 1e8 + 1.0);
        let per = (1696 + step_bytes(2).1) as f64;
        assert_eq!(m.bytes, (1e8 + 1.0) * per);
        let adaptive = solve_memory(&RiccatiSettings::default(), 10.0, 2, 3);
        assert_eq!(adaptive.steps_per_integration, 1004.0);
        // The default forward method holds the costate's steps and 16 bytes per forward step.
        assert_eq!(checkpoint_bytes(2).1, 16);
        let per = (step_bytes(2).1 + 16) as f64;
        assert!(m.plan_bytes > (1e8 + 1.0) * per && m.plan_bytes < (1e8 + 1.0) * (per + 4.0));
    }

    #[test]
    fn the_plan_estimate_bounds_the_paper_plan_at_ten_thousand_seconds() {
        // Measured (docs/BENCHMARKS.md): 28 785 forward and 15 485 costate steps at tf = 10 000 s,
        // under the 10⁵ steps per integration the estimate reserves: 59 MB ≥ what is held, 8.3 MB.
        let m = solve_memory(&RiccatiSettings::default(), 1e4, 2, 0);
        assert_eq!(m.steps_per_integration, 1e5 + 1.0);
        let held = 15_485.0 * step_bytes(2).1 as f64 + 28_785.0 * 16.0;
        assert!(
            m.plan_bytes > held && m.plan_bytes < 6e7,
            "{}",
            m.plan_bytes
        );
    }
}
