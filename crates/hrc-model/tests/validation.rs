//! The interaction model's validation rules against their edges: shapes, range, invertibility,
//! definiteness, each with its tolerance at its edge, and every error's key.

mod common;

use common::{c2, cm, err, eye, model, ramp};
use hrc_model::ModelError;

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
