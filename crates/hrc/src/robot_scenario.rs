//! [`robot_scenario`]: the scenario that `hrc init --robot ROBOT FILE` writes — a 3-D hand-over
//! from a neutral, well-conditioned pose to a reachable goal 0.3 m away, with the Panda scenario's
//! impedance, human and controller values (docs/ROBOTS.md, "A scenario for your robot").

use hrc_robot::{HandoverPoses, LockedJoint, HANDOVER_REACH};

use crate::error::{Error, Result};

/// A hand-over scenario for one robot: the poses it was built from and its TOML text.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RobotScenario {
    /// The robot as the scenario names it (`[robot] model`): a built-in name, or the URDF path made
    /// absolute so that the scenario runs from any working directory.
    pub robot: String,
    /// The end-effector frame (`[robot] ee_frame`).
    pub ee_frame: String,
    /// The joints of the control chain to `ee_frame`, in the order of `q0`.
    pub joint_names: Vec<String>,
    /// The joints off that chain, held at neutral (`[robot] locked_joints`).
    pub locked_joints: Vec<LockedJoint>,
    /// Start pose, start and goal positions, conditioning, gain scaling.
    pub poses: HandoverPoses,
    /// The scenario file's text.
    pub toml: String,
}

fn list(v: &[f64]) -> String {
    let s: Vec<String> = v.iter().map(|x| format!("{x:.6}")).collect();
    format!("[{}]", s.join(", "))
}

/// The hand-over scenario for `robot`: `"planar2"`, `"panda"`, `"ur5"`, or a URDF path (made
/// absolute). A tree is reduced to the control chain of its default end effector, the other
/// joints locked at neutral. Errors: an unknown name or an unreadable URDF ([`Error::Robot`], or
/// [`Error::InvalidOption`] naming `robot` for a path that does not resolve), or no reachable goal.
pub fn robot_scenario(robot: &str) -> Result<RobotScenario> {
    let spec = if robot.to_ascii_lowercase().ends_with(".urdf") {
        std::fs::canonicalize(robot)
            .map_err(|e| Error::InvalidOption {
                option: "robot".into(),
                expected: "a readable URDF file".into(),
                found: format!("{robot}: {e}"),
            })?
            .display()
            .to_string()
    } else {
        robot.to_string()
    };
    let full = hrc_robot::load_robot(&spec)?;
    let chain = full.control_chain(full.ee_frame(), &[])?;
    let model = chain.model;
    let poses = hrc_robot::handover_poses(&model)?;
    let ee_frame = model.frame(model.ee_frame())?.name.clone();
    let text = scenario_text(&spec, &model, &ee_frame, &chain.locked, &poses);
    Ok(RobotScenario {
        robot: spec,
        ee_frame,
        joint_names: model.joint_names(),
        locked_joints: chain.locked,
        poses,
        toml: text,
    })
}

/// The `locked_joints` line of the `[robot]` section.
fn locked_line(locked: &[LockedJoint]) -> String {
    let locked: Vec<String> = locked
        .iter()
        .map(|l| format!("{} = {}", l.name, l.value))
        .collect();
    if locked.is_empty() {
        "# locked_joints = { }           # none: every moving joint is on the chain to ee_frame"
            .into()
    } else {
        format!(
            "locked_joints = {{ {} }}   # off the chain to ee_frame: held at neutral (rad or m)",
            locked.join(", ")
        )
    }
}

fn scenario_text(
    spec: &str,
    model: &hrc_robot::RobotModel,
    ee_name: &str,
    locked: &[LockedJoint],
    poses: &HandoverPoses,
) -> String {
    let n = model.dof();
    let locked_line = locked_line(locked);
    let name = model
        .name()
        .replace(|c: char| !c.is_ascii_alphanumeric(), "_");
    let zeros = list(&vec![0.0; n]);
    format!(
        r#"# A 3-D hand-over for the robot `{robot}`, written by `hrc init --robot`.
# The robot base frame is the world frame (z up, gravity -z); positions are those of the
# `{ee_name}` frame, in m. Units: SI (m, s, kg, N). Impedance, human and controller values are the
# Panda scenario's (scenarios/panda_handover.toml, docs/PANDA.md §2). Reference: docs/SCENARIO.md,
# docs/ROBOTS.md.
name = "{name}_handover"

[task]
dim = 3                          # 3-D position task, n_e = 3
t0 = 0.0
tf = 4.0                         # s: a calm hand-over reach
x0 = {x0}  # m: the end effector at the start pose q0 (sigma_min(J) = {s0:.3} m/rad)
xf = {xf}  # m: a reachable goal {reach} m away (IK from q0 converges)
origin = "goal"                  # task frame at the hand-over point: f_h(tf) = 0 is pinned

# Robot admittance M_imp x'' + B_imp x' + K_imp x = f_h, isotropic.
[impedance]
M = {{ diag = [5.0, 5.0, 5.0] }}   # kg, positive definite
B = {{ diag = [40.0, 40.0, 40.0] }} # N s/m: M/B = 0.125 s
K = 0.0                          # N/m: pure admittance (the human alone drives the motion)

# Human model K_d f_h' + K_p f_h = k_e x_d (eq. 4), x_d = x - goal in the task frame.
[human]
Kd = 0.2                         # s: force build-up time constant K_d/K_p = 0.2 s
Kp = 1.0                         # dimensionless
ke = -20.0                       # N/m: pulls toward the goal

# Cost E = 1/2 int (X'QX + u'Ru) dt, X = [x - goal, v, f_h]: velocity and force effort only.
[cost]
Q = {{ diag = [0.0, 0.0, 0.0, 10.0, 10.0, 10.0, 0.01, 0.01, 0.01] }}
R = {{ diag = [1.0, 1.0, 1.0] }}

[planner]
method = "forward"
rtol = 1e-10
atol = 1e-12

# The robot: {n} joints on the chain to {ee_name} ({joints}).
[robot]
model = "{robot}"
ee_frame = "{ee_name}"
{locked_line}

# Closed loop: the robot starts at rest in q0 (a neutral, well-conditioned pose), which is also the
# IK warm start and the null-space rest posture (rad or m).
[sim]
start_on_reference = true        # start on q_d(0) (IK of x0 near q0): the task starts at rest
q0 = {q0}
qd0 = {zeros}

# The reference stage: the null-space rest posture is q0; q_d resolved at 250 Hz and
# quintic-interpolated to 1 kHz (docs/PANDA.md §1).
[reference]
q_rest = {q0}
redundancy_rate_hz = 250.0

# The neuro-adaptive PID with gravity feed-forward, the Panda scenario's gains; joint_scale is
# diag(M(q0)) normalised to 1 at the heaviest joint. Torque limits default to the URDF effort limits
# (saturation is reported in the summary).
[controller]
kind = "neuro_pid"
zeta = 4.0
k_rc = 50.0
alpha = 1.0
feedforward = "gravity"
joint_scale = {scale}
"#,
        robot = spec,
        x0 = list(&poses.x0),
        xf = list(&poses.xf),
        s0 = poses.sigma_min_q0,
        reach = HANDOVER_REACH,
        joints = model.joint_names().join(", "),
        q0 = list(&poses.q0),
        scale = list(&poses.joint_scale),
    )
}
