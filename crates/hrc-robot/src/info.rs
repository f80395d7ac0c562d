//! [`robot_info`]: a robot's kinematic tree as data (`hrc robot info`, Python `Robot.info()`).

use crate::error::Result;
use crate::model::{JointKind, RobotModel};

/// One joint of a [`RobotInfo`]. Infinite limits are `None` (no limit) and left out of JSON.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct JointInfo {
    /// Joint name.
    pub name: String,
    /// `"revolute"`, `"continuous"` (a revolute joint without position limits) or `"prismatic"`.
    #[serde(rename = "type")]
    pub kind: &'static str,
    /// The parent joint's name, `None` for a joint on the fixed base.
    pub parent: Option<String>,
    /// Joint axis in the joint frame (unit vector).
    pub axis: [f64; 3],
    /// Lower position limit (rad or m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lower: Option<f64>,
    /// Upper position limit (rad or m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub upper: Option<f64>,
    /// Velocity limit (rad/s or m/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub velocity: Option<f64>,
    /// Effort limit (N·m or N).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub effort: Option<f64>,
    /// Mass of the body the joint moves, fixed children merged (kg).
    pub body_mass: f64,
    /// The frames (URDF links) on that body.
    pub frames: Vec<String>,
    /// True for a `<mimic>` joint (loaded as an independent joint; not enforced).
    pub mimic: bool,
}

/// A robot's kinematic tree: joints (type, axis, limits), body masses, frames and the chain to the
/// end effector. Serialises as `hrc robot info --format json` prints it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RobotInfo {
    /// Model name.
    pub name: String,
    /// Number of moving joints.
    pub dof: usize,
    /// Total moving mass (kg).
    pub total_mass: f64,
    /// Gravity in the base frame (m/s²).
    pub gravity: [f64; 3],
    /// Every moving joint, in joint order (parents before children).
    pub joints: Vec<JointInfo>,
    /// Frames fixed to the base.
    pub base_frames: Vec<String>,
    /// The end-effector frame.
    pub ee_frame: String,
    /// The joints on the root→end-effector path, root first.
    pub ee_chain: Vec<String>,
    /// The `<mimic>` joints.
    pub mimic_joints: Vec<String>,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

fn kind_name(model: &RobotModel, i: usize) -> &'static str {
    match model.joints()[i].kind {
        JointKind::Prismatic => "prismatic",
        JointKind::Revolute if model.lower_limits()[i].is_infinite() => "continuous",
        JointKind::Revolute => "revolute",
    }
}

fn joint_infos(model: &RobotModel) -> Vec<JointInfo> {
    let names = model.joint_names();
    model
        .joints()
        .iter()
        .enumerate()
        .map(|(i, j)| JointInfo {
            name: j.name.clone(),
            kind: kind_name(model, i),
            parent: j.parent.map(|p| names[p].clone()),
            axis: [j.axis.x, j.axis.y, j.axis.z],
            lower: finite(model.lower_limits()[i]),
            upper: finite(model.upper_limits()[i]),
            velocity: finite(model.velocity_limits()[i]),
            effort: finite(model.effort_limits()[i]),
            body_mass: j.inertia.mass,
            frames: model
                .frames()
                .iter()
                .filter(|f| f.body == Some(i))
                .map(|f| f.name.clone())
                .collect(),
            mimic: model.mimic_joints().contains(&j.name),
        })
        .collect()
}

/// The [`RobotInfo`] of `model`.
pub fn robot_info(model: &RobotModel) -> Result<RobotInfo> {
    let ee = model.ee_frame();
    let ee_chain = model
        .support(ee)?
        .iter()
        .map(|&i| model.joints()[i].name.clone())
        .collect();
    let g = model.gravity();
    Ok(RobotInfo {
        name: model.name().to_string(),
        dof: model.dof(),
        total_mass: model.total_mass(),
        gravity: [g.x, g.y, g.z],
        joints: joint_infos(model),
        base_frames: model
            .frames()
            .iter()
            .filter(|f| f.body.is_none())
            .map(|f| f.name.clone())
            .collect(),
        ee_frame: model.frame(ee)?.name.clone(),
        ee_chain,
        mimic_joints: model.mimic_joints().to_vec(),
    })
}
