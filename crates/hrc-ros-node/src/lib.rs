//! # hrc-ros-node
//!
//! `hrc ros2 SCENARIO`: a ROS 2 node without a ROS install (pure Rust DDS through `ros2-client`).
//! It subscribes to `sensor_msgs/msg/JointState` and a `geometry_msgs/msg/WrenchStamped` (the
//! measured human force), runs the scenario's online controller — the same
//! [`hrc_rt::OnlineController`] that the C ABI's `hrc_online_step` and Python's
//! `hrc.OnlineController` step, built from `hrc::resolve(..)?.online_config()` — and publishes the
//! torque as `std_msgs/msg/Float64MultiArray` for ros2_control's `JointGroupEffortController`, with
//! the joint reference and a status text as telemetry (docs/ROS2.md, "The node").

mod error;
pub mod msg;
mod node;
mod settings;
mod ticker;

pub use error::NodeError;
pub use node::{run_node, NodeReport, StopReason};
pub use settings::{NodeSettings, QosPreset, TimeSource, Trigger};
pub use ticker::{JointMap, TickOutcome, Ticker};
