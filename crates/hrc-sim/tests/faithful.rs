//! Faithfulness: the logged τ is the paper's law of the logged signals, and replaying the logged τ
//! through independent forward dynamics reproduces the logged q. Plus the CSV writers.

mod common;
use common::*;
use hrc_control::{ControllerSettings, NeuroAdaptivePid};
use hrc_sim::*;

#[test]
fn logged_torque_is_the_paper_law_and_replay_reproduces_q() {
    let plan = paper_plan(10.0);
    let r = robot();
    let cs = ControllerSettings::default();
    let ss = SimSettings::default();
    let mut ctl = NeuroAdaptivePid::new(&cs, &r, 1e-3).unwrap();
    let res = run_closed_loop(&plan, &r, &r, &mut ctl, &ss).unwrap();
    assert!(res.status.is_ok());
    let s = &res.series;
    assert_eq!(s.len(), 10_001);
    assert_eq!(s.nodes, 20);
    assert!(res.plant_closed_form);
    // 1. τ from the logged e, ė, e_c, θ̂ and the network (eqs. eq_tau1, kappa).
    let mut law = NeuroAdaptivePid::new(&cs, &r, 1e-3).unwrap();
    let mut tau = [0.0; 2];
    let mut worst: f64 = 0.0;
    for k in 0..s.len() {
        let theta = &s.theta[k * 20..(k + 1) * 20];
        let k_r = law.law(
            s.row(&s.e, k),
            s.row(&s.e_dot, k),
            s.row(&s.e_c, k),
            theta,
            &mut tau,
        );
        assert!((k_r - s.k_r[k]).abs() <= 1e-12 * (1.0 + k_r.abs()));
        for i in 0..2 {
            worst = worst.max((tau[i] - s.row(&s.tau, k)[i]).abs() / (1.0 + tau[i].abs()));
        }
        // e_c of eq. eq:E1 from its parts: ∫e rebuilt from the logged e (I_k = h Σ_{j<k} e_j).
    }
    assert!(worst < 1e-12, "τ mismatch {worst}");
    let mut ie = [0.0; 2];
    for k in 0..s.len() {
        for i in 0..2 {
            let ec = 0.2 * s.row(&s.e, k)[i] + 0.01 * ie[i] + s.row(&s.e_dot, k)[i];
            assert!(
                (ec - s.row(&s.e_c, k)[i]).abs() < 1e-12,
                "e_c at sample {k}"
            );
            ie[i] += 1e-3 * s.row(&s.e, k)[i];
        }
    }
    // 2. Replay the logged τ (held over each period) through the general ABA with the plan's
    //    force — an algorithm independent of the simulator's closed-form plant.
    let ref_ = JointTrajectory::build(&plan, &r, 0.5e-3, 20_001, &ReferenceOptions::from_sim(&ss))
        .unwrap();
    let mut data = r.create_data();
    let ee = r.ee_frame();
    let mut f = |q: &[f64], v: &[f64], tau: &[f64], g: usize| -> [f64; 2] {
        let a = hrc_robot::forward_dynamics_with_force(&r, &mut data, q, v, tau, ee, ref_.force(g))
            .unwrap();
        [a[0], a[1]]
    };
    let dt = 1e-3;
    let mut rk4 = |q: [f64; 2], v: [f64; 2], tau: &[f64], g: usize| -> ([f64; 2], [f64; 2]) {
        let a1 = f(&q, &v, tau, g);
        let (q2, v2) = (
            [q[0] + 0.5 * dt * v[0], q[1] + 0.5 * dt * v[1]],
            [v[0] + 0.5 * dt * a1[0], v[1] + 0.5 * dt * a1[1]],
        );
        let a2 = f(&q2, &v2, tau, g + 1);
        let (q3, v3) = (
            [q[0] + 0.5 * dt * v2[0], q[1] + 0.5 * dt * v2[1]],
            [v[0] + 0.5 * dt * a2[0], v[1] + 0.5 * dt * a2[1]],
        );
        let a3 = f(&q3, &v3, tau, g + 1);
        let (q4, v4) = (
            [q[0] + dt * v3[0], q[1] + dt * v3[1]],
            [v[0] + dt * a3[0], v[1] + dt * a3[1]],
        );
        let a4 = f(&q4, &v4, tau, g + 2);
        let mut out = (q, v);
        for i in 0..2 {
            out.0[i] += dt / 6.0 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
            out.1[i] += dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
        }
        out
    };
    let two = |v: &[f64]| [v[0], v[1]];
    // (a) One period at a time from every logged state: no amplification, so tight.
    let mut step_dev: f64 = 0.0;
    for k in 0..s.len() - 1 {
        let (q, v) = rk4(
            two(s.row(&s.q, k)),
            two(s.row(&s.dq, k)),
            s.row(&s.tau, k),
            2 * k,
        );
        for i in 0..2 {
            step_dev = step_dev
                .max((q[i] - s.row(&s.q, k + 1)[i]).abs())
                .max((v[i] - s.row(&s.dq, k + 1)[i]).abs());
        }
    }
    assert!(step_dev <= 1e-9, "one-period replay deviates by {step_dev}");
    // (b) Open loop from q(0) over the whole run. The uncontrolled arm amplifies round-off
    //     (unstable gravity modes), so the bound is checked over the first 5 s (growth ≈ ×60 per second) and reported after.
    let (mut q, mut v) = ([0.5, 1.0], [0.0, 0.0]);
    let mut max_dev: f64 = 0.0;
    let mut dev_at = Vec::new();
    for k in 0..s.len() - 1 {
        (q, v) = rk4(q, v, s.row(&s.tau, k), 2 * k);
        for i in 0..2 {
            max_dev = max_dev.max((q[i] - s.row(&s.q, k + 1)[i]).abs());
        }
        if (k + 1) % 1000 == 0 {
            dev_at.push(max_dev);
        }
        if k + 1 == 5000 {
            assert!(
                max_dev <= 1e-6,
                "open-loop replay deviates by {max_dev} rad within 5 s"
            );
        }
    }
    eprintln!("open-loop replay max deviation at t = 1, 2, … s: {dev_at:?}");
    eprintln!("one-period replay max deviation: {step_dev:e}");
    eprintln!("τ law mismatch {worst:e}");
}

#[test]
fn continuous_mode_and_controller_rate() {
    let plan = paper_plan(10.0);
    let cs = recommended();
    let zoh = run(&plan, &cs, &SimSettings::default());
    let cont = run(
        &plan,
        &cs,
        &SimSettings {
            continuous: true,
            ..Default::default()
        },
    );
    let slow = run(
        &plan,
        &cs,
        &SimSettings {
            controller_rate_hz: 500.0,
            ..Default::default()
        },
    );
    assert!(zoh.status.is_ok() && cont.status.is_ok() && slow.status.is_ok());
    assert_eq!(slow.series.len(), 5001);
    assert_eq!(slow.sample_period, 2e-3);
    // At 1 kHz the hold changes the tracking only a little.
    for i in 0..2 {
        let (a, b) = (zoh.metrics.rms_error[i], cont.metrics.rms_error[i]);
        assert!(
            (a - b).abs() < 0.05 * a.max(1e-3),
            "ZOH {a} vs continuous {b}"
        );
    }
}

/// A duration whose plant steps are not a multiple of the controller's period: the run ends at the
/// last plant step without integrating past the reference (the loop before the one `Simulation`
/// took a step there and indexed past the reference window: a panic).
#[test]
fn a_duration_off_the_controller_grid_ends_at_the_last_step() {
    let plan = paper_plan(2.0);
    let ss = SimSettings {
        controller_rate_hz: 250.0,
        duration: Some(1.0015), // 1002 plant steps, 4 per controller sample
        ..Default::default()
    };
    let res = run(&plan, &recommended(), &ss);
    assert!(res.status.is_ok(), "{:?}", res.status);
    // Samples at k = 0, 4, …, 1000: the last plant step (1002) takes none.
    assert_eq!(res.series.len(), 251);
    assert_eq!(res.series.t[250], 1.0);
}

#[test]
fn tracking_csv_header_and_atomic_write() {
    assert_eq!(
        tracking_header(2).join(","),
        "t,q1,q2,q_ref1,q_ref2,dq1,dq2,dq_ref1,dq_ref2,e1,e2,ec1,ec2,tau1,tau2,kR"
    );
    assert_eq!(tracking_header(3).len(), 1 + 7 * 3 + 1);
    let plan = paper_plan(2.0);
    let res = run(
        &plan,
        &ControllerSettings::default(),
        &SimSettings::default(),
    );
    let text = tracking_csv(&res).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,q1,q2,q_ref1,q_ref2,dq1,dq2,dq_ref1,dq_ref2,e1,e2,ec1,ec2,tau1,tau2,kR"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), res.series.len());
    let k = 1234;
    assert_eq!(rows[k][0], res.series.t[k]);
    assert_eq!(rows[k][1], res.series.q[2 * k]);
    assert_eq!(rows[k][14], res.series.tau[2 * k + 1]);
    assert_eq!(rows[k][15], res.series.k_r[k]);
}

#[test]
fn divergence_stops_with_a_status_and_is_not_written() {
    let plan = paper_plan(10.0);
    // K h / λ_min(M) ≫ 2: the sampled loop is unstable and blows up.
    let cs = ControllerSettings {
        k_rc: 1e6,
        alpha: 0.0,
        ..Default::default()
    };
    let res = run(&plan, &cs, &SimSettings::default());
    let RunStatus::Diverged { t, reason } = &res.status else {
        panic!("expected divergence, got {:?}", res.status)
    };
    assert!(*t < 10.0, "{t} {reason}");
    assert!(res.series.len() < 10_001);
    assert!(res
        .series
        .q
        .iter()
        .chain(&res.series.tau)
        .all(|v| v.is_finite()));
    let err = tracking_csv(&res).unwrap_err().to_string();
    assert!(err.contains("did not complete"), "{err}");
    assert!(res.metrics.status.starts_with("diverged"));
}
