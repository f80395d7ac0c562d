//! `hrc robot info`, `hrc dynamics` (with `--lock`, `--ee`) and `hrc init --robot`: the user's own
//! robot from a name or a URDF path (docs/ROBOTS.md).

use crate::term::{errln, outln};
use std::path::PathBuf;

use hrc_robot::{JointKind, LockedJoint, RobotModel};
use serde::Serialize;
use serde_json::json;

use crate::{Failure, Format, Ui};

/// `hrc robot …` subcommands.
#[derive(clap::Subcommand)]
pub(crate) enum RobotCommand {
    /// Print a robot's kinematic tree: joints (type, axis, limits), body masses, frames and the
    /// chain to the default end effector.
    #[command(
        after_help = "Example:\n  hrc robot info panda\n  hrc robot info arm.urdf --format json"
    )]
    Info {
        /// planar2, panda, ur5, or a path to a URDF file.
        robot: String,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
}

/// Runs a `hrc robot` subcommand.
pub(crate) fn run(cmd: RobotCommand) -> Result<(), Failure> {
    match cmd {
        RobotCommand::Info { robot, format } => info(&robot, format),
    }
}

/// One joint of `hrc robot info --format json`. Infinite limits are left out (no limit).
#[derive(Serialize)]
struct JointInfo {
    name: String,
    #[serde(rename = "type")]
    kind: &'static str,
    parent: Option<String>,
    axis: [f64; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    lower: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    upper: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    velocity: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    effort: Option<f64>,
    body_mass: f64,
    frames: Vec<String>,
    mimic: bool,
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

fn limit_text(lo: Option<f64>, hi: Option<f64>, unit: &str) -> String {
    match (lo, hi) {
        (Some(l), Some(h)) => format!("[{l}, {h}] {unit}"),
        _ => "unlimited".into(),
    }
}

fn info(robot: &str, format: Format) -> Result<(), Failure> {
    let model = hrc_robot::load_robot(robot).map_err(Failure::input)?;
    let joints = joint_infos(&model);
    let ee = model.ee_frame();
    let chain: Vec<String> = model
        .support(ee)
        .map_err(Failure::input)?
        .iter()
        .map(|&i| model.joints()[i].name.clone())
        .collect();
    let ee_name = model.frames()[ee.0].name.clone();
    let base: Vec<String> = model
        .frames()
        .iter()
        .filter(|f| f.body.is_none())
        .map(|f| f.name.clone())
        .collect();
    let g = model.gravity();
    if format == Format::Json {
        let v = json!({
            "name": model.name(), "dof": model.dof(), "total_mass": model.total_mass(),
            "gravity": [g.x, g.y, g.z], "joints": joints, "base_frames": base,
            "ee_frame": ee_name, "ee_chain": chain, "mimic_joints": model.mimic_joints(),
        });
        outln!("{v}");
        return Ok(());
    }
    outln!(
        "robot {} — {} DOF, total moving mass {:.4} kg, gravity [{}, {}, {}] m/s²",
        model.name(),
        model.dof(),
        model.total_mass(),
        g.x,
        g.y,
        g.z
    );
    outln!("base frames: {}", base.join(", "));
    let mut depth = vec![0usize; joints.len()];
    for (i, j) in model.joints().iter().enumerate() {
        depth[i] = j.parent.map_or(0, |p| depth[p] + 1);
    }
    for (i, j) in joints.iter().enumerate() {
        let unit = if j.kind == "prismatic" { "m" } else { "rad" };
        let vel = j
            .velocity
            .map_or("unlimited".into(), |v| format!("{v} {unit}/s"));
        let eff = j.effort.map_or("unlimited".into(), |v| {
            format!("{v} {}", if unit == "m" { "N" } else { "N·m" })
        });
        outln!(
            "{}- {} [{}] axis ({:.4}, {:.4}, {:.4}), position {}, velocity {vel}, effort {eff}{}",
            "  ".repeat(depth[i]),
            j.name,
            j.kind,
            j.axis[0],
            j.axis[1],
            j.axis[2],
            limit_text(j.lower, j.upper, unit),
            if j.mimic {
                ", <mimic> (not enforced)"
            } else {
                ""
            }
        );
        outln!(
            "{}  body {:.4} kg; frames: {}",
            "  ".repeat(depth[i]),
            j.body_mass,
            j.frames.join(", ")
        );
    }
    outln!("end effector {ee_name}: chain {}", chain.join(" → "));
    Ok(())
}

/// Parses `--lock NAME=VALUE,…`.
pub(crate) fn parse_locks(items: &[String]) -> Result<Vec<LockedJoint>, Failure> {
    items
        .iter()
        .filter(|s| !s.trim().is_empty())
        .map(|s| {
            let (name, value) = s.split_once('=').ok_or_else(|| {
                Failure::Input(format!("--lock `{s}`: expected NAME=VALUE (rad or m)"))
            })?;
            let value: f64 = value.trim().parse().map_err(|_| {
                Failure::Input(format!(
                    "--lock `{s}`: value `{value}` is not a number (rad or m)"
                ))
            })?;
            Ok(LockedJoint {
                name: name.trim().to_string(),
                value,
            })
        })
        .collect()
}

/// The model for `--lock`/`--ee`: the control chain to `ee` (default: the model's end effector),
/// the given joints locked, every joint off the chain locked at 0. Unchanged for a plain chain.
pub(crate) fn reduced_model(
    robot: &str,
    lock: &[String],
    ee: Option<&str>,
) -> Result<RobotModel, Failure> {
    let mut model = hrc_robot::load_robot(robot).map_err(Failure::input)?;
    if let Some(f) = ee {
        model = model.with_ee_frame(f).map_err(Failure::input)?;
    }
    let locks = parse_locks(lock)?;
    let ee = model.ee_frame();
    let on_path = model.support(ee).map_err(Failure::input)?.len();
    if locks.is_empty() && on_path == model.dof() {
        return Ok(model);
    }
    let r = model.control_chain(ee, &locks).map_err(Failure::input)?;
    if !r.locked.is_empty() {
        let l: Vec<String> = r
            .locked
            .iter()
            .map(|l| format!("{} = {}", l.name, l.value))
            .collect();
        errln!("locked joints: {}", l.join(", "));
    }
    Ok(r.model)
}

/// `hrc dynamics`: every term of `M q̈ + C q̇ + G = τ` at one state, with the joint names.
pub(crate) fn dynamics(
    robot: &str,
    q: Vec<f64>,
    qd: Option<Vec<f64>>,
    qdd: Option<Vec<f64>>,
    lock: &[String],
    ee: Option<&str>,
) -> Result<(), Failure> {
    let model = reduced_model(robot, lock, ee)?;
    let n = model.dof();
    let qd = qd.unwrap_or_else(|| vec![0.0; n]);
    let qdd = qdd.unwrap_or_else(|| vec![0.0; n]);
    let report = hrc_robot::dynamics_report(&model, &q, &qd, &qdd).map_err(Failure::input)?;
    outln!(
        "{}",
        serde_json::to_string(&report).map_err(Failure::runtime)?
    );
    Ok(())
}

/// `hrc init --robot ROBOT FILE`: a commented 3-D hand-over scenario for that robot.
pub(crate) fn init(ui: Ui, robot: &str, file: Option<PathBuf>, force: bool) -> Result<(), Failure> {
    let path = file.unwrap_or_else(|| PathBuf::from("scenario.toml"));
    if path.exists() && !force {
        return Err(Failure::Input(format!(
            "{}: exists; use --force to overwrite",
            path.display()
        )));
    }
    // A URDF path is written absolute so the scenario runs from any working directory.
    let spec = if robot.to_ascii_lowercase().ends_with(".urdf") {
        std::fs::canonicalize(robot)
            .map_err(|e| Failure::Input(format!("--robot {robot}: {e}")))?
            .display()
            .to_string()
    } else {
        robot.to_string()
    };
    let text = crate::robot_init::scenario_text(&spec).map_err(Failure::input)?;
    let (dir, name) = crate::init_target(&path);
    let mut staged = hrc_io::Staged::new(dir).map_err(Failure::runtime)?;
    staged
        .write(name, text.as_bytes())
        .map_err(Failure::runtime)?;
    staged.commit().map_err(Failure::runtime)?;
    ui.info(format!(
        "wrote {} (a 3-D hand-over for {robot}); run it with `hrc run {}`",
        path.display(),
        path.display()
    ));
    Ok(())
}
