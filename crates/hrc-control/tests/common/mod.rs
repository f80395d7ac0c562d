//! Helpers shared by the controller test files.

use hrc_robot::{load_robot, RobotModel};

/// The planar two-link arm, the controller tests' default model.
pub fn planar() -> RobotModel {
    load_robot("planar2").unwrap()
}
