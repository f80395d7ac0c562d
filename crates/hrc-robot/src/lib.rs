#![doc = include_str!("../README.md")]
#![deny(missing_docs)]

pub mod algorithms;
pub mod batch;
mod col3;
pub mod coriolis;
pub mod data;
pub mod dls;
pub mod energy;
pub mod error;
mod handover;
pub mod ik;
mod info;
pub mod model;
pub mod planar2;
mod planar2_detect;
pub mod planar_reference;
pub mod reduce;
mod redundancy;
pub mod report;
pub mod sample_models;
pub mod spatial;
pub mod urdf;
mod urdf_limits;
pub mod validate;

pub use algorithms::{
    aba, add_task_force, crba, forward_dynamics, forward_dynamics_with_force,
    forward_dynamics_with_force_and_jacobian, forward_kinematics, frame_jacobian, frame_jdot_qdot,
    frame_placement, frame_position, frame_position_jacobian_into, frame_task_jacobian, gravity,
    nonlinear_effects, rnea, DynamicsAndPosition,
};
pub use batch::{rnea_batch, rnea_batch_scalar, BatchStates};
pub use coriolis::coriolis_matrix;
pub use data::RobotData;
pub use energy::{kinetic_energy, mechanical_energy, potential_energy};
pub use error::{Result, RobotError};
pub use handover::{handover_poses, position_sigma_min, HandoverPoses, HANDOVER_REACH};
pub use ik::{ik_path, ik_position, IkPath, IkSettings, IkSolution, IkStatus};
pub use info::{robot_info, JointInfo, RobotInfo};
pub use model::{Frame, FrameId, Joint, JointKind, JointLimits, RobotModel, DEFAULT_GRAVITY};
pub use planar2::{ElbowBranch, Planar2, Planar2Params, Reach};
pub use planar2_detect::planar2_params_of;
pub use planar_reference::{planar_point, PlanarDamping, PlanarPoint};
pub use reduce::{LockedJoint, ReducedModel, Reduction};
pub use redundancy::{
    posture_cost, resolve_redundancy, KnotSeries, LimitKind, LimitViolation, RedundancyProblem,
    RedundancyResolver, RedundancyResult, RedundancySettings, RedundancyStats, RedundancyStatus,
    RedundancyStep, RedundancySummary, ResolverProblem, TaskPoint, TaskSamples, TaskStep,
    VelocityLimitPolicy,
};
pub use report::{dynamics_report, DynamicsReport};
pub use sample_models::load_robot;
pub use spatial::{Force, Inertia, Motion, Se3};
pub use urdf_limits::{UrdfOptions, ZeroLimits};
