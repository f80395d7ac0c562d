//! Helpers shared by the interaction-model test files: constant and ramped schedules and a valid
//! unit model to change one parameter of.
// Each test file uses a subset of these.
#![allow(dead_code)]

use hrc_model::{Cost, Human, Impedance, InteractionModel, Interp, MatrixSchedule, ModelError};
use nalgebra::DMatrix;

/// The constant `rows × cols` schedule of the row-major values `v`.
pub fn cm(rows: usize, cols: usize, v: &[f64]) -> MatrixSchedule {
    MatrixSchedule::constant(DMatrix::from_row_slice(rows, cols, v))
}

/// The constant schedule `x I` (`n × n`).
pub fn eye(n: usize, x: f64) -> MatrixSchedule {
    MatrixSchedule::constant(DMatrix::identity(n, n) * x)
}

/// The schedule `xs[i] I` (`n × n`) at `times[i]`, linear in between.
pub fn ramp(n: usize, times: &[f64], xs: &[f64]) -> MatrixSchedule {
    let values = xs.iter().map(|x| DMatrix::identity(n, n) * *x).collect();
    MatrixSchedule::new("k", times.to_vec(), values, Interp::Linear).unwrap()
}

/// A valid model for `n_e` with unit parameters: `M = B = K = K_d = K_p = k_e = I`, `Q = I`, `R = I`.
pub fn unit(n_e: usize) -> (Impedance, Human, Cost) {
    (
        Impedance {
            M: eye(n_e, 1.0),
            B: eye(n_e, 1.0),
            K: eye(n_e, 1.0),
        },
        Human {
            Kd: eye(n_e, 1.0),
            Kp: eye(n_e, 1.0),
            ke: eye(n_e, 1.0),
        },
        Cost {
            Q: eye(3 * n_e, 1.0),
            R: eye(n_e, 1.0),
            S: None,
        },
    )
}

/// The unit model of [`unit`] with the change `f`.
pub fn model(
    n_e: usize,
    f: impl FnOnce(&mut Impedance, &mut Human, &mut Cost),
) -> InteractionModel {
    let (mut i, mut h, mut c) = unit(n_e);
    f(&mut i, &mut h, &mut c);
    InteractionModel::new(n_e, i, h, c).unwrap()
}

/// The error of validating `m` on `[t0, tf]`.
pub fn err(m: &InteractionModel, t0: f64, tf: f64) -> ModelError {
    m.validate(t0, tf).unwrap_err()
}

/// The constant 2×2 schedule of the row-major values `v`.
pub fn c2(v: &[f64]) -> MatrixSchedule {
    cm(2, 2, v)
}
