//! Shared test helpers: the paper's interaction model and robot (copied from hrc-planner's tests).
#![allow(dead_code)]

use hrc_control::{build_controller, ControllerSettings};
use hrc_model::{Boundary, Cost, Human, Impedance, InteractionModel, MatrixSchedule};
use hrc_planner::{plan_interaction, AnyPlan, RiccatiSettings};
use hrc_robot::RobotModel;
use hrc_sim::{run_closed_loop, SimResult, SimSettings};
use nalgebra::{DMatrix, DVector};

pub fn m(rows: &[&[f64]]) -> DMatrix<f64> {
    DMatrix::from_row_iterator(
        rows.len(),
        rows[0].len(),
        rows.iter().flat_map(|r| r.iter().copied()),
    )
}

pub fn c(rows: &[&[f64]]) -> MatrixSchedule {
    MatrixSchedule::constant(m(rows))
}

pub fn paper_model() -> InteractionModel {
    InteractionModel::new(
        2,
        Impedance {
            M: c(&[&[5.0, 1.0], &[1.0, -3.0]]),
            B: c(&[&[20.0, 0.0], &[5.0, 15.0]]),
            K: c(&[&[1.0, 0.5], &[0.0, 0.0]]),
        },
        Human {
            Kd: MatrixSchedule::constant(DMatrix::identity(2, 2) * 10.0),
            Kp: MatrixSchedule::constant(DMatrix::identity(2, 2) * 2.0),
            ke: MatrixSchedule::constant(DMatrix::identity(2, 2)),
        },
        Cost {
            Q: MatrixSchedule::constant(DMatrix::identity(6, 6)),
            R: MatrixSchedule::constant(DMatrix::identity(2, 2)),
            S: None,
        },
    )
    .unwrap()
}

pub fn paper_boundary(tf: f64) -> Boundary {
    Boundary {
        t0: 0.0,
        tf,
        x0: DVector::from_vec(vec![-0.5, 1.0, 0.0, 0.0, 0.0, 0.0]),
        xf: DVector::from_vec(vec![0.8, -0.6, 0.0, 0.0, 0.0, 0.0]),
        free_terminal: vec![false; 6],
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
    run_closed_loop(plan, &r, &r, ctl.as_mut(), ss).unwrap()
}
