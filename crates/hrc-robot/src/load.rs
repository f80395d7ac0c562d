//! [`load_robot`]: a built-in robot by name or a URDF file by path.

use crate::error::{Result, RobotError};
use crate::model::RobotModel;
use crate::planar2::Planar2Params;
use crate::sample_models::{panda, planar2, ur5, BUILTIN_ROBOTS};

/// Loads `"planar2"` (default parameters), `"panda"`, `"ur5"`, or a path to a `.urdf` file.
/// Anything else gives [`RobotError::UnknownRobot`] listing the valid names.
pub fn load_robot(spec: &str) -> Result<RobotModel> {
    match spec.trim() {
        "planar2" => planar2(Planar2Params::default()),
        "panda" => panda(),
        "ur5" => ur5(),
        s if s.to_ascii_lowercase().ends_with(".urdf") => RobotModel::from_urdf_file(s),
        s => Err(RobotError::UnknownRobot {
            name: s.to_string(),
            valid: BUILTIN_ROBOTS.join(", "),
        }),
    }
}
