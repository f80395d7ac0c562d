//! The generated scaling models (`fixtures/robot/scaling`, issue #29 item 2) parse with the DOF
//! their names say and their dynamics are consistent: ABA inverts RNEA and `M q̈ + h = τ`.

use hrc_robot::{aba, crba, nonlinear_effects, rnea, RobotModel};

#[test]
fn scaling_models_have_their_dof_and_consistent_dynamics() {
    for kind in ["chain", "branch"] {
        for n in [7usize, 15, 30, 45, 60] {
            let path = format!(
                "{}/../../fixtures/robot/scaling/urdf/{kind}{n}.urdf",
                env!("CARGO_MANIFEST_DIR")
            );
            let m = RobotModel::from_urdf_file(&path).unwrap();
            assert_eq!(m.dof(), n, "{path}");
            assert_eq!(m.is_chain(), kind == "chain", "{path}");
            let mut d = m.create_data();
            let q: Vec<f64> = (0..n).map(|i| 0.3 * (0.7 * i as f64).sin()).collect();
            let dq: Vec<f64> = (0..n).map(|i| 0.5 * (1.3 * i as f64).cos()).collect();
            let ddq: Vec<f64> = (0..n).map(|i| (0.9 * i as f64).cos()).collect();
            let tau = rnea(&m, &mut d, &q, &dq, &ddq).unwrap().clone();
            let back = aba(&m, &mut d, &q, &dq, tau.as_slice()).unwrap().clone();
            let scale = tau.amax().max(1.0);
            for i in 0..n {
                assert!(
                    (back[i] - ddq[i]).abs() < 1e-8,
                    "{kind}{n}: ddq[{i}] {}",
                    back[i]
                );
            }
            let h = nonlinear_effects(&m, &mut d, &q, &dq).unwrap().clone();
            let mass = crba(&m, &mut d, &q).unwrap().clone();
            let r = &mass * nalgebra::DVector::from_column_slice(&ddq) + h - &tau;
            assert!(
                r.amax() < 1e-11 * scale,
                "{kind}{n}: |M ddq + h - tau| = {}",
                r.amax()
            );
            assert_eq!(mass, mass.transpose(), "{kind}{n}: M symmetric");
        }
    }
}

fn scaling_model(kind: &str, n: usize) -> RobotModel {
    let path = format!(
        "{}/../../fixtures/robot/scaling/urdf/{kind}{n}.urdf",
        env!("CARGO_MANIFEST_DIR")
    );
    RobotModel::from_urdf_file(&path).unwrap()
}

/// `j` is `k` or one of its ancestors.
fn supports(m: &RobotModel, j: usize, mut k: usize) -> bool {
    loop {
        if k == j {
            return true;
        }
        match m.parent(k) {
            Some(p) => k = p,
            None => return false,
        }
    }
}

/// The 33-DOF tree of `tree101.urdf` (36 joints) with its last three joints locked at 0.3 rad:
/// a tree of `tree100.urdf`'s DOF with other parents.
fn tree101_locked_to_33() -> RobotModel {
    let m = RobotModel::from_urdf_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/robot/trees/urdf/tree101.urdf"
    ))
    .unwrap();
    let names = m.joint_names();
    let locks: Vec<_> = names[names.len() - 3..]
        .iter()
        .map(|name| hrc_robot::LockedJoint {
            name: name.clone(),
            value: 0.3,
        })
        .collect();
    m.lock_joints(&locks).unwrap().model
}

/// CRBA writes only the entries on the support paths and keeps the others zero from creation
/// (`RobotData::mass`): buffers shared by a chain and a branched tree of the same DOF, and by two
/// trees of the same DOF, give every call the bits of fresh buffers, with each tree's entries off
/// its support paths exactly zero.
#[test]
fn crba_on_buffers_shared_across_topologies_is_crba_on_fresh_buffers() {
    let tree100 = RobotModel::from_urdf_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/robot/trees/urdf/tree100.urdf"
    ))
    .unwrap();
    let tree101 = tree101_locked_to_33();
    let (chain, branch) = (scaling_model("chain", 15), scaling_model("branch", 15));
    assert_eq!(tree101.dof(), 33);
    assert!(!branch.is_chain() && chain.is_chain() && !tree101.is_chain());
    let parents = |m: &RobotModel| (0..m.dof()).map(|i| m.parent(i)).collect::<Vec<_>>();
    assert_ne!(parents(&tree100), parents(&tree101));
    let bits = |m: &nalgebra::DMatrix<f64>| m.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    let sequences = [
        vec![&branch, &chain, &branch, &branch, &chain, &branch],
        vec![&tree100, &tree101, &tree101, &tree100, &tree101],
    ];
    for sequence in sequences {
        let n = sequence[0].dof();
        let mut shared = sequence[0].create_data();
        assert_eq!(shared.dof(), n);
        for (step, model) in sequence.into_iter().enumerate() {
            let q: Vec<f64> = (0..n)
                .map(|i| 1.1 * (0.7 * i as f64 + step as f64).sin())
                .collect();
            let mut fresh = model.create_data();
            let want = bits(crba(model, &mut fresh, &q).unwrap());
            let got = crba(model, &mut shared, &q).unwrap();
            assert_eq!(bits(got), want, "{n} DOF, step {step}");
            let mut zeros = 0;
            for j in 0..n {
                for k in 0..n {
                    if !supports(model, j, k) && !supports(model, k, j) {
                        assert_eq!(
                            got[(j, k)].to_bits(),
                            0,
                            "{n} DOF, step {step}: M[{j}, {k}]"
                        );
                        zeros += 1;
                    }
                }
            }
            assert_eq!(
                zeros > 0,
                !model.is_chain(),
                "{n} DOF, step {step}: {zeros} zeros"
            );
            assert_eq!(
                bits(shared.mass()),
                want,
                "{n} DOF, step {step}: RobotData::mass"
            );
        }
    }
}
