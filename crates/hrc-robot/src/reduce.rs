//! Locked joints (Pinocchio's `buildReducedModel`) and the control chain to a tool frame.
//!
//! Locking joint `i` at value `q_i` turns it into a fixed joint: body `i` is merged into its parent
//! body with the transform `ᵖᵃʳᵉⁿᵗM_i(q_i)` (inertias combined by the parallel-axis theorem, see
//! [`crate::Inertia::add`]; a body locked to the base drops out of the dynamics), its frames move to
//! the parent body, and its child joints hang from the parent with their placements composed with
//! `ᵖᵃʳᵉⁿᵗM_i(q_i)`. The remaining joints keep their relative order, so the reduced model's joint
//! order equals Pinocchio's.

use crate::error::{Result, RobotError};
use crate::model::{Frame, FrameId, Joint, JointLimits, RobotModel};

/// A joint held at a fixed value (defined in [`crate::model`], which records the locks of a
/// reduced model, so that the model does not depend on this module).
use crate::model::LockedJoint;

/// A reduced model and the joints that were locked to build it.
#[derive(Debug, Clone)]
pub struct ReducedModel {
    /// The model with only the free joints.
    pub model: RobotModel,
    /// Every locked joint and its value, in the original joint order.
    pub locked: Vec<LockedJoint>,
}

/// What a door (the CLI's `--ee`/`--lock`, Python's `ee_frame`/`locked_joints`) asks of a
/// loaded model. The default asks nothing: the full model (every joint of a tree) is kept.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Reduction {
    /// The end-effector frame; given, the model is reduced to the control chain to it.
    pub ee_frame: Option<String>,
    /// Joints to lock at values; given (even empty), the model is reduced to the control chain of
    /// its end effector with these joints locked.
    pub locked_joints: Option<Vec<LockedJoint>>,
}

impl Reduction {
    /// True when nothing is asked: [`RobotModel::reduce`] keeps the full model.
    pub fn is_none(&self) -> bool {
        self.ee_frame.is_none() && self.locked_joints.is_none()
    }
}

impl RobotModel {
    /// The model a door hands out for `r`: unchanged (the full tree) when `r` asks nothing;
    /// otherwise the end effector set to `r.ee_frame` (default: the model's) and
    /// [`RobotModel::control_chain`] to it with `r.locked_joints`. A serial chain whose end
    /// effector is its last body, with no locks, comes back unchanged either way.
    pub fn reduce(self, r: &Reduction) -> Result<ReducedModel> {
        if r.is_none() {
            return Ok(ReducedModel {
                model: self,
                locked: Vec::new(),
            });
        }
        let model = match &r.ee_frame {
            Some(f) => self.with_ee_frame(f)?,
            None => self,
        };
        let locks = r.locked_joints.as_deref().unwrap_or(&[]);
        model.control_chain(model.ee_frame(), locks)
    }

    /// The model with `locks` turned into fixed joints (Pinocchio's `buildReducedModel`).
    ///
    /// Every name must be a moving joint of the model and every value finite and within the
    /// joint's position limits; at least one joint must stay free.
    pub fn lock_joints(&self, locks: &[LockedJoint]) -> Result<ReducedModel> {
        let n = self.dof();
        let mut value: Vec<Option<f64>> = vec![None; n];
        for l in locks {
            let i = self
                .joint_index(&l.name)
                .ok_or_else(|| RobotError::InvalidJoint {
                    joint: l.name.clone(),
                    reason: format!(
                        "cannot lock: no moving joint of that name (joints: {})",
                        self.joint_names().join(", ")
                    ),
                })?;
            let (lo, hi) = (self.lower[i], self.upper[i]);
            if !(l.value.is_finite() && l.value >= lo && l.value <= hi) {
                return Err(RobotError::InvalidJoint {
                    joint: l.name.clone(),
                    reason: format!(
                        "lock value {} is outside the joint limits [{lo}, {hi}]",
                        l.value
                    ),
                });
            }
            value[i] = Some(l.value);
        }
        if value.iter().all(|v| v.is_some()) {
            return Err(RobotError::InvalidJoint {
                joint: self.joints[n - 1].name.clone(),
                reason: "every moving joint is locked; at least one must stay free".into(),
            });
        }
        let mut joints: Vec<Joint> = self.joints.clone();
        let mut frames: Vec<Frame> = self.frames.clone();
        // Children have larger indices than parents: merge from the leaves up.
        for i in (0..n).rev() {
            let Some(qi) = value[i] else { continue };
            let x = self.cache[i].transform(qi);
            let parent = joints[i].parent;
            if let Some(p) = parent {
                let inert = joints[i].inertia.transformed(&x);
                joints[p].inertia = joints[p].inertia.add(&inert);
            }
            for f in frames.iter_mut().filter(|f| f.body == Some(i)) {
                f.body = parent;
                f.placement = x.compose(&f.placement);
            }
            for k in i + 1..n {
                if joints[k].parent == Some(i) {
                    joints[k].parent = parent;
                    joints[k].placement = x.compose(&joints[k].placement);
                }
            }
        }
        let mut new_index = vec![usize::MAX; n];
        let mut kept = Vec::new();
        let all_limits = self.joint_limits();
        let mut limits: Vec<JointLimits> = Vec::new();
        let mut locked = Vec::new();
        for (i, j) in joints.into_iter().enumerate() {
            if let Some(v) = value[i] {
                locked.push(LockedJoint {
                    name: j.name,
                    value: v,
                });
                continue;
            }
            new_index[i] = kept.len();
            limits.push(all_limits[i]);
            kept.push(j);
        }
        for j in &mut kept {
            j.parent = j.parent.map(|p| new_index[p]);
        }
        for f in &mut frames {
            f.body = f.body.map(|b| new_index[b]);
        }
        let mut model = RobotModel::from_parts(
            self.name.clone(),
            kept,
            frames,
            limits,
            self.gravity,
            self.ee_frame,
        )?
        .with_mimic(
            self.mimic
                .iter()
                .filter(|m| locked.iter().all(|l| &l.name != *m))
                .cloned()
                .collect(),
        );
        model.locked = self.locked.iter().chain(&locked).cloned().collect();
        Ok(ReducedModel { model, locked })
    }

    /// The control chain to `ee`: every moving joint off the root→`ee` path is locked at its
    /// `locks` value or else at its neutral value 0 (clamped into its limits); joints on the path
    /// stay free unless `locks` names them. The reduced model's end effector is `ee`.
    pub fn control_chain(&self, ee: FrameId, locks: &[LockedJoint]) -> Result<ReducedModel> {
        let path = self.support(ee)?;
        if path.is_empty() {
            return Err(RobotError::UnknownFrame {
                name: format!(
                    "{} (fixed to the base: no joint moves it)",
                    self.frames[ee.0].name
                ),
                count: self.frames.len(),
            });
        }
        let mut all: Vec<LockedJoint> = locks.to_vec();
        for (i, j) in self.joints.iter().enumerate() {
            if path.contains(&i) || locks.iter().any(|l| l.name == j.name) {
                continue;
            }
            all.push(LockedJoint {
                name: j.name.clone(),
                value: 0.0_f64.clamp(self.lower[i], self.upper[i]),
            });
        }
        let mut r = if all.is_empty() {
            ReducedModel {
                model: self.clone(),
                locked: Vec::new(),
            }
        } else {
            self.lock_joints(&all)?
        };
        r.model.ee_frame = ee;
        Ok(r)
    }
}
