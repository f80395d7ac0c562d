//! The interaction model against closed forms: the block structure of `A(t)` (eq. `xdot`), the
//! knots, the PBH/Kalman controllability result and the boundary checks. The validation rules are
//! in `validation.rs`.

mod common;

use common::{c2, cm, eye, model, ramp, unit};
use hrc_model::{
    Boundary, InteractionModel, Interp, LtvSystem, MatrixSchedule, ModelError, StateBlock,
};
use nalgebra::{DMatrix, DVector};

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
    // `coefficients_ref` by default writes `coefficients` into the scratch and returns it.
    let mut scratch = Scalar.coefficients(9.0, 9.0);
    let at: *const hrc_model::Coefficients<1, 1> = &scratch;
    let c = Scalar.coefficients_ref(3.0, 3.0, &mut scratch);
    assert!(std::ptr::eq(c, at));
    assert_eq!(c.A[0], 3.0);
    let invariant = model(1, |_, _, _| {}).system::<3, 1>().unwrap();
    assert!(invariant.is_time_invariant());
    // A time-invariant system returns its own coefficients, not the scratch.
    let mut scratch = invariant.coefficients(0.0, 0.0);
    scratch.A[(0, 0)] = 42.0;
    let at: *const hrc_model::Coefficients<3, 1> = &scratch;
    let c = invariant.coefficients_ref(5.0, 5.0, &mut scratch);
    assert!(!std::ptr::eq(c, at));
    assert_eq!(*c, invariant.coefficients(5.0, 5.0));
}
