//! Shared test helpers: the paper's interaction model (from the embedded scenario) and robot.
#![allow(dead_code)]

use hrc_control::{build_controller, ControllerSettings};
use hrc_model::{Boundary, InteractionModel};
use hrc_planner::{plan_interaction, AnyPlan, RiccatiSettings};
use hrc_robot::RobotModel;
use hrc_sim::{run_closed_loop, SimResult, SimSettings};

/// The paper's interaction model, from the embedded paper scenario (`hrc_scenario::Scenario::paper`).
pub fn paper_model() -> InteractionModel {
    hrc_scenario::Scenario::paper().model().clone()
}

/// The paper's start and goal with horizon `tf` (s).
pub fn paper_boundary(tf: f64) -> Boundary {
    Boundary {
        tf,
        ..hrc_scenario::Scenario::paper().boundary().clone()
    }
}

pub fn paper_plan(tf: f64) -> AnyPlan {
    let p = plan_interaction(
        &paper_model(),
        &paper_boundary(tf),
        &RiccatiSettings::default(),
    )
    .unwrap();
    assert!(p.status().is_ok());
    p
}

/// A shipped scenario (`scenarios/<file>`) and its plan.
pub fn shipped(file: &str) -> (hrc_scenario::Scenario, AnyPlan) {
    let path = format!("{}/../../scenarios/{file}", env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(&path).unwrap();
    let sc = hrc_scenario::Scenario::from_toml_str(&src, file).unwrap();
    let plan = sc.plan().unwrap();
    (sc, plan)
}

/// A plan that leaves the planar arm's 2 m reach for about 0.66 s (up to 2.23 m):
/// `scenarios/handover_change.toml` without its `task.origin = "goal"` line (the file before
/// 2026-12-24), whose human pulls toward the world origin.
pub fn out_of_reach_plan() -> AnyPlan {
    let path = format!(
        "{}/../../scenarios/handover_change.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let src = std::fs::read_to_string(&path).unwrap();
    let line = src
        .lines()
        .find(|l| l.starts_with("origin = \"goal\""))
        .expect("handover_change.toml sets origin = \"goal\"");
    let src = src.replace(line, "");
    let sc = hrc_scenario::Scenario::from_toml_str(&src, "handover_change.toml").unwrap();
    sc.plan().unwrap()
}

pub fn robot() -> RobotModel {
    hrc_robot::load_robot("planar2").unwrap()
}

/// The recommended configuration (docs/REPRODUCTION.md): the paper's law with ζ = 2 and gravity
/// feed-forward; k_rc, α, σ, the 20 nodes and θ̂(0) = 0 as in the paper.
pub fn recommended() -> ControllerSettings {
    ControllerSettings {
        zeta: 2.0,
        feedforward: hrc_control::Feedforward::Gravity,
        ..Default::default()
    }
}

pub fn run(plan: &AnyPlan, cs: &ControllerSettings, ss: &SimSettings) -> SimResult {
    let r = robot();
    let mut ctl = build_controller(cs, &r, 1.0 / ss.controller_rate_hz).unwrap();
    run_closed_loop(
        plan,
        &r,
        &hrc_sim::plant_model(&r, ss).unwrap(),
        ctl.as_mut(),
        ss,
    )
    .unwrap()
}
