//! Built-in robots: the paper's planar 2-link arm and vendored Franka Panda and UR5 URDFs
//! (embedded with `include_str!`, so they load from any working directory; see `models/README.md`
//! for their origin and licences).

use std::sync::OnceLock;

use crate::error::Result;
use crate::model::RobotModel;
use crate::planar2::Planar2Params;

/// Vendored Panda URDF text (7 DOF, fingers removed; example-robot-data 6.0.0, Apache-2.0).
pub const PANDA_URDF: &str = include_str!("../models/panda.urdf");
/// Vendored UR5 URDF text (6 DOF; example-robot-data 6.0.0 `ur5_robot.urdf`, BSD).
pub const UR5_URDF: &str = include_str!("../models/ur5.urdf");

/// Names accepted by [`crate::load_robot`] besides `.urdf` paths.
pub const BUILTIN_ROBOTS: [&str; 3] = ["planar2", "panda", "ur5"];

/// The paper's planar 2-link arm as a general model (end effector: frame `tip`).
pub fn planar2(params: Planar2Params) -> Result<RobotModel> {
    crate::planar2::planar2_model(&params)
}

/// Parses a vendored URDF once per process and hands out clones (parsing the Panda's XML costs
/// about 1 ms, cloning the model a few microseconds).
fn cached(cell: &'static OnceLock<Result<RobotModel>>, urdf: &str) -> Result<RobotModel> {
    cell.get_or_init(|| RobotModel::from_urdf_str(urdf)).clone()
}

/// Franka Emika Panda, 7 DOF, gravity `(0, 0, −9.81)`, end effector `panda_hand_tcp`.
pub fn panda() -> Result<RobotModel> {
    static CELL: OnceLock<Result<RobotModel>> = OnceLock::new();
    cached(&CELL, PANDA_URDF)
}

/// Universal Robots UR5, 6 DOF, gravity `(0, 0, −9.81)`, end effector `tool0`.
pub fn ur5() -> Result<RobotModel> {
    static CELL: OnceLock<Result<RobotModel>> = OnceLock::new();
    cached(&CELL, UR5_URDF)
}
