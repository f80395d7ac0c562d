//! How the online controller runs a re-plan (`online.replan_mode`, `online.resweep_slice_steps`;
//! docs/ONLINE.md §3.2): time-sliced over the following ticks (the default), whole inside the
//! deciding tick, or on a background worker thread. The controller side is
//! `controller/replan.rs`; the resumable sweep and the worker are `hrc_planner::OnlinePlanner`'s.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The default `online.resweep_slice_steps` of the Panda (`n_e = 3`, a 9-dimensional interaction
/// state): Riccati trial steps of a time-sliced re-sweep per tick, chosen so that the worst tick of
/// `panda_handover_change` stays well under 100 µs (docs/BENCHMARKS.md, "Worst-case tick").
pub const DEFAULT_RESWEEP_SLICE_STEPS: usize = 4;

/// The slice of `online.resweep_slice_steps` for an interaction state of dimension `nx = 3 n_e`:
/// the setting, or by default [`DEFAULT_RESWEEP_SLICE_STEPS`] scaled by the cost of a Riccati step,
/// `∝ nx³` (the matrix products): `⌈4 · (9 / nx)³⌉`, 4 for `n_e = 3`, 14 for `n_e = 2`, so that a
/// slice costs about the same on either.
pub fn resweep_slice_steps(setting: Option<usize>, nx: usize) -> usize {
    setting.unwrap_or_else(|| {
        let r = 9.0 / nx.max(1) as f64;
        (DEFAULT_RESWEEP_SLICE_STEPS as f64 * r * r * r).ceil() as usize
    })
}

/// How a re-plan (re-sweep) decided by the intent observer runs (`online.replan_mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ReplanMode {
    /// Each tick advances the re-sweep by at most `online.resweep_slice_steps` integrator trial
    /// steps; the new plan (solved from the deciding tick's state and time) takes effect in the tick
    /// that finishes it. Deterministic. Default.
    #[default]
    TimeSliced,
    /// The whole re-sweep inside the deciding tick (about 1.2 ms on the Panda: longer than a 1 kHz
    /// cycle); the plan takes effect in that tick.
    InTick,
    /// On a worker thread owned by the controller, handed over through a lock-free double buffer;
    /// the tick only looks whether it is done. The tick where it takes effect depends on the
    /// machine's timing (not reproducible): for real-time hosts (the C ABI), not for simulations
    /// that must repeat.
    Background,
}

/// The default `online.background_poll_period`, s: the background worker looks for a request every
/// half cycle of a 1 kHz loop, so the deciding tick makes no system call (docs/ONLINE.md §3.2).
pub(crate) const DEFAULT_BACKGROUND_POLL_PERIOD: f64 = 5e-4;

/// How the background worker learns of a re-sweep for `online.background_poll_period = period`
/// (s): 0 is [`hrc_planner::BackgroundWake::Notify`] (the deciding tick wakes it), else polling at
/// that period.
pub(crate) fn background_wake(period: f64) -> hrc_planner::BackgroundWake {
    if period > 0.0 {
        hrc_planner::BackgroundWake::Poll(std::time::Duration::from_secs_f64(period))
    } else {
        hrc_planner::BackgroundWake::Notify
    }
}
