#![doc = include_str!("../README.md")]
#![deny(missing_docs)]

mod algorithms;
mod batch;
mod col3;
mod coriolis;
mod data;
mod dls;
mod energy;
mod error;
mod handover;
mod ik;
mod info;
mod load;
mod model;
mod planar2;
mod planar2_detect;
mod planar_reference;
mod reduce;
mod redundancy;
mod report;
pub mod sample_models;
mod spatial;
mod task_inertia;
mod trig;
mod urdf;
mod urdf_limits;
mod validate;

pub use algorithms::{
    aba, add_task_force, crba, forward_dynamics, forward_dynamics_with_force,
    forward_dynamics_with_force_and_jacobian, forward_kinematics, frame_jacobian, frame_jdot_qdot,
    frame_placement, frame_position, frame_position_jacobian_into, frame_task_jacobian, gravity,
    nonlinear_effects, rnea, DynamicsAndPosition,
};
pub use batch::{rnea_batch, rnea_batch_scalar, BatchStates};
pub use coriolis::coriolis_matrix;
pub use data::RobotData;
pub use dls::{damping2, min_singular_value2};
pub use energy::{kinetic_energy, mechanical_energy, potential_energy};
pub use error::{Result, RobotError};
pub use handover::{handover_poses, position_sigma_min, HandoverPoses, HANDOVER_REACH};
pub use ik::{ik_path, ik_position, IkPath, IkSettings, IkSolution, IkStatus};
pub use info::{robot_info, JointInfo, RobotInfo};
pub use load::load_robot;
pub use model::{
    Frame, FrameId, Joint, JointKind, JointLimits, LockedJoint, RobotModel, DEFAULT_GRAVITY,
};
pub use planar2::{planar2_model, ElbowBranch, Planar2, Planar2Params, Reach};
pub use planar2_detect::planar2_params_of;
pub use planar_reference::{planar_point, PlanarDamping, PlanarPoint};
pub use reduce::{ReducedModel, Reduction};
pub use redundancy::{
    posture_cost, resolve_redundancy, KnotSeries, LimitKind, LimitViolation, RedundancyProblem,
    RedundancyResolver, RedundancyResult, RedundancySettings, RedundancyStats, RedundancyStatus,
    RedundancyStep, RedundancySummary, ResolverProblem, TaskReferencePoint, TaskReferenceSamples,
    TaskReferenceStep, VelocityLimitPolicy,
};
pub use report::{dynamics_report, DynamicsReport};
pub use spatial::{skew, Force, Inertia, InertiaO, Motion, Se3};
pub use task_inertia::InverseTaskInertia;
pub use urdf::{MAX_URDF_BYTES, MAX_URDF_DOF, MAX_XML_DEPTH};
pub use urdf_limits::{UrdfOptions, ZeroLimits};
pub use validate::TRIANGLE_TOL;
