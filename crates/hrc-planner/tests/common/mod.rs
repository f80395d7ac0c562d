//! Shared test helpers: the paper scenario and fixture loading.
#![allow(dead_code)]

use hrc_model::{Boundary, Cost, Human, Impedance, InteractionModel, Interp, MatrixSchedule};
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

/// The paper scenario with linearly ramped K_imp and Kd over [0, 5] s (fixture `tv_ramp_tf5`).
pub fn ramp_model() -> InteractionModel {
    let mut model = paper_model();
    model.impedance.K = MatrixSchedule::new(
        "impedance.K",
        vec![0.0, 5.0],
        vec![
            m(&[&[1.0, 0.5], &[0.0, 0.0]]),
            m(&[&[3.0, 0.5], &[0.0, 1.0]]),
        ],
        Interp::Linear,
    )
    .unwrap();
    model.human.Kd = MatrixSchedule::new(
        "human.Kd",
        vec![0.0, 5.0],
        vec![
            DMatrix::identity(2, 2) * 10.0,
            DMatrix::identity(2, 2) * 4.0,
        ],
        Interp::Linear,
    )
    .unwrap();
    model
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

pub struct Fixture {
    pub t: Vec<f64>,
    /// Rows of [x, y, vx, vy, fx, fy, ux, uy].
    pub rows: Vec<[f64; 8]>,
    pub meta: serde_json::Value,
}

pub fn fixture(name: &str) -> Fixture {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/planner/");
    let mut rdr = csv::Reader::from_path(format!("{dir}{name}.csv")).expect("fixture csv");
    let mut t = Vec::new();
    let mut rows = Vec::new();
    for rec in rdr.records() {
        let rec = rec.unwrap();
        let v: Vec<f64> = rec.iter().map(|s| s.trim().parse().unwrap()).collect();
        t.push(v[0]);
        let mut r = [0.0; 8];
        r.copy_from_slice(&v[1..9]);
        rows.push(r);
    }
    let meta = serde_json::from_str(
        &std::fs::read_to_string(format!("{dir}{name}.json")).expect("fixture json"),
    )
    .unwrap();
    Fixture { t, rows, meta }
}

/// The paper plan (`tf = 10 s`) with the given method and otherwise default settings.
pub fn paper_plan(method: hrc_planner::Method) -> hrc_planner::AnyPlan {
    let settings = hrc_planner::RiccatiSettings {
        method,
        ..Default::default()
    };
    hrc_planner::plan_interaction(&paper_model(), &paper_boundary(10.0), &settings).unwrap()
}
