use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

use super::*;
use crate::RobotModel;

fn tree100() -> RobotModel {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/robot/trees/urdf/tree100.urdf"
    );
    RobotModel::from_urdf_file(path).unwrap()
}

/// A deterministic uniform number in [-1, 1).
fn rnd(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

fn state(model: &RobotModel, seed: &mut u64) -> Vec<f64> {
    (0..model.dof()).map(|_| 1.5 * rnd(seed)).collect()
}

/// The factor and the failures are nalgebra's `Cholesky::new`, bit for bit: random SPD matrices
/// of every size to 12 (A Aᵀ + εI with ε from 1e-12 to 10), the Panda's and the tree's mass
/// matrices, and matrices that are not positive definite (a negative, zero or NaN pivot).
#[test]
fn the_factor_is_nalgebras_bit_for_bit() {
    let mut seed = 7u64;
    let mut cases: Vec<DMatrix<f64>> = Vec::new();
    for n in 1..=12 {
        for eps in [1e-12, 1e-3, 10.0] {
            let a = DMatrix::from_fn(n, n, |_, _| rnd(&mut seed));
            cases.push(&a * a.transpose() + DMatrix::identity(n, n) * eps);
        }
        let mut bad = DMatrix::<f64>::identity(n, n);
        bad[(n - 1, n - 1)] = -1.0;
        cases.push(bad.clone());
        bad[(n - 1, n - 1)] = 0.0;
        cases.push(bad.clone());
        bad[(n - 1, n - 1)] = f64::NAN;
        cases.push(bad);
    }
    for model in [crate::sample_models::panda().unwrap(), tree100()] {
        let mut d = model.create_data();
        for _ in 0..5 {
            cases.push(
                crate::crba(&model, &mut d, &state(&model, &mut seed))
                    .unwrap()
                    .clone(),
            );
        }
    }
    let (mut ok, mut failed) = (0, 0);
    for m in &cases {
        let n = m.nrows();
        let mut l = m.as_slice().to_vec();
        let ours = cholesky_lower(&mut l, n);
        match Cholesky::<f64, Dyn>::new(m.clone()) {
            Some(ch) => {
                assert!(ours, "nalgebra factors a matrix we reject (n = {n})");
                let theirs = ch.unpack();
                for c in 0..n {
                    for r in c..n {
                        assert_eq!(
                            l[c * n + r].to_bits(),
                            theirs[(r, c)].to_bits(),
                            "L[{r},{c}] of an {n}×{n} matrix"
                        );
                    }
                }
                let mut b: Vec<f64> = (0..n).map(|_| rnd(&mut seed)).collect();
                let mut want = DMatrix::from_column_slice(n, 1, &b);
                theirs.solve_lower_triangular_unchecked_mut(&mut want);
                forward_substitute_rows::<1>(&l, n, &mut b);
                for (x, y) in b.iter().zip(want.iter()) {
                    assert_eq!(x.to_bits(), y.to_bits(), "L⁻¹ b, n = {n}");
                }
                ok += 1;
            }
            None => {
                assert!(!ours, "we factor a matrix nalgebra rejects (n = {n})");
                failed += 1;
            }
        }
    }
    assert_eq!((ok, failed), (46, 36));
}

/// `Λ⁻¹ = YᵀY` against `J M⁻¹ Jᵀ` with the explicit inverse of `M` (nalgebra's), on the Panda's
/// end-effector frame and a leaf of the 33-DOF tree, for every task dimension: within 1e-14 of
/// the largest entry (1.1e-15 measured), exactly symmetric, and `task_image` against `J M⁻¹ b`.
#[test]
fn agrees_with_the_explicit_inverse() {
    let mut seed = 11u64;
    let mut worst: f64 = 0.0;
    for model in [crate::sample_models::panda().unwrap(), tree100()] {
        let frame = model.ee_frame();
        let mut d = model.create_data();
        let mut d_ref = model.create_data();
        for n_e in 1..=6 {
            let mut t = InverseTaskInertia::new(&model, frame, n_e).unwrap();
            assert_eq!(t.task_dim(), n_e);
            for _ in 0..10 {
                let q = state(&model, &mut seed);
                t.update(&model, &mut d, &q).unwrap();
                let m = crate::crba(&model, &mut d_ref, &q).unwrap().clone();
                assert_eq!(d.mass, m, "update leaves crba's M");
                let j = crate::frame_jacobian(&model, &mut d_ref, &q, frame)
                    .unwrap()
                    .clone();
                assert_eq!(d.jacobian, j, "update leaves frame_jacobian's J");
                let p = crate::frame_position(&model, &mut d_ref, &q, frame).unwrap();
                assert_eq!(t.position(), p);
                let je = j.rows(0, n_e).into_owned();
                let minv = m.clone().try_inverse().unwrap();
                let want = &je * &minv * je.transpose();
                let scale = want.amax();
                let got = t.matrix();
                for r in 0..6 {
                    for c in 0..6 {
                        if r < n_e && c < n_e {
                            worst = worst.max((got[(r, c)] - want[(r, c)]).abs() / scale);
                            assert_eq!(got[(r, c)].to_bits(), got[(c, r)].to_bits());
                        } else {
                            assert_eq!(got[(r, c)], 0.0);
                        }
                    }
                }
                let b: Vec<f64> = (0..model.dof()).map(|_| rnd(&mut seed)).collect();
                let img = t.task_image(&b).unwrap();
                let want_img = &je * (&minv * DVector::from_column_slice(&b));
                let s = want_img.amax().max(1e-300);
                for r in 0..6 {
                    if r < n_e {
                        assert!((img[r] - want_img[r]).abs() <= 1e-12 * s, "J M⁻¹ b [{r}]");
                    } else {
                        assert_eq!(img[r], 0.0);
                    }
                }
            }
        }
    }
    // Measured: 1.1e-15 relative to the largest entry (the explicit inverse has its own error).
    assert!(worst <= 1e-14, "worst relative difference {worst:e}");
    assert!(
        worst > 0.0,
        "the two forms should differ by rounding somewhere"
    );
}

/// Bad arguments are errors naming what is wrong; a non-finite `q` is the mass-matrix error.
#[test]
fn bad_input_is_an_error() {
    let panda = crate::sample_models::panda().unwrap();
    let frame = panda.ee_frame();
    assert!(InverseTaskInertia::new(&panda, frame, 0).is_err());
    assert!(InverseTaskInertia::new(&panda, frame, 7).is_err());
    assert!(InverseTaskInertia::new(&panda, FrameId(10_000), 3).is_err());
    let mut t = InverseTaskInertia::new(&panda, frame, 3).unwrap();
    let mut d = panda.create_data();
    let e = t.update(&panda, &mut d, &[0.0; 6]).unwrap_err().to_string();
    assert!(e.contains('q') && e.contains('7') && e.contains('6'), "{e}");
    let mut q = [0.1; 7];
    q[3] = f64::NAN;
    let e = t.update(&panda, &mut d, &q).unwrap_err().to_string();
    assert!(e.contains("q") && e.contains("NaN"), "{e}");
    // A mass matrix that is not positive definite (validation keeps a model's M(0) definite,
    // so the error is reached through the factor step).
    let e = t
        .factor(&DMatrix::zeros(7, 7), &[0.2, -0.1, 0.0, 0.0, 0.0, 0.0, 0.0])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("not positive definite") && e.contains("0.2"),
        "{e}"
    );
    let tree = tree100();
    let mut dt = tree.create_data();
    let e = t
        .update(&tree, &mut dt, &vec![0.0; tree.dof()])
        .unwrap_err();
    assert!(e.to_string().contains("another model"), "{e}");
    t.update(&panda, &mut d, &[0.1; 7]).unwrap();
    assert!(t
        .task_image(&[0.0; 3])
        .unwrap_err()
        .to_string()
        .contains('b'));
}
