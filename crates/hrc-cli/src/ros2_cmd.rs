//! `hrc ros2 SCENARIO`: the ROS 2 node (`hrc_ros_node::run_node`); this module only turns flags into
//! [`hrc_ros_node::NodeSettings`] (docs/ROS2.md, "The node").

use std::net::IpAddr;
use std::path::PathBuf;
use std::time::Duration;

use hrc_ros_node::{NodeSettings, QosPreset, TimeSource, Trigger};

use crate::term::errln;
use crate::{Failure, Ui};

/// Arguments of `hrc ros2`.
#[derive(clap::Args)]
#[command(after_help = "Examples:
  hrc ros2 scenarios/panda_handover_change.toml
  hrc ros2 scenarios/panda_handover_change.toml --wrench-topic /ft_sensor/wrench --rate 1000
  hrc ros2 scenarios/handover_change.toml --input-qos reliable --max-commands 500 --only-network 127.0.0.1

Subscribes to sensor_msgs/msg/JointState (--joint-states-topic) and geometry_msgs/msg/WrenchStamped
(--wrench-topic; the force in the robot's base axes, N), runs the scenario's online controller on
each joint state (or at --rate) with t = t0 + (header.stamp - first header.stamp), and publishes
std_msgs/msg/Float64MultiArray torques (N·m) on --command-topic (JointGroupEffortController), the
joint reference as a JointState on --reference-topic and a status text on --status-topic.
Stops after --max-commands or --duration (otherwise runs until interrupted).
Exit codes: 0 success, 1 runtime failure (DDS, controller diverged), 2 bad input.")]
pub struct Ros2Args {
    /// Scenario file (TOML) with an online configuration (as `hrc run --online` takes).
    scenario: PathBuf,
    /// Node name.
    #[arg(long, default_value = "hrc")]
    node_name: String,
    /// Node namespace (absolute); relative topic names resolve in it.
    #[arg(long, default_value = "/")]
    namespace: String,
    /// DDS domain id (ROS_DOMAIN_ID), 0..=232.
    #[arg(long, default_value_t = 0)]
    domain_id: u16,
    /// Joint states in (sensor_msgs/msg/JointState).
    #[arg(long, default_value = "/joint_states")]
    joint_states_topic: String,
    /// Measured human wrench in (geometry_msgs/msg/WrenchStamped, force in base axes).
    #[arg(long, default_value = "/hrc/human_wrench_measured")]
    wrench_topic: String,
    /// Effort commands out (std_msgs/msg/Float64MultiArray).
    #[arg(long, default_value = "/effort_controller/commands")]
    command_topic: String,
    /// Joint reference q_d, dq_d and the raw torque out (sensor_msgs/msg/JointState).
    #[arg(long, default_value = "/hrc/reference")]
    reference_topic: String,
    /// Status text out (std_msgs/msg/String).
    #[arg(long, default_value = "/hrc/status")]
    status_topic: String,
    /// QoS of the two inputs: sensor_data (best effort, keep last 5) or reliable (keep last 10).
    #[arg(long, value_enum, default_value_t = QosArg::SensorData)]
    input_qos: QosArg,
    /// QoS of the outputs.
    #[arg(long, value_enum, default_value_t = QosArg::Reliable)]
    output_qos: QosArg,
    /// Compute at this rate (Hz) on the newest joint state, instead of on every joint state.
    #[arg(long)]
    rate: Option<f64>,
    /// The controller's time: the joint states' header stamps, or the node's clock at receipt.
    #[arg(long, value_enum, default_value_t = TimeArg::Stamp)]
    time_source: TimeArg,
    /// The controller's joints by name in the order of the command (default: the scenario robot's).
    #[arg(long, value_delimiter = ',')]
    joints: Vec<String>,
    /// Stop after this many effort commands.
    #[arg(long)]
    max_commands: Option<u64>,
    /// Stop after this many seconds.
    #[arg(long)]
    duration: Option<f64>,
    /// Use only this local address for DDS (repeatable), e.g. 127.0.0.1 for loopback only.
    #[arg(long = "only-network")]
    only_networks: Vec<IpAddr>,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum QosArg {
    /// Best effort, volatile, keep last 5 (ROS 2's sensor-data profile).
    #[value(name = "sensor_data", alias = "sensor-data")]
    SensorData,
    /// Reliable, volatile, keep last 10.
    Reliable,
}

impl QosArg {
    fn preset(self) -> QosPreset {
        match self {
            Self::SensorData => QosPreset::SensorData,
            Self::Reliable => QosPreset::Reliable,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum TimeArg {
    /// header.stamp of each joint state.
    Stamp,
    /// The node's monotonic clock when the joint state is taken.
    Receipt,
}

fn settings(a: &Ros2Args) -> Result<NodeSettings, Failure> {
    let duration = match a.duration {
        None => None,
        Some(s) if s.is_finite() && s > 0.0 && s <= 1e9 => Some(Duration::from_secs_f64(s)),
        Some(s) => {
            return Err(Failure::input(format!(
                "--duration {s}: expected a number of seconds in (0, 1e9]"
            )))
        }
    };
    let s = NodeSettings {
        node_name: a.node_name.clone(),
        namespace: a.namespace.clone(),
        domain_id: a.domain_id,
        joint_states_topic: a.joint_states_topic.clone(),
        wrench_topic: a.wrench_topic.clone(),
        command_topic: a.command_topic.clone(),
        reference_topic: a.reference_topic.clone(),
        status_topic: a.status_topic.clone(),
        input_qos: a.input_qos.preset(),
        output_qos: a.output_qos.preset(),
        trigger: a.rate.map_or(Trigger::EachMessage, Trigger::Rate),
        time_source: match a.time_source {
            TimeArg::Stamp => TimeSource::Stamp,
            TimeArg::Receipt => TimeSource::Receipt,
        },
        joints: a.joints.clone(),
        max_commands: a.max_commands,
        duration,
        only_networks: a.only_networks.clone(),
    };
    s.validate().map_err(flag_error)?;
    Ok(s)
}

/// A node error with the flag's spelling for a setting.
fn flag_error(e: hrc_ros_node::NodeError) -> Failure {
    match e {
        hrc_ros_node::NodeError::Setting {
            key,
            value,
            expected,
        } => Failure::input(format!(
            "--{} {value}: expected {expected}",
            key.replace(' ', "-")
        )),
        e if e.is_input() => Failure::input(e),
        e => Failure::runtime(e),
    }
}

/// Runs the node until a limit of the flags is reached.
pub fn run(ui: Ui, a: Ros2Args) -> Result<(), Failure> {
    let s = settings(&a)?;
    let sc = hrc::load(Some(&a.scenario))?;
    let mut log = |line: &str| {
        if !ui.quiet {
            errln!("hrc ros2: {line}");
        }
    };
    let report = hrc_ros_node::run_node(&sc, &s, &mut log).map_err(flag_error)?;
    ui.log(
        1,
        format!(
            "{} commands, {} joint states skipped, {} wrenches",
            report.commands, report.skipped, report.wrenches
        ),
    );
    Ok(())
}
