//! Every kind of bad input is an error whose message names the field, the value and what was expected.

mod common;
use common::*;
use hrc_model::{Cost, Human, Impedance, InteractionModel, Interp, MatrixSchedule, ModelError};
use hrc_planner::*;
use nalgebra::DMatrix;

fn plan_err(model: &InteractionModel, bd: &hrc_model::Boundary) -> String {
    match plan_interaction(model, bd, &RiccatiSettings::default()) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

fn has(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "message {msg:?} lacks {p:?}");
    }
}

#[test]
fn singular_impedance_mass_and_human_damping() {
    let mut model = paper_model();
    model.impedance.M = c(&[&[1.0, 2.0], &[2.0, 4.0]]);
    has(
        &plan_err(&model, &paper_boundary(2.0)),
        &["impedance.M", "invertible", "condition number"],
    );
    let mut model = paper_model();
    model.human.Kd = c(&[&[0.0, 0.0], &[0.0, 1.0]]);
    has(
        &plan_err(&model, &paper_boundary(2.0)),
        &["human.Kd", "invertible"],
    );
    // Invertible at both knots, singular in between (a linear blend through zero).
    let mut model = paper_model();
    model.impedance.M = MatrixSchedule::new(
        "impedance.M",
        vec![0.0, 2.0],
        vec![DMatrix::identity(2, 2), -DMatrix::identity(2, 2)],
        Interp::Linear,
    )
    .unwrap();
    has(
        &plan_err(&model, &paper_boundary(2.0)),
        &["impedance.M", "t = 1 s"],
    );
}

#[test]
fn weights_must_be_definite_and_symmetric() {
    let mut model = paper_model();
    model.cost.R = c(&[&[1.0, 0.0], &[0.0, -1.0]]);
    has(
        &plan_err(&model, &paper_boundary(2.0)),
        &["cost.R", "positive definite", "-1"],
    );
    let mut model = paper_model();
    model.cost.R = c(&[&[1.0, 0.5], &[0.0, 1.0]]);
    has(
        &plan_err(&model, &paper_boundary(2.0)),
        &["cost.R", "symmetric"],
    );
    let mut model = paper_model();
    let mut q = DMatrix::identity(6, 6);
    q[(3, 3)] = -0.5;
    model.cost.Q = MatrixSchedule::constant(q);
    has(
        &plan_err(&model, &paper_boundary(2.0)),
        &["cost.Q", "positive semidefinite", "-5"],
    );
    let mut model = paper_model();
    model.cost.S = Some(MatrixSchedule::constant(DMatrix::from_element(6, 2, 2.0)));
    has(
        &plan_err(&model, &paper_boundary(2.0)),
        &["cost.S", "positive semidefinite"],
    );
}

#[test]
fn non_finite_values_and_bad_horizons() {
    let mut model = paper_model();
    model.impedance.B = c(&[&[20.0, f64::NAN], &[5.0, 15.0]]);
    let e = InteractionModel::new(
        2,
        model.impedance.clone(),
        model.human.clone(),
        model.cost.clone(),
    )
    .unwrap_err();
    has(&e.to_string(), &["impedance.B", "NaN", "row 0, column 1"]);
    let mut bd = paper_boundary(2.0);
    bd.tf = 0.0;
    has(
        &plan_err(&paper_model(), &bd),
        &["task.tf", "greater than", "0"],
    );
    let mut bd = paper_boundary(2.0);
    bd.xf[1] = f64::INFINITY;
    has(
        &plan_err(&paper_model(), &bd),
        &["task.xf", "inf", "component 1"],
    );
}

#[test]
fn dimensions_are_checked_once_at_the_boundary() {
    let m = paper_model();
    let e = InteractionModel::new(
        2,
        Impedance {
            M: c(&[&[1.0, 0.0, 0.0], &[0.0, 1.0, 0.0], &[0.0, 0.0, 1.0]]),
            ..m.impedance.clone()
        },
        m.human.clone(),
        m.cost.clone(),
    )
    .unwrap_err();
    assert!(matches!(e, ModelError::DimensionMismatch { .. }));
    has(
        &e.to_string(),
        &["impedance.M", "expected a 2×2 matrix", "found a 3×3 matrix"],
    );
    let e = InteractionModel::new(
        2,
        m.impedance.clone(),
        m.human.clone(),
        Cost {
            Q: MatrixSchedule::constant(DMatrix::identity(4, 4)),
            ..m.cost.clone()
        },
    )
    .unwrap_err();
    has(&e.to_string(), &["cost.Q", "6×6", "4×4"]);
    let e =
        InteractionModel::new(4, m.impedance.clone(), m.human.clone(), m.cost.clone()).unwrap_err();
    has(&e.to_string(), &["task.dim", "1, 2 or 3", "4"]);
    let mut bd = paper_boundary(2.0);
    bd.x0 = nalgebra::DVector::zeros(4);
    has(&plan_err(&m, &bd), &["task.x0", "length 6", "length 4"]);
    let mut bd = paper_boundary(2.0);
    bd.free_terminal = vec![false; 3];
    has(
        &plan_err(&m, &bd),
        &["task.free_terminal", "length 6", "length 3"],
    );
    // Wrong const sizes for the fixed-size system are an error, not a panic.
    assert!(m.system::<3, 1>().is_err());
}

#[test]
fn an_unsteerable_human_force_is_reported() {
    let mut model = paper_model();
    model.human = Human {
        ke: c(&[&[1.0, 0.0], &[0.0, 0.0]]),
        ..model.human.clone()
    };
    has(
        &plan_err(&model, &paper_boundary(2.0)),
        &["not controllable", "rank 5", "expected 6", "human.ke"],
    );
    // Leaving the force free at the goal makes the same model acceptable.
    let mut bd = paper_boundary(2.0);
    bd.free_terminal = vec![false, false, false, false, true, true];
    let plan = plan_interaction(&model, &bd, &RiccatiSettings::default()).unwrap();
    assert!(plan.status().is_ok());
}

#[test]
fn settings_are_validated() {
    let bd = paper_boundary(2.0);
    for (s, field) in [
        (
            RiccatiSettings {
                step: StepControl::Adaptive {
                    rtol: 0.0,
                    atol: 1e-12,
                },
                ..Default::default()
            },
            "planner.rtol",
        ),
        (
            RiccatiSettings {
                step: StepControl::Adaptive {
                    rtol: 1e-8,
                    atol: -1.0,
                },
                ..Default::default()
            },
            "planner.atol",
        ),
        (
            RiccatiSettings {
                step: StepControl::Fixed { h: f64::NAN },
                ..Default::default()
            },
            "planner.fixed_step",
        ),
        (
            RiccatiSettings {
                max_steps: 0,
                ..Default::default()
            },
            "planner.max_steps",
        ),
    ] {
        let e = plan_interaction(&paper_model(), &bd, &s)
            .err()
            .expect("error")
            .to_string();
        assert!(e.contains(field), "{e}");
    }
    assert!(time_grid(0.0, 1.0, 0.0)
        .unwrap_err()
        .to_string()
        .contains("--dt"));
    assert!(time_grid(0.0, 1e3, 1e-9).is_err());
    let g = time_grid(0.0, 1.0, 0.3).unwrap();
    assert_eq!(g.len(), 5);
    assert_eq!(*g.last().unwrap(), 1.0);
    assert_eq!(time_grid(0.0, 2.0, 0.001).unwrap().len(), 2001);
}

#[test]
fn step_budget_exhaustion_is_a_status_not_an_error() {
    let s = RiccatiSettings {
        max_steps: 5,
        ..Default::default()
    };
    let plan = plan_interaction(&paper_model(), &paper_boundary(10.0), &s).unwrap();
    assert_eq!(plan.status(), PlanStatus::MaxStepsReached);
    let _ = Impedance {
        ..paper_model().impedance
    };
}
