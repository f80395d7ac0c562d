//! Schedules, the fixed-size LU and the bounded decompositions against closed forms.

use hrc_model::bounded::{singular_values, symmetric_eigenvalues};
use hrc_model::linalg::{cond1, norm1, try_inverse, Lu};
use hrc_model::{Interp, MatrixSchedule, ModelError};
use nalgebra::{DMatrix, Matrix2, Matrix2x3, Matrix3, SMatrix};

/// `values[i] = [[a_i, b_i], [c_i, d_i]]` at `times[i]`.
fn sched2(times: &[f64], values: &[[f64; 4]], interp: Interp) -> MatrixSchedule {
    let v = values
        .iter()
        .map(|x| DMatrix::from_row_slice(2, 2, x))
        .collect();
    MatrixSchedule::new("k", times.to_vec(), v, interp).unwrap()
}

#[test]
fn smoothstep_weight_is_the_quintic() {
    for s in [0.0f64, 0.1, 0.25, 0.5, 0.8, 1.0] {
        let quintic = 6.0 * s.powi(5) - 15.0 * s.powi(4) + 10.0 * s.powi(3);
        // The expanded form cancels terms of size ~5: a few ulps of 5.
        assert!((Interp::Smooth.weight(s) - quintic).abs() < 1e-14, "{s}");
        assert_eq!(Interp::Linear.weight(s), s);
        assert_eq!(Interp::Hold.weight(s), 0.0);
    }
    // σ(0.25) = 0.103515625 exactly (binary fractions).
    assert_eq!(Interp::Smooth.weight(0.25), 0.103515625);
}

#[test]
fn schedule_accessors() {
    let s = sched2(
        &[1.0, 2.0, 4.0],
        &[
            [1.0, 2.0, 3.0, 4.0],
            [5.0, 6.0, 7.0, 8.0],
            [9.0, 10.0, 11.0, 12.0],
        ],
        Interp::Smooth,
    );
    assert_eq!(s.shape(), (2, 2));
    assert_eq!(s.knots(), &[1.0, 2.0, 4.0]);
    assert_eq!(s.interp(), Interp::Smooth);
    assert!(!s.is_constant());
    let v = s.values();
    assert_eq!(v.len(), 3);
    assert_eq!(v[1], DMatrix::from_row_slice(2, 2, &[5.0, 6.0, 7.0, 8.0]));
    assert_eq!(v[2][(0, 1)], 10.0);
    let c = MatrixSchedule::constant(DMatrix::from_row_slice(2, 3, &[1.0; 6]));
    assert!(c.is_constant());
    assert_eq!((c.shape(), c.values().len()), ((2, 3), 1));
    assert_eq!(c.interp(), Interp::Hold);
    // Pieces: 0 before the first knot, i + 1 on [t_i, t_{i+1}), the knot count after the last.
    for (t, p) in [
        (0.5, 0),
        (1.0, 1),
        (1.5, 1),
        (2.0, 2),
        (3.9, 2),
        (4.0, 3),
        (9.0, 3),
    ] {
        assert_eq!(s.piece(t), p, "{t}");
    }
}

#[test]
fn evaluation_on_pieces_fixed_and_dynamic() {
    let lin = sched2(
        &[1.0, 3.0, 4.0],
        &[
            [0.0, 2.0, -4.0, 8.0],
            [4.0, 6.0, 0.0, 16.0],
            [8.0, 6.0, 0.0, 16.0],
        ],
        Interp::Linear,
    );
    // t = 1.5 on [1, 3]: s = 1/4.
    let want = Matrix2::new(1.0, 3.0, -3.0, 10.0);
    assert_eq!(lin.eval::<2, 2>(1.5), want);
    assert_eq!(
        lin.eval_dyn(1.5),
        DMatrix::from_column_slice(2, 2, want.as_slice())
    );
    // On the second piece, t = 3.5: s = 1/2.
    let want = Matrix2::new(6.0, 6.0, 0.0, 16.0);
    assert_eq!(lin.eval::<2, 2>(3.5), want);
    assert_eq!(
        lin.eval_dyn(3.5),
        DMatrix::from_column_slice(2, 2, want.as_slice())
    );
    // Held before the first and after the last knot, in both forms.
    for (t, i) in [(-1.0, 0), (1.0, 0), (4.0, 2), (7.0, 2)] {
        let v = &lin.values()[i];
        assert_eq!(lin.eval_dyn(t), *v, "{t}");
        assert_eq!(lin.eval::<2, 2>(t).as_slice(), v.as_slice(), "{t}");
    }
    // The formula of the piece of t_ref, clamped to it: t = 3.5 on the first piece is its end value.
    assert_eq!(
        lin.eval_on_piece::<2, 2>(3.5, 2.0),
        Matrix2::new(4.0, 6.0, 0.0, 16.0)
    );
    assert_eq!(
        lin.eval_on_piece::<2, 2>(0.0, 3.5),
        Matrix2::new(4.0, 6.0, 0.0, 16.0)
    );
    // A non-square schedule: the column-major index r + c·R.
    let v =
        |x: f64| DMatrix::from_row_slice(2, 3, &[x, 2.0 * x, 3.0 * x, 4.0 * x, 5.0 * x, 6.0 * x]);
    let r = MatrixSchedule::new("k", vec![0.0, 2.0], vec![v(0.0), v(2.0)], Interp::Linear).unwrap();
    let want = Matrix2x3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
    assert_eq!(r.eval::<2, 3>(1.0), want);
    assert_eq!(
        r.eval_dyn(1.0),
        DMatrix::from_column_slice(2, 3, want.as_slice())
    );
    // Smooth at s = 1/4 on [0, 2]: σ = 0.103515625.
    let sm =
        MatrixSchedule::new("k", vec![0.0, 2.0], vec![v(0.0), v(1.0)], Interp::Smooth).unwrap();
    let w = 0.103515625;
    assert_eq!(sm.eval::<2, 3>(0.5)[(1, 2)], 6.0 * w);
    assert_eq!(sm.eval_dyn(0.5)[(1, 2)], 6.0 * w);
}

#[test]
fn schedule_construction_errors() {
    let one = DMatrix::from_element(1, 1, 1.0);
    let e = MatrixSchedule::new("human.Kd", vec![], vec![], Interp::Linear).unwrap_err();
    assert!(matches!(e, ModelError::InvalidSchedule { .. }) && e.key() == "human.Kd");
    let e = MatrixSchedule::new(
        "human.Kd",
        vec![0.0, f64::NAN],
        vec![one.clone(), one.clone()],
        Interp::Linear,
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "human.Kd.times: value NaN at index 1 is not finite"
    );
    let e = MatrixSchedule::new(
        "human.Kd",
        vec![0.0, 2.0, 1.0],
        vec![one.clone(), one.clone(), one],
        Interp::Linear,
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("times[2] = 1 follows times[1] = 2"),
        "{e}"
    );
}

#[test]
fn lu_with_pivoting_solves_and_inverts() {
    // A zero first pivot forces a row interchange; the entries make every elimination step count.
    let a = Matrix3::new(0.0, 2.0, 1.0, 1.0, -1.0, 4.0, 3.0, 0.5, 2.0);
    let lu = Lu::new(a).unwrap();
    let b = SMatrix::<f64, 3, 2>::new(1.0, -2.0, 2.0, 0.5, 3.0, 7.0);
    let x = lu.solve(&b);
    assert!((a * x - b).amax() < 1e-14, "{x}");
    let inv = try_inverse(&a).unwrap();
    let reference = a.try_inverse().unwrap();
    assert!((inv - reference).amax() < 1e-15, "{inv}");
    assert!(try_inverse(&Matrix2::new(1.0, 2.0, 2.0, 4.0)).is_none());
    assert!(Lu::new(Matrix2::new(f64::NAN, 0.0, 0.0, 1.0)).is_none());
    // Closed form 2 × 2 inverse.
    let m = Matrix2::new(4.0, 7.0, 2.0, 6.0);
    let inv = try_inverse(&m).unwrap();
    assert!(
        (inv - Matrix2::new(0.6, -0.7, -0.2, 0.4)).amax() < 1e-15,
        "{inv}"
    );
}

#[test]
fn one_norm_and_condition_number() {
    let a = Matrix2x3::new(1.0, -2.0, 3.0, -4.0, 5.0, -0.5);
    assert_eq!(norm1(&a), 7.0);
    let m = Matrix2::new(4.0, 7.0, 2.0, 6.0);
    // ‖m‖₁ = 13, ‖m⁻¹‖₁ = 0.8 + 0.3 = 1.1 → κ₁ = 14.3.
    assert!((cond1(&m) - 14.3).abs() < 1e-13, "{}", cond1(&m));
    assert_eq!(cond1(&Matrix2::<f64>::identity()), 1.0);
}

#[test]
fn symmetric_part_eigenvalues_and_singular_values() {
    // Symmetric part of [[2, 1], [3, 2]] is [[2, 2], [2, 2]]: eigenvalues 0 and 4.
    let m = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 3.0, 2.0]);
    let mut ev = symmetric_eigenvalues(&m).unwrap();
    ev.sort_by(f64::total_cmp);
    assert!(ev[0].abs() < 1e-14 && (ev[1] - 4.0).abs() < 1e-14, "{ev:?}");
    let m = DMatrix::from_row_slice(2, 2, &[0.0, -1.0, 1.0, 0.0]);
    assert_eq!(symmetric_eigenvalues(&m).unwrap(), vec![0.0, 0.0]);
    let m = DMatrix::from_row_slice(2, 3, &[3.0, 0.0, 0.0, 0.0, -5.0, 0.0]);
    let mut sv = singular_values(&m).unwrap();
    sv.sort_by(f64::total_cmp);
    assert_eq!(sv, vec![3.0, 5.0]);
}
