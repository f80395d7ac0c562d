//! The interaction model against closed forms: the block structure of `A(t)` (eq. `xdot`), the
//! validation rules (shapes, range, invertibility, definiteness, with their tolerances at their
//! edges), the knots, the PBH/Kalman controllability result and the boundary checks.

use hrc_model::{
    Boundary, Cost, Human, Impedance, InteractionModel, Interp, LtvSystem, MatrixSchedule,
    ModelError, StateBlock,
};
use nalgebra::{DMatrix, DVector};

fn cm(rows: usize, cols: usize, v: &[f64]) -> MatrixSchedule {
    MatrixSchedule::constant(DMatrix::from_row_slice(rows, cols, v))
}

fn eye(n: usize, x: f64) -> MatrixSchedule {
    MatrixSchedule::constant(DMatrix::identity(n, n) * x)
}

fn ramp(n: usize, times: &[f64], xs: &[f64]) -> MatrixSchedule {
    let values = xs.iter().map(|x| DMatrix::identity(n, n) * *x).collect();
    MatrixSchedule::new("k", times.to_vec(), values, Interp::Linear).unwrap()
}

/// A valid model for `n_e` with unit parameters: `M = B = K = K_d = K_p = k_e = I`, `Q = I`, `R = I`.
fn unit(n_e: usize) -> (Impedance, Human, Cost) {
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

fn model(n_e: usize, f: impl FnOnce(&mut Impedance, &mut Human, &mut Cost)) -> InteractionModel {
    let (mut i, mut h, mut c) = unit(n_e);
    f(&mut i, &mut h, &mut c);
    InteractionModel::new(n_e, i, h, c).unwrap()
}

fn err(m: &InteractionModel, t0: f64, tf: f64) -> ModelError {
    m.validate(t0, tf).unwrap_err()
}

#[test]
fn dimensions_and_constructor_errors() {
    for n_e in 1..=3 {
        let m = model(n_e, |_, _, _| {});
        assert_eq!((m.task_dim(), m.state_dim()), (n_e, 3 * n_e));
        assert_eq!(m.b_matrix_dyn().shape(), (3 * n_e, n_e));
    }
    for n_e in [0, 4] {
        let (i, h, c) = unit(2);
        let e = InteractionModel::new(n_e, i, h, c).unwrap_err();
        assert_eq!(e.key(), "task.dim");
    }
    let (mut i, h, c) = unit(2);
    i.K = eye(3, 1.0);
    let e = InteractionModel::new(2, i, h, c).unwrap_err();
    assert_eq!(
        e.to_string(),
        "impedance.K: expected a 2×2 matrix, found a 3×3 matrix"
    );
    let (i, h, mut c) = unit(2);
    c.S = Some(c_shape(6, 1));
    let e = InteractionModel::new(2, i, h, c).unwrap_err();
    assert_eq!(e.key(), "cost.S");
    // Non-finite entries name the place; in a schedule also the knot.
    let (i, mut h, c) = unit(2);
    h.Kp = c2(&[1.0, 0.0, f64::NAN, 1.0]);
    let e = InteractionModel::new(2, i, h, c).unwrap_err();
    assert_eq!(e.key(), "human.Kp");
    assert!(
        e.to_string().contains("at row 1, column 0 is not finite"),
        "{e}"
    );
    let (i, mut h, c) = unit(1);
    h.ke = MatrixSchedule::new(
        "human.ke",
        vec![0.0, 1.0],
        vec![
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, f64::INFINITY),
        ],
        Interp::Linear,
    )
    .unwrap();
    let e = InteractionModel::new(1, i, h, c).unwrap_err();
    assert!(
        e.to_string().contains("at values[1], row 0, column 0"),
        "{e}"
    );
    // Out of the representable range, at construction.
    let (mut i, h, c) = unit(1);
    i.B = eye(1, 1e13);
    let e = InteractionModel::new(1, i, h, c).unwrap_err();
    assert_eq!(e.key(), "impedance.B");
}

fn c_shape(r: usize, cols: usize) -> MatrixSchedule {
    MatrixSchedule::constant(DMatrix::zeros(r, cols))
}

fn c2(v: &[f64]) -> MatrixSchedule {
    cm(2, 2, v)
}

#[test]
fn a_matrix_is_the_block_form_of_eq_xdot() {
    // Non-commuting, asymmetric blocks so that every product order and placement shows.
    let mi = [2.0, 1.0, 0.5, 3.0];
    let bi = [1.0, 0.25, -0.5, 2.0];
    let ki = [4.0, -1.0, 2.0, 5.0];
    let kd = [0.5, 0.1, 0.2, 0.4];
    let kp = [1.5, -0.3, 0.7, 2.5];
    let ke = [3.0, 1.0, -2.0, 6.0];
    let m = model(2, |i, h, _| {
        (i.M, i.B, i.K) = (c2(&mi), c2(&bi), c2(&ki));
        (h.Kd, h.Kp, h.ke) = (c2(&kd), c2(&kp), c2(&ke));
    });
    let d = |v: &[f64]| DMatrix::from_row_slice(2, 2, v);
    let minv = d(&mi).try_inverse().unwrap();
    let kdinv = d(&kd).try_inverse().unwrap();
    let mut want = DMatrix::zeros(6, 6);
    want.view_mut((0, 2), (2, 2))
        .copy_from(&DMatrix::identity(2, 2));
    want.view_mut((2, 0), (2, 2)).copy_from(&(-&minv * d(&ki)));
    want.view_mut((2, 2), (2, 2)).copy_from(&(-&minv * d(&bi)));
    want.view_mut((4, 0), (2, 2)).copy_from(&(&kdinv * d(&ke)));
    want.view_mut((4, 4), (2, 2)).copy_from(&(-&kdinv * d(&kp)));
    let a = m.a_matrix_dyn(0.0, 0.0);
    assert!((&a - &want).amax() < 1e-14, "{a}\n{want}");
    let mut b = DMatrix::zeros(6, 2);
    b[(2, 0)] = 1.0;
    b[(3, 1)] = 1.0;
    assert_eq!(m.b_matrix_dyn(), b);
    // The fixed-size system gives the same A and B, and the cost weights as given.
    let s = m.system::<6, 2>().unwrap();
    let co = s.coefficients(0.0, 0.0);
    assert!((DMatrix::from_column_slice(6, 6, co.A.as_slice()) - &want).amax() < 1e-14);
    assert_eq!(DMatrix::from_column_slice(6, 2, co.B.as_slice()), b);
    assert_eq!(co.Q, nalgebra::SMatrix::<f64, 6, 6>::identity());
    assert_eq!(co.S, nalgebra::SMatrix::<f64, 6, 2>::zeros());
    assert!(s.is_time_invariant() && s.breakpoints().is_empty());
}

#[test]
fn scalar_and_spatial_block_placement() {
    // n_e = 1: A = [[0, 1, 0], [−K/M, −B/M, 0], [k_e/K_d, 0, −K_p/K_d]].
    let m = model(1, |i, h, c| {
        (i.M, i.B, i.K) = (eye(1, 2.0), eye(1, 3.0), eye(1, 5.0));
        (h.Kd, h.Kp, h.ke) = (eye(1, 4.0), eye(1, 6.0), eye(1, 7.0));
        c.S = Some(cm(3, 1, &[0.5, 0.0, 0.0]));
    });
    let want = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -2.5, -1.5, 0.0, 1.75, 0.0, -1.5]);
    assert_eq!(m.a_matrix_dyn(0.0, 0.0), want);
    let co = m.system::<3, 1>().unwrap().coefficients(1.0, 1.0);
    assert_eq!(DMatrix::from_column_slice(3, 3, co.A.as_slice()), want);
    assert_eq!(co.S.as_slice(), &[0.5, 0.0, 0.0]);
    // n_e = 3 with diagonal blocks: entry (i, j) of each block lands at its own place.
    let m = model(3, |i, h, _| {
        i.K = eye(3, 2.0);
        h.ke = eye(3, 3.0);
        h.Kp = eye(3, 4.0);
    });
    let a = m.a_matrix_dyn(0.0, 0.0);
    for k in 0..3 {
        assert_eq!(a[(k, 3 + k)], 1.0);
        assert_eq!(a[(3 + k, k)], -2.0);
        assert_eq!(a[(3 + k, 3 + k)], -1.0);
        assert_eq!(a[(6 + k, k)], 3.0);
        assert_eq!(a[(6 + k, 6 + k)], -4.0);
    }
    assert_eq!(a.iter().filter(|x| **x != 0.0).count(), 15);
    let b = m.b_matrix_dyn();
    assert_eq!(
        (b.sum(), b[(3, 0)], b[(4, 1)], b[(5, 2)]),
        (3.0, 1.0, 1.0, 1.0)
    );
}

#[test]
fn system_sizes_must_match() {
    let m = model(1, |_, _, _| {});
    assert!(m.system::<3, 1>().is_ok());
    for e in [
        m.system::<6, 2>().unwrap_err(),
        m.system::<3, 2>().unwrap_err(),
        m.system::<4, 1>().unwrap_err(),
    ] {
        assert_eq!(e.key(), "InteractionModel::system");
        assert!(e.to_string().contains("N = 3 and M = 1"), "{e}");
    }
    let m = model(2, |_, _, _| {});
    assert!(m.system::<6, 2>().is_ok());
    assert!(m.system::<6, 1>().is_err());
}

#[test]
fn time_varying_models_have_knots_and_are_evaluated_on_their_piece() {
    let m = model(1, |i, h, _| {
        i.K = ramp(1, &[1.0, 2.0, 5.0], &[1.0, 3.0, 3.0]);
        h.Kd = ramp(1, &[2.0, 3.0], &[1.0, 2.0]);
    });
    assert_eq!(m.breakpoints(0.0, 5.0), vec![1.0, 2.0, 3.0]);
    assert_eq!(m.breakpoints(1.0, 5.0), vec![2.0, 3.0]);
    assert_eq!(m.breakpoints(-1.0, 10.0), vec![1.0, 2.0, 3.0, 5.0]);
    assert_eq!(m.breakpoints(2.5, 2.9), Vec::<f64>::new());
    let s = m.system::<3, 1>().unwrap();
    assert_eq!(s.breakpoints(), &[1.0, 2.0, 3.0, 5.0]);
    assert!(!s.is_time_invariant());
    // K(1.5) = 2 → A(1, 0) = −2; K_d(2.5) = 1.5 → A(2, 0) = 1/1.5.
    let a = s.coefficients(1.5, 1.5).A;
    assert_eq!(a[(1, 0)], -2.0);
    assert_eq!(s.coefficients(2.5, 2.5).A[(2, 0)], 1.0 / 1.5);
    assert_eq!(m.a_matrix_dyn(1.5, 1.5)[(1, 0)], -2.0);
    assert_eq!(s.model(), &m);
}

#[test]
fn validate_checks_the_horizon_and_the_range() {
    let m = model(1, |_, _, _| {});
    m.validate(0.0, 1.0).unwrap();
    for (t0, tf) in [
        (1.0, 1.0),
        (1.0, 0.5),
        (f64::NAN, 1.0),
        (0.0, f64::INFINITY),
    ] {
        assert!(
            matches!(err(&m, t0, tf), ModelError::InvalidHorizon { .. }),
            "{t0} {tf}"
        );
    }
    // The fields are public: validate re-checks the range.
    let mut m2 = m.clone();
    m2.human.Kp = eye(1, 1e-13);
    assert_eq!(err(&m2, 0.0, 1.0).key(), "human.Kp");
}

#[test]
fn invertibility_is_checked_at_knots_inside_pieces_and_at_tf() {
    // M(t) from 1 to −1 over [2, 4]: singular at t = 3, the midpoint of the piece (k = 4 of 8).
    let m = model(1, |i, _, _| i.M = ramp(1, &[2.0, 4.0], &[1.0, -1.0]));
    match err(&m, 0.0, 4.0) {
        ModelError::Singular { what, t, condition } => {
            assert_eq!(
                (what.as_str(), t, condition),
                ("impedance.M", 3.0, f64::INFINITY)
            );
        }
        e => panic!("{e}"),
    }
    // Only the first half of that piece: no sample hits the zero.
    m.validate(0.0, 2.9).unwrap();
    let m = model(1, |_, h, _| h.Kd = ramp(1, &[0.0, 8.0], &[-1.0, 1.0]));
    match err(&m, 0.0, 8.0) {
        ModelError::Singular { what, t, .. } => assert_eq!((what.as_str(), t), ("human.Kd", 4.0)),
        e => panic!("{e}"),
    }
    // Only the end point is bad: R(1) = 0.
    let m = model(1, |_, _, c| c.R = ramp(1, &[0.0, 1.0], &[1.0, 0.0]));
    match err(&m, 0.0, 1.0) {
        ModelError::NotDefinite { what, t, .. } => assert_eq!((what.as_str(), t), ("cost.R", 1.0)),
        e => panic!("{e}"),
    }
    // Condition numbers: exactly MAX_CONDITION is accepted, more is not (and reported, 1-norm).
    model(2, |i, _, _| i.M = c2(&[1.0, 0.0, 0.0, 1e-12]))
        .validate(0.0, 1.0)
        .unwrap();
    // M = [[1, 2], [0, 1e-12]]: ‖M‖₁ = 2, M⁻¹ = [[1, −2e12], [0, 1e12]], ‖M⁻¹‖₁ = 3e12. (For a
    // 2 × 2 matrix the ∞-norm condition number is the same.)
    let m = model(2, |i, _, _| i.M = c2(&[1.0, 2.0, 0.0, 1e-12]));
    match err(&m, 0.0, 1.0) {
        ModelError::Singular { condition, .. } => {
            assert!((condition / 6e12 - 1.0).abs() < 1e-12, "{condition}")
        }
        e => panic!("{e}"),
    }
    let mut m3 = model(3, |_, _, _| {});
    m3.human.Kd = cm(3, 3, &[1.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1e-12]);
    match err(&m3, 0.0, 1.0) {
        ModelError::Singular {
            what, condition, ..
        } => {
            assert_eq!(what, "human.Kd");
            // ‖K_d‖₁ = 2, K_d⁻¹ = [[1, −1, −1e12], [0, 1, 0], [0, 0, 1e12]], ‖K_d⁻¹‖₁ = 2e12: 4e12
            // (the ∞-norms would give 3 · 1e12).
            assert!((condition / 4e12 - 1.0).abs() < 1e-12, "{condition}")
        }
        e => panic!("{e}"),
    }
}

#[test]
fn r_must_be_symmetric_positive_definite_with_relative_tolerances() {
    let bad_r = |r: &[f64]| err(&model(2, |_, _, c| c.R = c2(r)), 0.0, 1.0);
    match bad_r(&[1.0, 0.1, 0.0, 1.0]) {
        ModelError::NotSymmetric {
            what, asymmetry, ..
        } => {
            assert_eq!((what.as_str(), asymmetry), ("cost.R", 0.1))
        }
        e => panic!("{e}"),
    }
    match bad_r(&[1.0, 0.0, 0.0, -1.0]) {
        ModelError::NotDefinite {
            what,
            min_eigenvalue,
            expected,
            ..
        } => {
            assert_eq!(what, "cost.R");
            assert_eq!(expected, "positive definite");
            assert!((min_eigenvalue + 1.0).abs() < 1e-15, "{min_eigenvalue}");
        }
        e => panic!("{e}"),
    }
    // Relative: λ_min = 1e-7 ≤ 1e-12 · 1e6 is not definite enough; an asymmetry of 1e-7 ≤ 1e-12 · 1e6
    // is symmetric enough; an asymmetry of exactly the tolerance (1e-12 for entries ≤ 1) passes.
    assert_eq!(bad_r(&[1e6, 0.0, 0.0, 1e-7]).key(), "cost.R");
    model(2, |_, _, c| c.R = c2(&[1e6, 1e-7, 0.0, 1e6]))
        .validate(0.0, 1.0)
        .unwrap();
    model(2, |_, _, c| c.R = c2(&[1.0, 1e-12, 0.0, 1.0]))
        .validate(0.0, 1.0)
        .unwrap();
    model(2, |_, _, c| c.R = c2(&[1.0, 0.0, 0.0, 2e-12]))
        .validate(0.0, 1.0)
        .unwrap();
}

#[test]
fn q_must_be_symmetric_positive_semidefinite_with_relative_tolerances() {
    let q_diag = |d: [f64; 3]| model(1, |_, _, c| c.Q = cm(3, 3, &diag3(d)));
    // Semidefinite (a zero eigenvalue) is fine, and so is −tol (1e-12 for entries ≤ 1).
    q_diag([1.0, 0.0, 0.0]).validate(0.0, 1.0).unwrap();
    q_diag([1.0, -1e-12, 0.0]).validate(0.0, 1.0).unwrap();
    // Relative: −1e-7 is within 1e-12 · 1e6.
    q_diag([1e6, -1e-7, 0.0]).validate(0.0, 1.0).unwrap();
    match err(&q_diag([1.0, -0.5, 0.0]), 0.0, 1.0) {
        ModelError::NotDefinite {
            what,
            min_eigenvalue,
            expected,
            ..
        } => {
            assert_eq!(
                (what.as_str(), expected),
                ("cost.Q", "positive semidefinite")
            );
            assert!((min_eigenvalue + 0.5).abs() < 1e-15, "{min_eigenvalue}");
        }
        e => panic!("{e}"),
    }
    let mut q = diag3([1.0, 1.0, 1.0]);
    q[1] = 1e-3;
    match err(&model(1, |_, _, c| c.Q = cm(3, 3, &q)), 0.0, 1.0) {
        ModelError::NotSymmetric {
            what, asymmetry, ..
        } => {
            assert_eq!((what.as_str(), asymmetry), ("cost.Q", 1e-3))
        }
        e => panic!("{e}"),
    }
    // An asymmetry of exactly the tolerance passes.
    let mut q = diag3([1.0, 1.0, 1.0]);
    q[1] = 1e-12;
    model(1, |_, _, c| c.Q = cm(3, 3, &q))
        .validate(0.0, 1.0)
        .unwrap();
    let mut q = diag3([1e6, 1e6, 1e6]);
    q[1] = 1e-7;
    model(1, |_, _, c| c.Q = cm(3, 3, &q))
        .validate(0.0, 1.0)
        .unwrap();
}

fn diag3(d: [f64; 3]) -> [f64; 9] {
    [d[0], 0.0, 0.0, 0.0, d[1], 0.0, 0.0, 0.0, d[2]]
}

#[test]
fn the_cross_weight_keeps_q_minus_s_rinv_st_semidefinite() {
    // n_e = 1, Q = diag(1, 0, 0), R = 2: Q̃₀₀ = 1 − s²/2.
    let with_s = |s: f64| {
        model(1, |_, _, c| {
            c.Q = cm(3, 3, &diag3([1.0, 0.0, 0.0]));
            c.R = eye(1, 2.0);
            c.S = Some(cm(3, 1, &[s, 0.0, 0.0]));
        })
    };
    with_s(2f64.sqrt()).validate(0.0, 1.0).unwrap_or_else(|e| {
        // s² rounds: 1 − s²/2 is within one ulp of 0.
        panic!("{e}")
    });
    // Q̃ = Q with a zero S: its eigenvalue −tol (1e-12) is accepted, as it is for Q.
    model(1, |_, _, c| {
        c.Q = cm(3, 3, &diag3([1.0, -1e-12, 0.0]));
        c.S = Some(cm(3, 1, &[0.0; 3]));
    })
    .validate(0.0, 1.0)
    .unwrap();
    match err(&with_s(2.0), 0.0, 1.0) {
        ModelError::NotDefinite {
            what,
            min_eigenvalue,
            ..
        } => {
            assert_eq!(what, "cost.S (Q − S R⁻¹ Sᵀ)");
            assert!((min_eigenvalue + 1.0).abs() < 1e-15, "{min_eigenvalue}");
        }
        e => panic!("{e}"),
    }
}

#[test]
fn controllability_pbh_shortcut_and_kalman_rank() {
    // k_e = 0 (n_e = 1): f_h is not steerable; the rank is 2 of 3.
    let m = model(1, |_, h, _| h.ke = eye(1, 0.0));
    match m.check_controllability(0.0, &[false; 3]).unwrap_err() {
        ModelError::Uncontrollable { rank, expected, .. } => assert_eq!((rank, expected), (2, 3)),
        e => panic!("{e}"),
    }
    assert_eq!(
        m.check_controllability(0.0, &[false; 3]).unwrap_err().key(),
        "human.ke"
    );
    // Unless the force is left free at the goal (the whole force block, with a full-length mask).
    m.check_controllability(0.0, &[false, false, true]).unwrap();
    assert!(m.check_controllability(0.0, &[false, true]).is_err());
    assert!(m.check_controllability(0.0, &[true, true, false]).is_err());
    // n_e = 3: the force block is components 6..9; 5 (a velocity) fixed, 6..9 free → fine.
    let m3 = model(3, |_, h, _| h.ke = eye(3, 0.0));
    let mut free = [false; 9];
    free[6..].fill(true);
    m3.check_controllability(0.0, &free).unwrap();
    free[6] = false;
    match m3.check_controllability(0.0, &free).unwrap_err() {
        ModelError::Uncontrollable { rank, expected, .. } => assert_eq!((rank, expected), (6, 9)),
        e => panic!("{e}"),
    }
    // n_e = 2, k_e of rank 1. With K_d⁻¹K_p = diag(1, 2) (left eigenvectors e₁, e₂) and
    // k_e = [[1, 1], [0, 0]]: e₂ᵀ k_e = 0, rank 5 of 6. With k_e = [[1, 1], [1, 1]] neither
    // eigenvector annihilates it: controllable although k_e is singular.
    let m2 = |ke: &[f64]| {
        model(2, |_, h, _| {
            h.Kp = c2(&[1.0, 0.0, 0.0, 2.0]);
            h.ke = c2(ke);
        })
    };
    match m2(&[1.0, 1.0, 0.0, 0.0])
        .check_controllability(0.0, &[false; 6])
        .unwrap_err()
    {
        ModelError::Uncontrollable { rank, expected, .. } => assert_eq!((rank, expected), (5, 6)),
        e => panic!("{e}"),
    }
    m2(&[1.0, 1.0, 1.0, 1.0])
        .check_controllability(0.0, &[false; 6])
        .unwrap();
    // Stiff and light (K/M = 1e9): the blocks AⁱB span 1e22; normalized, the rank is still 5.
    let stiff = model(2, |i, h, _| {
        i.M = eye(2, 1e-3);
        i.K = eye(2, 1e6);
        h.Kp = c2(&[1.0, 0.0, 0.0, 2.0]);
        h.ke = c2(&[1.0, 1.0, 0.0, 0.0]);
    });
    match stiff.check_controllability(0.0, &[false; 6]).unwrap_err() {
        ModelError::Uncontrollable { rank, .. } => assert_eq!(rank, 5),
        e => panic!("{e}"),
    }
    // B_imp = K_imp = k_e = 0: A²B = 0, a zero block that is not normalized (no 0/0); rank 2 of 3.
    let m = model(1, |i, h, _| {
        i.B = eye(1, 0.0);
        i.K = eye(1, 0.0);
        h.ke = eye(1, 0.0);
    });
    match m.check_controllability(0.0, &[false; 3]).unwrap_err() {
        ModelError::Uncontrollable { rank, hint, .. } => {
            assert_eq!(rank, 2);
            assert!(!hint.contains("did not converge"), "{hint}");
        }
        e => panic!("{e}"),
    }
    // An invertible k_e needs no rank test.
    model(2, |_, _, _| {})
        .check_controllability(0.0, &[false; 6])
        .unwrap();
}

#[test]
fn state_blocks_and_boundaries() {
    for (name, b, off) in [
        ("x", StateBlock::Position, 0),
        ("v", StateBlock::Velocity, 1),
        ("fh", StateBlock::Force, 2),
    ] {
        assert_eq!(StateBlock::from_name(name), Some(b));
        assert_eq!(b.offset(), off);
    }
    assert_eq!(StateBlock::from_name("f"), None);
    let ok = Boundary {
        t0: 0.0,
        tf: 1.0,
        x0: DVector::zeros(3),
        xf: DVector::zeros(3),
        free_terminal: vec![false; 3],
    };
    ok.validate(3).unwrap();
    let bad = |f: &dyn Fn(&mut Boundary)| {
        let mut b = ok.clone();
        f(&mut b);
        b.validate(3).unwrap_err()
    };
    assert_eq!(bad(&|b| b.tf = 0.0).key(), "task.tf");
    assert_eq!(bad(&|b| b.t0 = f64::NAN).key(), "task.tf");
    assert_eq!(bad(&|b| b.tf = f64::INFINITY).key(), "task.tf");
    assert_eq!(bad(&|b| b.x0 = DVector::zeros(2)).key(), "task.x0/v0/fh0");
    assert_eq!(
        bad(&|b| b.xf[2] = f64::NAN).to_string(),
        "task.xf/vf/fhf: value NaN at component 2 is not finite"
    );
    assert_eq!(
        bad(&|b| b.free_terminal.truncate(2)).key(),
        "task.free_terminal"
    );
}

#[test]
fn every_error_names_its_key() {
    let e = |what: &str| what.to_string();
    let cases = [
        (
            ModelError::DimensionMismatch {
                what: e("a"),
                expected: e(""),
                found: e(""),
            },
            "a",
        ),
        (
            ModelError::NonFinite {
                what: e("b"),
                value: 0.0,
                location: e(""),
            },
            "b",
        ),
        (
            ModelError::Singular {
                what: e("c"),
                t: 0.0,
                condition: 0.0,
            },
            "c",
        ),
        (
            ModelError::NotSymmetric {
                what: e("d"),
                t: 0.0,
                asymmetry: 0.0,
            },
            "d",
        ),
        (
            ModelError::NotDefinite {
                what: e("e"),
                expected: "",
                t: 0.0,
                min_eigenvalue: 0.0,
            },
            "e",
        ),
        (
            ModelError::InvalidSchedule {
                what: e("f"),
                reason: e(""),
            },
            "f",
        ),
        (
            ModelError::InvalidValue {
                what: e("g"),
                expected: e(""),
                found: e(""),
            },
            "g",
        ),
        (ModelError::InvalidHorizon { t0: 0.0, tf: 0.0 }, "task.tf"),
        (
            ModelError::Uncontrollable {
                t: 0.0,
                rank: 0,
                expected: 0,
                hint: e(""),
            },
            "human.ke",
        ),
    ];
    for (err, key) in cases {
        assert_eq!(err.key(), key);
    }
}

#[test]
fn an_ltv_system_is_time_varying_unless_it_says_otherwise() {
    struct Scalar;
    impl LtvSystem<1, 1> for Scalar {
        fn coefficients(&self, t: f64, _t_ref: f64) -> hrc_model::Coefficients<1, 1> {
            let one = nalgebra::Matrix1::new(1.0);
            hrc_model::Coefficients {
                A: one * t,
                B: one,
                Q: one,
                R: one,
                S: one * 0.0,
            }
        }
        fn breakpoints(&self) -> &[f64] {
            &[]
        }
    }
    assert!(!Scalar.is_time_invariant());
    assert_eq!(Scalar.coefficients(2.0, 2.0).A[0], 2.0);
    assert!(Scalar.breakpoints().is_empty());
    assert!(model(1, |_, _, _| {})
        .system::<3, 1>()
        .unwrap()
        .is_time_invariant());
}
