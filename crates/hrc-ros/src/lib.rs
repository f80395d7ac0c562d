//! # hrc-ros
//!
//! ROS 2 output without a ROS install: the message types hrc publishes ([`msg`]), one
//! little-endian CDR encoder ([`CdrWriter`]), their `ros2msg` schema texts ([`schema`]) and a
//! rosbag2-compatible MCAP writer ([`BagWriter`]: profile `ros2`, encoding `cdr`, the
//! `offered_qos_profiles` channel metadata). [`write_run_bag`] turns the plain series of one run
//! (times, joint states, reference, human force, end-effector pose, link frames, plan) into the
//! bytes of `run.mcap`; writing it to disk is the caller's business (hrc writes through `hrc-io`).
//!
//! The bags open in Foxglove, `ros2 bag play` (rosbag2's MCAP storage plugin) and the Python
//! `rosbags` and `mcap` (+ `mcap-ros2-support`) readers; `scripts/ros_ci.sh` checks the last two.

mod bag;
mod cdr;
mod error;
pub mod msg;
mod run;
pub mod schema;

pub use bag::{qos_profile_yaml, BagWriter, Durability, Topic};
pub use cdr::{CdrWriter, CDR_LE_HEADER};
pub use error::RosError;
pub use run::{
    nanos, write_run_bag, JointSeries, PlanPathPoint, RunBag, TfEdge, TfSeries, RUN_TOPICS,
};
