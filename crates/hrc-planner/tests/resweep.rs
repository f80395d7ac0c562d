//! The allocation-free re-sweep (issue #15): the same numbers as a fresh solve, no allocation, and a
//! re-sweep beyond the reserved capacity that keeps the current plan.

mod common;
use common::*;
use hrc_planner::*;
use nalgebra::{DVector, SVector};
use std::sync::Arc;

fn settings() -> RiccatiSettings {
    RiccatiSettings {
        method: Method::Backward,
        ..RiccatiSettings::default()
    }
}

/// An online planner on the paper model (`ramp = false`) or the time-varying ramp model.
fn planner(ramp: bool, factor: f64) -> (OnlinePlanner<6, 2>, Arc<dyn hrc_model::LtvSystem<6, 2>>) {
    let model = if ramp { ramp_model() } else { paper_model() };
    let sys: Arc<dyn hrc_model::LtvSystem<6, 2>> = Arc::new(model.system::<6, 2>().unwrap());
    let p = OnlinePlanner::with_capacity(
        &LtvProblem {
            system: sys.clone(),
            boundary: paper_boundary(10.0),
        },
        &settings(),
        factor,
    )
    .unwrap();
    (p, sys)
}

/// Every number a plan exposes, at 401 times and in its statistics (except the wall time), as bits.
fn fingerprint(plan: &Plan<6, 2>) -> Vec<u64> {
    let hrc_planner::Horizon { t0, tf } = plan.horizon();
    let mut out = Vec::new();
    let mut cur = Cursor::default();
    for k in 0..=400 {
        let p = plan.eval(t0 + (tf - t0) * k as f64 / 400.0, &mut cur);
        out.extend(p.x.iter().chain(&p.lambda).chain(&p.u).map(|v| v.to_bits()));
    }
    let s = plan.stats();
    out.extend(
        [
            s.forward_steps,
            s.backward_steps,
            s.costate_steps,
            s.rejected_steps,
            s.rhs_evals,
        ]
        .map(|n| n as u64),
    );
    out.extend(
        [
            s.max_condition,
            s.endpoint_error_start,
            s.endpoint_error_goal,
            s.free_costate_max,
            plan.cost(),
        ]
        .map(f64::to_bits),
    );
    out
}

#[test]
fn a_resweep_is_bit_identical_to_a_fresh_solve() {
    for ramp in [false, true] {
        let (mut op, sys) = planner(ramp, 2.0);
        let x = SVector::<f64, 6>::from_column_slice(&[-0.3, 0.8, 0.1, -0.2, 0.05, 0.0]);
        let xf = SVector::<f64, 6>::from_column_slice(&[0.6, -0.6, 0.0, 0.0, 0.0, 0.0]);
        for (k, t) in [4.0, 2.5, 7.0].into_iter().enumerate() {
            let st = if k == 1 {
                let mut bd = paper_boundary(10.0);
                bd.xf = DVector::from_column_slice(xf.as_slice());
                op.resweep(t, &x, &bd, None).unwrap()
            } else {
                op.resweep_to(t, &x, &xf).unwrap()
            };
            assert_eq!(st, PlanStatus::Converged);
            let fresh = solve(
                &LtvProblem {
                    system: sys.clone(),
                    boundary: hrc_model::Boundary {
                        t0: t,
                        x0: DVector::from_column_slice(x.as_slice()),
                        xf: DVector::from_column_slice(xf.as_slice()),
                        ..paper_boundary(10.0)
                    },
                },
                &settings(),
            )
            .unwrap();
            assert_eq!(
                op.plan().horizon(),
                hrc_planner::Horizon { t0: t, tf: 10.0 }
            );
            assert_eq!(op.plan().boundary(), fresh.boundary());
            assert_eq!(
                fingerprint(op.plan()),
                fingerprint(&fresh),
                "ramp {ramp}, t = {t}"
            );
        }
        // solve_into, the public form of the same path, agrees too (into a plan of another method).
        let mut other = solve(
            &LtvProblem {
                system: sys.clone(),
                boundary: paper_boundary(10.0),
            },
            &RiccatiSettings::default(),
        )
        .unwrap();
        let problem = LtvProblem {
            system: sys.clone(),
            boundary: op.plan().boundary().clone(),
        };
        let st = solve_into(&mut other, &problem, &settings(), None).unwrap();
        assert_eq!(st, PlanStatus::Converged);
        assert_eq!(fingerprint(&other), fingerprint(op.plan()));
    }
}

#[test]
fn resweeps_do_not_allocate() {
    for ramp in [false, true] {
        let (mut op, sys) = planner(ramp, 2.0);
        let x = SVector::<f64, 6>::from_column_slice(&[-0.3, 0.8, 0.1, -0.2, 0.05, 0.0]);
        let mut bd = paper_boundary(10.0);
        let mut n = 0;
        let info = allocation_counter::measure(|| {
            for k in 0..20 {
                let t = 1.0 + 0.4 * k as f64;
                let xf = SVector::<f64, 6>::from_column_slice(&[
                    0.6 + 0.01 * k as f64,
                    -0.6,
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                ]);
                n += op.resweep_to(t, &x, &xf).unwrap().is_ok() as usize;
                bd.xf[0] = 0.7;
                n += op.resweep(t, &x, &bd, Some(sys.clone())).unwrap().is_ok() as usize;
                let _ = op.tick(t + 0.1, &x, 1e-3);
            }
        });
        assert_eq!(n, 40);
        assert_eq!(info.count_total, 0, "ramp {ramp}: {info:?}");
    }
}

#[test]
fn a_resweep_beyond_the_capacity_keeps_the_current_plan() {
    let (mut op, _) = planner(true, 1.0);
    let cap = op.capacity();
    let n0 = op
        .plan()
        .stats()
        .backward_steps
        .max(op.plan().stats().costate_steps);
    assert_eq!(cap, n0);
    let x = SVector::<f64, 6>::from_column_slice(&[-0.3, 0.8, 0.1, -0.2, 0.05, 0.0]);
    let xf = SVector::<f64, 6>::from_column_slice(&[0.6, -0.6, 0.0, 0.0, 0.0, 0.0]);
    assert!(op.resweep_to(3.0, &x, &xf).unwrap().is_ok());
    let before = fingerprint(op.plan());
    // Starting 20 s before t0 (a 30 s horizon) needs about 3× the steps of the initial 10 s plan.
    let info = allocation_counter::measure(|| {
        assert_eq!(
            op.resweep_to(-20.0, &x, &xf).unwrap(),
            PlanStatus::CapacityExceeded
        );
    });
    assert_eq!(info.count_total, 0);
    assert_eq!(fingerprint(op.plan()), before);
    assert_eq!(
        op.plan().horizon(),
        hrc_planner::Horizon { t0: 3.0, tf: 10.0 }
    );
    // Bad input is an error, and the plan stays as well.
    let bad = SVector::<f64, 6>::from_element(f64::NAN);
    assert!(op.resweep_to(4.0, &bad, &xf).is_err());
    assert!(op.resweep_to(11.0, &x, &xf).is_err());
    assert_eq!(fingerprint(op.plan()), before);
    // The factor is checked.
    for f in [0.5, f64::NAN, f64::INFINITY] {
        let e = OnlinePlanner::<6, 2>::with_capacity(
            &LtvProblem {
                system: Arc::new(paper_model().system::<6, 2>().unwrap()),
                boundary: paper_boundary(10.0),
            },
            &settings(),
            f,
        )
        .err()
        .unwrap()
        .to_string();
        assert!(e.contains("resweep_capacity") && e.contains(">= 1"), "{e}");
    }
}

/// The feed-forward blend after a re-sweep: `u` starts from the last input and reaches the new
/// plan's after `resweep_blend_s`; the reference (`next`) and `u_plan` are those without a blend.
#[test]
fn the_input_blend_makes_u_continuous_and_leaves_the_reference_alone() {
    let run = |blend: f64| {
        let (mut op, _) = planner(false, 2.0);
        op.resweep_blend_s = blend;
        let mut x = SVector::<f64, 6>::from_column_slice(&[-0.5, 1.0, 0.0, 0.0, 0.0, 0.0]);
        let xf = SVector::<f64, 6>::from_column_slice(&[0.6, -0.6, 0.0, 0.0, 0.0, 0.0]);
        let mut ticks = Vec::new();
        for k in 0..3000 {
            let t = k as f64 * 1e-3;
            if k == 2000 {
                assert!(op.resweep_to(t, &x, &xf).unwrap().is_ok());
            }
            let tick = op.tick(t, &x, 1e-3);
            x = tick.next;
            ticks.push(tick);
        }
        ticks
    };
    let (plain, blended) = (run(0.0), run(0.05));
    for (a, b) in plain.iter().zip(&blended) {
        assert_eq!((a.next, a.u_plan, a.mode), (b.next, b.u_plan, b.mode));
        assert_eq!(a.u, a.u_plan);
    }
    let jump = |ts: &[Tick<6, 2>]| (ts[2000].u - ts[1999].u).amax();
    let natural = (plain[1999].u - plain[1998].u).amax();
    println!(
        "u step at the re-sweep: {:.3e} plain, {:.3e} blended; natural {natural:.3e}",
        jump(&plain),
        jump(&blended)
    );
    assert!(jump(&plain) > 100.0 * natural);
    assert!(jump(&blended) <= 2.0 * natural, "{}", jump(&blended));
    // Within the blend every step is at most 1.9 |δ| dt / T_b more than the plan's own; after it,
    // u is the plan's.
    let delta = (blended[1999].u - blended[2000].u_plan).amax();
    for k in 2001..2050 {
        let extra = (blended[k].u - blended[k - 1].u).amax()
            - (blended[k].u_plan - blended[k - 1].u_plan).amax();
        assert!(extra <= 1.9 * delta * 1e-3 / 0.05, "k {k}: {extra}");
    }
    assert!(blended[2050..].iter().all(|t| t.u == t.u_plan));
}
