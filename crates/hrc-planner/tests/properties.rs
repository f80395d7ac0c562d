//! Internal consistency: the three methods agree, the feedback law reproduces the open-loop input, the
//! cost identity matches quadrature, and the solver statistics stay in a guarded band.

mod common;
use common::*;
use hrc_planner::*;
use nalgebra::SVector;

#[test]
fn feedback_law_reproduces_the_plan() {
    let plan = backward_paper_plan();
    let mut cur = Cursor::default();
    let mut hint = 0;
    let mut worst = 0.0f64;
    // Up to 0.5 s before the goal: the law's sensitivity to the state grows like (tf − t)^-4 (its
    // condition number), so a state that is off by the integration error (~1e-10) shows up there.
    for k in 0..950 {
        let t = k as f64 * 0.01;
        let p = plan.eval(t, &mut cur);
        let u = plan
            .feedback(t, &p.x, &mut hint, 1e12)
            .expect("well conditioned before tf");
        worst = worst.max((u - p.u).amax());
    }
    eprintln!("feedback vs open loop, t ≤ 9.5 s: {worst:.2e}");
    assert!(worst < 1e-6, "feedback vs open loop: {worst:e}");
    // At tf the law is singular (P_b(tf) = 0) and says so instead of returning garbage.
    let x = plan.eval(10.0, &mut cur).x + SVector::<f64, 6>::from_element(1e-3);
    assert!(plan.feedback(10.0, &x, &mut hint, 1e12).is_none());
}

/// The paper scenario's plan with the backward convention (the one with feedback laws).
fn backward_paper_plan() -> Plan<6, 2> {
    let sys = std::sync::Arc::new(paper_model().system::<6, 2>().unwrap());
    solve(
        &LtvProblem {
            system: sys,
            boundary: paper_boundary(10.0),
        },
        &RiccatiSettings {
            method: Method::Backward,
            ..Default::default()
        },
    )
    .unwrap()
}

/// The online tick keeps one law slot and refills it in place (`feedback_law_into`): whatever the
/// slot held, it then holds what a fresh `feedback_law` gives, and it is emptied where that gives
/// `None` (a condition number above the bound; at `tf`, where `P_b = 0`). Both sides run the same
/// refill, so this checks only that the result does not depend on the slot's previous content;
/// that the law's numbers are right is checked against an independent costate solve
/// (`online::tests::shared_stage_data_give_the_stage_by_stage_ticks_bit_for_bit`, and
/// `the_laws_condition_check_is_plan_feedbacks` below for the bound).
#[test]
fn a_reused_law_slot_holds_what_a_fresh_law_gives() {
    let plan = backward_paper_plan();
    let (mut slot, mut h_slot, mut h_fresh) = (None, 0, 0);
    let (mut some, mut none) = (0, 0);
    for k in 0..=1000 {
        let t = k as f64 * 0.01;
        // 1.0 rejects every law (a condition number is ≥ 1); the others keep it before tf.
        for max_condition in [1e12, 1.0, f64::INFINITY, 1e6] {
            plan.feedback_law_into(t, &mut h_slot, max_condition, &mut slot);
            let fresh = plan.feedback_law(t, &mut h_fresh, max_condition);
            // Debug prints every number to the last bit.
            assert_eq!(
                format!("{slot:?}"),
                format!("{fresh:?}"),
                "t = {t}, {max_condition}"
            );
            if slot.is_some() {
                some += 1;
            } else {
                none += 1;
            }
        }
    }
    assert!(some > 2000 && none > 1000, "{some} laws, {none} none");
}

/// The law's condition check (in `feedback_law`, and `FeedbackLaw::is_within` on a law taken
/// unchecked) accepts and rejects exactly where `Plan::feedback` does, which computes the
/// condition number on its own (`solve_lambda`): at every time up to `tf` and for bounds that the
/// condition number crosses as `P_b` vanishes towards `tf`.
#[test]
fn the_laws_condition_check_is_plan_feedbacks() {
    let plan = backward_paper_plan();
    let x = SVector::<f64, 6>::from_element(0.1);
    let (mut h1, mut h2, mut h3) = (0, 0, 0);
    let (mut accepted, mut rejected) = ([0; 5], [0; 5]);
    for k in 0..=2000 {
        let t = k as f64 * 0.005;
        for (b, max_condition) in [1e3, 1e5, 1e7, 1e9, 1e11].into_iter().enumerate() {
            let want = plan.feedback(t, &x, &mut h1, max_condition).is_some();
            let law = plan.feedback_law(t, &mut h2, max_condition).is_some();
            let unchecked = plan.feedback_law(t, &mut h3, f64::INFINITY);
            let within = unchecked.is_some_and(|l| l.is_within(max_condition));
            assert_eq!(
                (law, within),
                (want, want),
                "t = {t}, bound {max_condition:e}"
            );
            if want {
                accepted[b] += 1;
            } else {
                rejected[b] += 1;
            }
        }
    }
    // Each bound is crossed: some times pass it and some do not.
    for b in 0..5 {
        assert!(
            accepted[b] > 100 && rejected[b] > 0,
            "{accepted:?} {rejected:?}"
        );
    }
}

#[test]
fn cost_identity_matches_quadrature() {
    let plan = paper_plan(Method::Forward);
    let q = match &plan {
        AnyPlan::Planar(p) => p.cost_quadrature(20_000),
        _ => unreachable!(),
    };
    assert!(
        (q - plan.cost()).abs() / plan.cost() < 1e-8,
        "{q} vs {}",
        plan.cost()
    );
}

/// An `n_e`-dimensional task with identity-shaped impedance, human and cost matrices.
fn identity_task_model(n_e: usize) -> hrc_model::InteractionModel {
    use hrc_model::{Cost, Human, Impedance, InteractionModel, MatrixSchedule};
    use nalgebra::DMatrix;
    let id = |s: f64| MatrixSchedule::constant(DMatrix::identity(n_e, n_e) * s);
    InteractionModel::new(
        n_e,
        Impedance {
            M: id(2.0),
            B: id(10.0),
            K: id(1.0),
        },
        Human {
            Kd: id(10.0),
            Kp: id(2.0),
            ke: id(1.0),
        },
        Cost {
            Q: MatrixSchedule::constant(DMatrix::identity(3 * n_e, 3 * n_e)),
            R: id(1.0),
            S: None,
        },
    )
    .unwrap()
}

#[test]
fn one_and_three_dimensional_tasks() {
    use hrc_model::Boundary;
    use nalgebra::DVector;
    for n_e in [1usize, 3] {
        let model = identity_task_model(n_e);
        let mut xf = DVector::zeros(3 * n_e);
        xf[0] = 0.3;
        let bd = Boundary {
            t0: 0.0,
            tf: 4.0,
            x0: DVector::zeros(3 * n_e),
            xf,
            free_terminal: vec![false; 3 * n_e],
        };
        let plan = plan_interaction(&model, &bd, &RiccatiSettings::default()).unwrap();
        assert_eq!(plan.task_dim(), n_e);
        assert!(plan.status().is_ok());
        assert!(plan.stats().endpoint_error_goal < 1e-9);
        // Symmetric axes: in 3-D the y and z components stay at zero.
        let x = plan.eval(2.0).x;
        for i in 1..n_e {
            assert!(x[i].abs() < 1e-12);
        }
    }
}

#[test]
fn task_point_is_consistent_with_the_state() {
    let plan = paper_plan(Method::Forward);
    // ẋ from task_point agrees with a central difference of x; ẍ with a difference of ẋ.
    let h = 1e-5;
    for t in [0.5, 3.0, 7.5] {
        let p = plan.task_point(t);
        let (a, b) = (plan.task_point(t - h), plan.task_point(t + h));
        let v_fd = (&b.x - &a.x) / (2.0 * h);
        let a_fd = (&b.xd - &a.xd) / (2.0 * h);
        assert!((&p.xd - v_fd).amax() < 1e-6);
        assert!((&p.xdd - a_fd).amax() < 1e-5);
    }
}

#[test]
fn solver_statistics_stay_in_band() {
    // Guards against a silent change to the integrator or its tolerances (STYLE §10).
    let plan = paper_plan(Method::Forward);
    let st = plan.stats();
    eprintln!("{st:?}");
    assert_eq!(st.backward_steps, 0);
    assert!(
        (200..=330).contains(&st.forward_steps),
        "forward steps {}",
        st.forward_steps
    );
    assert!(
        (330..=500).contains(&st.costate_steps),
        "costate steps {}",
        st.costate_steps
    );
    assert!(st.rejected_steps <= 10);
    assert!(
        st.max_condition > 1.0 && st.max_condition < 1e4,
        "cond {}",
        st.max_condition
    );
    assert!(st.endpoint_error_goal < 1e-12 && st.endpoint_error_start < 1e-9);
    let back = plan_interaction(
        &paper_model(),
        &paper_boundary(10.0),
        &RiccatiSettings {
            method: Method::Backward,
            ..Default::default()
        },
    )
    .unwrap();
    let st = back.stats();
    assert!(
        (200..=330).contains(&st.backward_steps),
        "backward steps {}",
        st.backward_steps
    );
    assert!(
        (330..=500).contains(&st.costate_steps),
        "costate steps {}",
        st.costate_steps
    );
    assert!(st.endpoint_error_goal < 1e-9 && st.endpoint_error_start < 1e-12);
    let two = plan_interaction(
        &paper_model(),
        &paper_boundary(10.0),
        &RiccatiSettings {
            method: Method::TwoSweep,
            ..Default::default()
        },
    )
    .unwrap();
    let st = two.stats();
    assert!(
        (200..=330).contains(&st.forward_steps),
        "forward steps {}",
        st.forward_steps
    );
    assert!(
        (200..=330).contains(&st.backward_steps),
        "backward steps {}",
        st.backward_steps
    );
    assert!(
        st.max_condition > 1.0 && st.max_condition < 1e5,
        "cond {}",
        st.max_condition
    );
}

/// `AnyPlan::sample` (its loop runs in the AVX2 copy of the runtime dispatch where the CPU has it)
/// gives `AnyPlan::sample_row`'s rows (the baseline build's `Plan::eval`) bit for bit: for each
/// method, on the paper plan and on one- and three-dimensional tasks with a free terminal
/// velocity (the swapped blocks).
#[test]
fn sampled_rows_are_the_evaluated_rows_bit_for_bit() {
    use nalgebra::DVector;
    let task = |n_e: usize| {
        let model = identity_task_model(n_e);
        let mut bd = paper_boundary(4.0);
        bd.x0 = DVector::from_fn(3 * n_e, |i, _| 0.1 * i as f64);
        bd.xf = DVector::zeros(3 * n_e);
        bd.xf[0] = 0.3;
        bd.free_terminal = (0..3 * n_e).map(|i| (n_e..2 * n_e).contains(&i)).collect();
        (model, bd)
    };
    let mut cases = vec![(paper_model(), paper_boundary(10.0))];
    cases.extend([1, 3].map(task));
    let mut compared = 0;
    for (model, bd) in &cases {
        for method in [Method::Forward, Method::Backward, Method::TwoSweep] {
            let settings = RiccatiSettings {
                method,
                ..RiccatiSettings::default()
            };
            let plan = plan_interaction(model, bd, &settings).unwrap();
            assert!(plan.status().is_ok(), "{method:?}");
            let ts = time_grid(bd.t0, bd.tf, 1e-3).unwrap();
            let rows = plan.sample(&ts);
            let width = 4 * plan.task_dim();
            let mut row = vec![0.0; width];
            let mut cur = Cursor::default();
            for (t, want) in ts.iter().zip(rows.chunks_exact(width)) {
                plan.sample_row(*t, &mut cur, &mut row);
                let bits = |r: &[f64]| r.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(&row),
                    bits(want),
                    "{method:?}, n_e {}, t {t}",
                    plan.task_dim()
                );
                compared += 1;
            }
        }
    }
    assert_eq!(compared, 3 * (10_001 + 2 * 4_001));
}
