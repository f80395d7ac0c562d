//! Numerics that terminate: the range of magnitudes the model represents, and decompositions run
//! under an iteration bound.
//!
//! Every entry of every parameter matrix must be `0` or have a magnitude in
//! `[MIN_MAGNITUDE, MAX_MAGNITUDE]`. With these bounds the coefficients of `A(t)` (ratios of two
//! entries, eq. `xdot`) stay within `1e±24`, so that products of a few of them (Riccati terms,
//! controllability blocks) are finite and the iterative decompositions below converge. Outside this
//! range (`impedance.K = 1e200`, `human.Kd = 1e-320`) nalgebra's SVD was seen to spin forever.

use nalgebra::DMatrix;

use crate::schedule::MatrixSchedule;
use crate::ModelError;

/// Largest magnitude of a parameter entry (SI units).
pub const MAX_MAGNITUDE: f64 = 1e12;
/// Smallest non-zero magnitude of a parameter entry (SI units).
pub const MIN_MAGNITUDE: f64 = 1e-12;
/// Iteration bound of every eigen- and singular-value decomposition in this crate. A `3n_e × 3n_e`
/// matrix (`n ≤ 9`) converges in a few dozen sweeps; the bound only stops a non-converging input.
pub const MAX_ITERATIONS: usize = 10_000;

/// Checks that every entry of `s` is `0` or within `[MIN_MAGNITUDE, MAX_MAGNITUDE]` in magnitude;
/// the error names `what` (the key), the value and where it sits.
pub fn check_magnitudes(what: &str, s: &MatrixSchedule) -> Result<(), ModelError> {
    for (k, v) in s.values().iter().enumerate() {
        for j in 0..v.ncols() {
            for i in 0..v.nrows() {
                let x = v[(i, j)];
                let a = x.abs();
                if x != 0.0 && !(MIN_MAGNITUDE..=MAX_MAGNITUDE).contains(&a) {
                    let at = if s.is_constant() {
                        String::new()
                    } else {
                        format!("values[{k}], ")
                    };
                    return Err(ModelError::InvalidValue {
                        what: what.into(),
                        expected: format!(
                            "0 or a magnitude between {MIN_MAGNITUDE:e} and {MAX_MAGNITUDE:e} (the range the model represents)"
                        ),
                        found: format!("{x:e} at {at}row {i}, column {j}"),
                    });
                }
            }
        }
    }
    Ok(())
}

/// Eigenvalues of the symmetric part of a square matrix, computed under [`MAX_ITERATIONS`];
/// `None` when the decomposition does not converge (or the input is not finite).
pub fn symmetric_eigenvalues(m: &DMatrix<f64>) -> Option<Vec<f64>> {
    if !m.iter().all(|x| x.is_finite()) {
        return None;
    }
    let sym = (m + m.transpose()) * 0.5;
    sym.try_symmetric_eigen(f64::EPSILON, MAX_ITERATIONS)
        .map(|e| e.eigenvalues.iter().copied().collect())
}

/// Singular values of `m` under [`MAX_ITERATIONS`]; `None` when the decomposition does not converge
/// (or the input is not finite).
pub fn singular_values(m: &DMatrix<f64>) -> Option<Vec<f64>> {
    if !m.iter().all(|x| x.is_finite()) {
        return None;
    }
    m.clone()
        .try_svd(false, false, f64::EPSILON, MAX_ITERATIONS)
        .map(|s| s.singular_values.iter().copied().collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn magnitudes_outside_the_range_name_the_key() {
        for x in [1e200, -1e13, 1e-150, 1e-320] {
            let s = MatrixSchedule::constant(DMatrix::from_element(1, 1, x));
            let e = check_magnitudes("impedance.K", &s).unwrap_err();
            assert_eq!(e.key(), "impedance.K");
            assert!(e.to_string().contains("magnitude"), "{e}");
        }
        for x in [0.0, 1e12, -1e-12, 3.5] {
            let s = MatrixSchedule::constant(DMatrix::from_element(1, 1, x));
            check_magnitudes("impedance.K", &s).unwrap();
        }
    }

    #[test]
    fn bounded_decompositions_refuse_non_finite_input() {
        let m = DMatrix::from_row_slice(2, 2, &[f64::INFINITY, 0.0, 0.0, 1.0]);
        assert!(singular_values(&m).is_none());
        assert!(symmetric_eigenvalues(&m).is_none());
        let m = DMatrix::from_row_slice(2, 2, &[3.0, 0.0, 0.0, 4.0]);
        let mut sv = singular_values(&m).unwrap();
        sv.sort_by(f64::total_cmp);
        assert!((sv[0] - 3.0).abs() < 1e-14 && (sv[1] - 4.0).abs() < 1e-14);
    }
}
