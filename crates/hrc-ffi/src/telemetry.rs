//! What the online handle keeps of its ticks for `hrc_online_state` (its own module, below both
//! the handle in `online` and the C call in `online_state`).

use hrc_rt::{ControlTick, StepError};

/// What the handle keeps of its ticks (copied by `hrc_online_step`, no allocation).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Telemetry {
    /// The last successful tick and its time.
    pub(crate) last: Option<(f64, ControlTick<3>)>,
    /// Successful ticks since creation or reset.
    pub(crate) ticks: u64,
    /// True once a tick got past the input checks (the controller's state has changed).
    started: bool,
}

impl Telemetry {
    /// Keeps the outcome of the tick at `t`. A rejected input (length, non-finite) changed nothing
    /// and is not counted.
    pub(crate) fn record(&mut self, t: f64, r: &Result<ControlTick<3>, StepError>) {
        match r {
            Ok(tick) => {
                self.last = Some((t, *tick));
                self.ticks += 1;
                self.started = true;
            }
            Err(StepError::Unreachable { .. } | StepError::NonFiniteTorque) => self.started = true,
            Err(StepError::Length { .. } | StepError::NonFinite { .. }) => {}
        }
    }

    /// True once the controller has ticked (its state is no longer the initial one).
    pub(crate) fn started(&self) -> bool {
        self.started
    }
}
