//! The reference stage and the simulator's input checks.

mod common;
use common::*;
use hrc_control::ControllerSettings;
use hrc_robot::{ElbowBranch, Planar2, Planar2Params};
use hrc_sim::*;
use nalgebra::Vector2;

#[test]
fn reference_is_consistent_with_the_plan() {
    let plan = paper_plan(10.0);
    let r = robot();
    let dt = 1e-3;
    let tr = JointTrajectory::build(
        &plan,
        &r,
        ElbowBranch::Down,
        dt,
        10_001,
        0.05,
        0.05,
        &[],
        &[],
    )
    .unwrap();
    assert!(tr.stats.analytic_ik);
    assert_eq!(tr.stats.damped_samples, 0);
    assert!(tr.stats.max_joint_step < 0.01, "{:?}", tr.stats);
    let arm = Planar2::new(Planar2Params::default()).unwrap();
    for k in (1..10_000).step_by(97) {
        let q = Vector2::new(tr.q_d[2 * k], tr.q_d[2 * k + 1]);
        let v = Vector2::new(tr.qd_d[2 * k], tr.qd_d[2 * k + 1]);
        let a = Vector2::new(tr.qdd_d[2 * k], tr.qdd_d[2 * k + 1]);
        let tp = plan.task_point(k as f64 * dt);
        // x(q_d) = x*, J q̇_d = ẋ*, J q̈_d + J̇ q̇_d = ẍ*.
        assert!((arm.forward_kinematics(&q) - Vector2::new(tp.x[0], tp.x[1])).norm() < 1e-12);
        assert!((arm.jacobian(&q) * v - Vector2::new(tp.xd[0], tp.xd[1])).norm() < 1e-10);
        assert!(
            (arm.jacobian(&q) * a + arm.jdot_qdot(&q, &v) - Vector2::new(tp.xdd[0], tp.xdd[1]))
                .norm()
                < 1e-9
        );
        // Check only (not used by the code): central differences of the analytic q_d, q̇_d.
        for i in 0..2 {
            let fd_v = (tr.q_d[2 * (k + 1) + i] - tr.q_d[2 * (k - 1) + i]) / (2.0 * dt);
            let fd_a = (tr.qd_d[2 * (k + 1) + i] - tr.qd_d[2 * (k - 1) + i]) / (2.0 * dt);
            assert!(
                (fd_v - v[i]).abs() < 1e-4 * (1.0 + v[i].abs()),
                "k {k}: {fd_v} vs {}",
                v[i]
            );
            assert!(
                (fd_a - a[i]).abs() < 1e-3 * (1.0 + a[i].abs()),
                "k {k}: {fd_a} vs {}",
                a[i]
            );
        }
    }
    // The other branch mirrors the elbow.
    let up =
        JointTrajectory::build(&plan, &r, ElbowBranch::Up, dt, 11, 0.05, 0.05, &[], &[]).unwrap();
    assert!(up.q_d[1] < 0.0 && tr.q_d[1] > 0.0);
    // Holding the goal after tf.
    let long = JointTrajectory::build(&plan, &r, ElbowBranch::Down, 0.5, 41, 0.05, 0.05, &[], &[])
        .unwrap();
    assert_eq!(&long.qd_d[2 * 40..], &[0.0, 0.0]);
    assert!((long.q_d[2 * 40] - long.q_d[2 * 20]).abs() < 1e-12);
}

#[test]
fn payload_changes_the_plant_only() {
    let r = robot();
    let p = perturbed_model(&r, 3.0, &[1.3, 1.0]).unwrap();
    let params = planar2_params_of(&p).expect("still a planar arm");
    assert!((params.m1 - 6.5).abs() < 1e-12 && (params.m2 - 8.0).abs() < 1e-12);
    assert!((params.lc2 - (5.0 * 0.5 + 3.0 * 1.0) / 8.0).abs() < 1e-12);
    assert!(Plant::new(&p).is_closed_form());
    assert!(!Plant::new(&hrc_robot::load_robot("panda").unwrap()).is_closed_form());
}

#[test]
fn bad_sim_settings_name_the_field() {
    let plan = paper_plan(2.0);
    let cases: Vec<(SimSettings, &str)> = vec![
        (
            SimSettings {
                dt: 0.0,
                ..Default::default()
            },
            "sim.dt",
        ),
        (
            SimSettings {
                dt: f64::NAN,
                ..Default::default()
            },
            "sim.dt",
        ),
        (
            SimSettings {
                controller_rate_hz: 0.0,
                ..Default::default()
            },
            "sim.controller_rate_hz",
        ),
        (
            SimSettings {
                controller_rate_hz: 700.0,
                ..Default::default()
            },
            "sim.controller_rate_hz",
        ),
        (
            SimSettings {
                controller_rate_hz: 2000.0,
                ..Default::default()
            },
            "sim.controller_rate_hz",
        ),
        (
            SimSettings {
                q0: vec![f64::NAN, 0.0],
                ..Default::default()
            },
            "sim.q0[0]",
        ),
        (
            SimSettings {
                q0: vec![0.0],
                ..Default::default()
            },
            "sim.q0",
        ),
        (
            SimSettings {
                qd0: vec![0.0; 3],
                ..Default::default()
            },
            "sim.qd0",
        ),
        (
            SimSettings {
                duration: Some(-1.0),
                ..Default::default()
            },
            "sim.duration",
        ),
        (
            SimSettings {
                payload_kg: -1.0,
                ..Default::default()
            },
            "sim.payload_kg",
        ),
        (
            SimSettings {
                link_mass_scale: vec![1.0, 0.0],
                ..Default::default()
            },
            "sim.link_mass_scale[1]",
        ),
        (
            SimSettings {
                link_mass_scale: vec![1.0],
                ..Default::default()
            },
            "sim.link_mass_scale",
        ),
        (
            SimSettings {
                singular_threshold: 0.0,
                ..Default::default()
            },
            "sim.singular_threshold",
        ),
        (
            SimSettings {
                max_damping: -1.0,
                ..Default::default()
            },
            "sim.max_damping",
        ),
    ];
    let r = robot();
    for (ss, field) in cases {
        let mut c =
            hrc_control::build_controller(&ControllerSettings::default(), &r, 1e-3).unwrap();
        let err = run_closed_loop(&plan, &r, &r, c.as_mut(), &ss)
            .err()
            .unwrap_or_else(|| panic!("{field} accepted"))
            .to_string();
        assert!(err.contains(field), "expected `{field}` in: {err}");
    }
    // A controller for another robot.
    let panda = hrc_robot::load_robot("panda").unwrap();
    let mut c =
        hrc_control::build_controller(&ControllerSettings::default(), &panda, 1e-3).unwrap();
    let err = run_closed_loop(&plan, &r, &r, c.as_mut(), &SimSettings::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("controller dof"), "{err}");
    // Serde: defaults, unknown fields.
    let s: SimSettings = serde_json::from_str(r#"{"payload_kg": 3.0, "elbow": "up"}"#).unwrap();
    assert_eq!(
        (s.payload_kg, s.elbow, s.dt, s.q0.clone()),
        (3.0, ElbowBranch::Up, 1e-3, vec![0.5, 1.0])
    );
    let err = serde_json::from_str::<SimSettings>(r#"{"dtt": 1.0}"#)
        .unwrap_err()
        .to_string();
    assert!(err.contains("dtt"), "{err}");
}

#[test]
fn general_plant_path_matches_closed_form() {
    // The same arm through the general ABA (a model the closed-form detector rejects: a tiny
    // off-plane inertia is irrelevant to planar motion but we force the general path by
    // comparing Plant outputs directly).
    let r = robot();
    let mut closed = Plant::new(&r);
    assert!(closed.is_closed_form());
    let mut data = r.create_data();
    let (q, v, tau, f) = ([0.3, 1.1], [0.4, -0.7], [3.0, -2.0], [1.5, -0.5]);
    let mut a = [0.0; 2];
    closed.acceleration(&q, &v, &tau, &f, &mut a);
    let g = hrc_robot::forward_dynamics_with_force(&r, &mut data, &q, &v, &tau, r.ee_frame(), &f)
        .unwrap();
    assert!((a[0] - g[0]).abs() < 1e-10 && (a[1] - g[1]).abs() < 1e-10);
}
