//! Settings a host changes after creation, before its loop (issue #26, the C ABI's
//! `hrc_online_set_sensor` and `hrc_online_set_robot_compensates_gravity`): the sensor conventions
//! `[online.sensor]` and `[controller] robot_compensates_gravity`. Both allocate (call them at
//! setup, not in the real-time loop); the new values go into the controller's configuration, so a
//! later [`super::OnlineController::reset`] keeps them.

use super::{robot_gravity::RobotGravity, OnlineController, OnlineCore};
use crate::error::OnlineError;
use crate::sensor::{SensorChain, SensorSettings};
use crate::system::TaskSystem;

impl<const NX: usize, const NE: usize, S: TaskSystem<NX, NE>> OnlineCore<NX, NE, S> {
    /// Replaces `[online.sensor]` with `s` (validated as the TOML keys; the error names the field,
    /// `online.sensor.tool_mass_kg`, …). `s.cutoff_hz` becomes the one force filter: the old name
    /// `online.filter_hz` is cleared. The chain starts anew (the tare collects its samples again,
    /// the filter restarts) and the intent observer's position filter takes the new cut-off: meant
    /// for the time before the first tick. On error nothing changes.
    pub fn set_sensor(&mut self, s: &SensorSettings) -> Result<(), OnlineError> {
        let mut online = self.cfg.online.clone();
        online.sensor = s.clone();
        online.filter_hz = 0.0;
        online.validate()?;
        let cutoff = online.force_cutoff_hz();
        self.sensor = SensorChain::new(s, &self.cfg.robot_model, cutoff, self.dt)?;
        self.observer.a_filt = if cutoff > 0.0 {
            1.0 - (-std::f64::consts::TAU * cutoff * self.dt).exp()
        } else {
            1.0
        };
        self.cfg.online = online;
        Ok(())
    }

    /// Sets `[controller] robot_compensates_gravity`: with `true` the output torque excludes
    /// `G(q)` (docs/SENSORS.md). Takes effect at the next tick.
    pub fn set_robot_compensates_gravity(&mut self, on: bool) {
        self.cfg.controller.robot_compensates_gravity = on;
        self.robot_gravity = RobotGravity::of(&self.cfg.controller, &self.cfg.robot_model);
    }
}

impl OnlineController {
    /// The sensor settings in effect: `[online.sensor]`, with `cutoff_hz` the force filter's
    /// cut-off (`online.sensor.cutoff_hz`, or the old `online.filter_hz` when that is 0).
    pub fn sensor_settings(&self) -> SensorSettings {
        let online = &self.config().online;
        SensorSettings {
            cutoff_hz: online.force_cutoff_hz(),
            ..online.sensor.clone()
        }
    }

    /// Replaces the sensor settings (see [`OnlineCore::set_sensor`]).
    pub fn set_sensor(&mut self, s: &SensorSettings) -> Result<(), OnlineError> {
        match self {
            Self::Planar(c) => c.set_sensor(s),
            Self::Spatial(c) => c.set_sensor(s),
        }
    }

    /// Sets `[controller] robot_compensates_gravity` (see
    /// [`OnlineCore::set_robot_compensates_gravity`]).
    pub fn set_robot_compensates_gravity(&mut self, on: bool) {
        match self {
            Self::Planar(c) => c.set_robot_compensates_gravity(on),
            Self::Spatial(c) => c.set_robot_compensates_gravity(on),
        }
    }
}
