//! Numeric damped-least-squares IK.

use hrc_robot::*;
use proptest::prelude::*;

fn random_q(model: &RobotModel, u: &[f64]) -> Vec<f64> {
    (0..model.dof())
        .map(|i| {
            let (a, b) = (model.lower_limits()[i], model.upper_limits()[i]);
            a + (b - a) * (0.05 + 0.9 * u[i])
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn panda_ik_reaches_fk_targets(u in prop::collection::vec(0.0f64..1.0, 7), du in prop::collection::vec(-0.3f64..0.3, 7)) {
        let model = sample_models::panda().unwrap();
        let mut data = model.create_data();
        let ee = model.ee_frame();
        let q_true = random_q(&model, &u);
        let target = frame_position(&model, &mut data, &q_true, ee).unwrap();
        let q0: Vec<f64> = q_true.iter().zip(&du).map(|(a, b)| a + b).collect();
        let s = IkSettings::default();
        let sol = ik_position(&model, &mut data, ee, target.as_slice(), &q0, &s).unwrap();
        prop_assert_eq!(sol.status, IkStatus::Converged, "residual {}", sol.residual);
        let p = frame_position(&model, &mut data, sol.q.as_slice(), ee).unwrap();
        prop_assert!((p - target).norm() <= 1e-9);
        for i in 0..7 {
            prop_assert!(sol.q[i] >= model.lower_limits()[i] && sol.q[i] <= model.upper_limits()[i]);
        }
    }

    #[test]
    fn planar2_numeric_ik_matches_analytic(q1 in -3.0f64..3.0, q2 in 0.2f64..2.9) {
        let model = load_robot("planar2").unwrap();
        let mut data = model.create_data();
        let p2 = Planar2::new(Planar2Params::default()).unwrap();
        let x = p2.forward_kinematics(&nalgebra::Vector2::new(q1, q2));
        let sol = ik_position(&model, &mut data, model.ee_frame(), x.as_slice(), &[q1 + 0.2, q2 - 0.15], &IkSettings::default()).unwrap();
        prop_assert_eq!(sol.status, IkStatus::Converged);
        let qa = p2.inverse_kinematics(&x, ElbowBranch::Down).unwrap();
        prop_assert!((sol.q[1] - qa[1]).abs() < 1e-6);
    }
}

#[test]
fn panda_ik_path_is_continuous() {
    let model = sample_models::panda().unwrap();
    let mut data = model.create_data();
    let ee = model.ee_frame();
    let q0 = [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8];
    let p0 = frame_position(&model, &mut data, &q0, ee).unwrap();
    // A 10 cm circle in a vertical plane, 200 points.
    let targets: Vec<[f64; 3]> = (0..=200)
        .map(|k| {
            let a = k as f64 / 200.0 * std::f64::consts::TAU;
            [p0.x + 0.1 * (a.cos() - 1.0), p0.y + 0.1 * a.sin(), p0.z]
        })
        .collect();
    let path = ik_path(&model, &mut data, ee, &targets, &q0, &IkSettings::default()).unwrap();
    println!(
        "panda ik_path: max joint jump {:.4} rad, max iterations {}",
        path.max_joint_jump,
        path.iterations.iter().max().unwrap()
    );
    assert!(path.max_joint_jump < 0.05, "jump {}", path.max_joint_jump);
    let qs = path.ensure_converged().unwrap();
    assert_eq!(qs.len(), targets.len());
}

#[test]
fn unreachable_numeric_target_is_status_then_error() {
    let model = sample_models::panda().unwrap();
    let mut data = model.create_data();
    let ee = model.ee_frame();
    let s = IkSettings {
        max_iterations: 50,
        ..Default::default()
    };
    let sol = ik_position(
        &model,
        &mut data,
        ee,
        &[5.0, 0.0, 0.5],
        &[0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0],
        &s,
    )
    .unwrap();
    assert_ne!(sol.status, IkStatus::Converged);
    assert!(sol.q.iter().all(|v| v.is_finite()));
    assert!(sol.residual > 3.0);
    let err = sol.ensure_converged(s.tolerance).unwrap_err();
    assert!(matches!(err, RobotError::IkNotConverged { index: 0, .. }));
    assert!(err.to_string().contains("residual"), "{err}");
    let path = ik_path(
        &model,
        &mut data,
        ee,
        &[[0.3, 0.0, 0.5], [5.0, 0.0, 0.5]],
        &[0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0],
        &s,
    )
    .unwrap();
    let err = path.ensure_converged().unwrap_err();
    assert!(
        matches!(err, RobotError::IkNotConverged { index: 1, .. }),
        "{err}"
    );
}
