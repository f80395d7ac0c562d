//! The scenario's `[robot]` section ([`RobotSettings`]) and the one place a robot model is built
//! from it: the controller's model (the simulator's plant is built from that model, with its own
//! mismatch, in `hrc-sim`).

use hrc_robot::{load_robot, sample_models, Planar2Params, RobotModel};
use serde::{Deserialize, Serialize};

use crate::error::{bad_debug as bad, ControlError};

static BUILDS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// How many robot models this process has built from settings ([`RobotSettings::build`]); a test
/// checks that a run builds its robot once.
pub fn build_count() -> usize {
    BUILDS.load(std::sync::atomic::Ordering::Relaxed)
}

/// The scenario's `[robot]` section: which arm, and the planar arm's parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct RobotSettings {
    /// `"planar2"` (the paper's arm, default), `"panda"`, `"ur5"`, or a path to a URDF file.
    pub model: String,
    /// Planar arm: mass of link 1, kg (default 5).
    pub m1: Option<f64>,
    /// Planar arm: mass of link 2, kg (default 5).
    pub m2: Option<f64>,
    /// Planar arm: length of link 1, m (default 1).
    pub l1: Option<f64>,
    /// Planar arm: length of link 2, m (default 1).
    pub l2: Option<f64>,
    /// Planar arm: joint-1-to-COM distance of link 1, m (default `l1/2`).
    pub lc1: Option<f64>,
    /// Planar arm: joint-2-to-COM distance of link 2, m (default `l2/2`).
    pub lc2: Option<f64>,
    /// Planar arm: inertia of link 1 about its COM, kg·m² (default `1/12`, the paper's `L/12`).
    pub i1: Option<f64>,
    /// Planar arm: inertia of link 2 about its COM, kg·m² (default `1/12`).
    pub i2: Option<f64>,
    /// Planar arm: gravity along −y, m/s² (default 9.81).
    pub gravity: Option<f64>,
    /// End-effector frame name (default: the model's; `tip` for planar2). Planning and control
    /// use the joints on the root→`ee_frame` path; every other moving joint is locked.
    pub ee_frame: Option<String>,
    /// Joints held fixed at a value (rad or m), Pinocchio's `buildReducedModel`:
    /// `locked_joints = { panda_finger_joint1 = 0.04, panda_finger_joint2 = 0.04 }`. Moving joints
    /// off the control chain that are not listed here are locked at their neutral value 0.
    pub locked_joints: Option<std::collections::BTreeMap<String, f64>>,
}

impl Default for RobotSettings {
    fn default() -> Self {
        Self {
            model: "planar2".into(),
            m1: None,
            m2: None,
            l1: None,
            l2: None,
            lc1: None,
            lc2: None,
            i1: None,
            i2: None,
            gravity: None,
            ee_frame: None,
            locked_joints: None,
        }
    }
}

impl RobotSettings {
    /// Builds the robot model (the controller's model; `hrc_sim::plant_model` adds
    /// `sim.payload_kg` and `sim.link_mass_scale` for the plant). Loads the URDF: a run builds its
    /// robot once, in its resolved configuration ([`build_count`] counts the builds).
    pub fn build(&self) -> Result<RobotModel, ControlError> {
        BUILDS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let planar_keys = [
            self.m1,
            self.m2,
            self.l1,
            self.l2,
            self.lc1,
            self.lc2,
            self.i1,
            self.i2,
            self.gravity,
        ];
        let model = if self.model.trim() == "planar2" {
            let d = Planar2Params::default();
            let l1 = self.l1.unwrap_or(d.l1);
            let l2 = self.l2.unwrap_or(d.l2);
            let p = Planar2Params {
                m1: self.m1.unwrap_or(d.m1),
                m2: self.m2.unwrap_or(d.m2),
                l1,
                l2,
                lc1: self.lc1.unwrap_or(l1 / 2.0),
                lc2: self.lc2.unwrap_or(l2 / 2.0),
                i1: self.i1.unwrap_or(d.i1),
                i2: self.i2.unwrap_or(d.i2),
                gravity: self.gravity.unwrap_or(d.gravity),
            };
            sample_models::planar2(p)?
        } else {
            if planar_keys.iter().any(|k| k.is_some()) {
                return Err(bad(
                    "robot.m1",
                    &self.model,
                    "the planar-arm parameters (m1, m2, l1, l2, lc1, lc2, i1, i2, gravity) only with model = \"planar2\"",
                ));
            }
            load_robot(&self.model)?
        };
        self.reduce(model)
    }

    /// The robot of these settings on a model the caller built (e.g. from URDF text instead of
    /// `model`'s path): the planar-arm keys are refused, then `ee_frame` and `locked_joints` are
    /// applied and the model is reduced to the control chain, as [`RobotSettings::build`] does.
    /// `self.model` is not read.
    pub fn build_with(&self, model: RobotModel) -> Result<RobotModel, ControlError> {
        BUILDS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        if let Some(k) = self.planar_key() {
            return Err(bad(
                k,
                "set with a URDF robot",
                "the planar-arm parameters (m1, m2, l1, l2, lc1, lc2, i1, i2, gravity) only with model = \"planar2\"",
            ));
        }
        self.reduce(model)
    }

    /// The first planar-arm key that is set (`robot.m1`, …).
    fn planar_key(&self) -> Option<&'static str> {
        [
            ("robot.m1", self.m1),
            ("robot.m2", self.m2),
            ("robot.l1", self.l1),
            ("robot.l2", self.l2),
            ("robot.lc1", self.lc1),
            ("robot.lc2", self.lc2),
            ("robot.i1", self.i1),
            ("robot.i2", self.i2),
            ("robot.gravity", self.gravity),
        ]
        .into_iter()
        .find(|(_, v)| v.is_some())
        .map(|(k, _)| k)
    }

    /// `ee_frame`, then `locked_joints` and the reduction to the root→`ee_frame` chain.
    fn reduce(&self, mut model: RobotModel) -> Result<RobotModel, ControlError> {
        if let Some(f) = &self.ee_frame {
            model = model.with_ee_frame(f)?;
        }
        let locks: Vec<hrc_robot::LockedJoint> = self
            .locked_joints
            .iter()
            .flatten()
            .map(|(name, &value)| hrc_robot::LockedJoint {
                name: name.clone(),
                value,
            })
            .collect();
        let ee = model.ee_frame();
        if !locks.is_empty() || !model.is_chain() || model.support(ee)?.len() < model.dof() {
            model = model
                .control_chain(ee, &locks)
                .map_err(|e| bad("robot.locked_joints", &locks, e.to_string()))?
                .model;
        }
        Ok(model)
    }
}
