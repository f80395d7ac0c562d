//! Re-sweeps that never block a tick (issue #26): a time-sliced re-sweep gives the in-tick
//! re-sweep's plan bit for bit for any slice size, takes a bounded number of integrator trial steps
//! per call, and allocates nothing; a background re-sweep gives the same plan and its tick-side
//! calls allocate nothing either.

mod common;
use common::*;
use hrc_planner::*;
use nalgebra::SVector;
use std::sync::Arc;

fn planner(ramp: bool) -> OnlinePlanner<6, 2> {
    let model = if ramp { ramp_model() } else { paper_model() };
    let sys: Arc<dyn hrc_model::LtvSystem<6, 2>> = Arc::new(model.system::<6, 2>().unwrap());
    let settings = RiccatiSettings {
        method: Method::Backward,
        ..RiccatiSettings::default()
    };
    let problem = LtvProblem {
        system: sys,
        boundary: paper_boundary(10.0),
    };
    OnlinePlanner::with_capacity(&problem, &settings, 2.0).unwrap()
}

/// Every number of a plan at 401 times and its step statistics, as bits.
fn fingerprint(plan: &Plan<6, 2>) -> Vec<u64> {
    let Horizon { t0, tf } = plan.horizon();
    let mut cur = Cursor::default();
    let mut out = Vec::new();
    for k in 0..=400 {
        let p = plan.eval(t0 + (tf - t0) * k as f64 / 400.0, &mut cur);
        out.extend(p.x.iter().chain(&p.lambda).chain(&p.u).map(|v| v.to_bits()));
    }
    let s = plan.stats();
    out.extend(
        [
            s.backward_steps,
            s.costate_steps,
            s.rejected_steps,
            s.rhs_evals,
        ]
        .map(|n| n as u64),
    );
    out.extend([s.max_condition, plan.cost()].map(f64::to_bits));
    out
}

fn x_now() -> SVector<f64, 6> {
    SVector::from_column_slice(&[-0.3, 0.8, 0.1, -0.2, 0.05, 0.0])
}

fn goal() -> SVector<f64, 6> {
    SVector::from_column_slice(&[0.6, -0.6, 0.0, 0.0, 0.0, 0.0])
}

/// Runs a time-sliced re-sweep to the end: (number of advance calls, the trial steps of each).
fn sliced(op: &mut OnlinePlanner<6, 2>, t: f64, slice: usize) -> (usize, Vec<usize>) {
    assert!(op.begin_resweep_to(t, &x_now(), &goal()).unwrap());
    let (mut calls, mut per_call, mut last) = (0, Vec::new(), 0);
    loop {
        calls += 1;
        let p = op.advance_resweep(slice);
        let trials = op.resweep_trials();
        match p {
            ResweepProgress::Running => {
                per_call.push(trials - last);
                last = trials;
            }
            ResweepProgress::Finished(st) => {
                assert_eq!(st, PlanStatus::Converged);
                return (calls, per_call);
            }
            other => panic!("{other:?}"),
        }
        assert!(calls < 1_000_000, "no end");
    }
}

#[test]
fn a_time_sliced_resweep_is_the_in_tick_resweep_bit_for_bit() {
    for ramp in [false, true] {
        let mut reference = planner(ramp);
        assert!(reference
            .resweep_to(4.0, &x_now(), &goal())
            .unwrap()
            .is_ok());
        let want = fingerprint(reference.plan());
        // The work in Riccati trial steps: a costate trial step counts 1/5.
        let s = reference.plan().stats();
        let (sweep_trials, costate_trials) = (s.backward_steps, s.costate_steps);
        let work = sweep_trials + costate_trials.div_ceil(5);
        assert!(sweep_trials > 20 && costate_trials > 20, "{s:?}");
        for slice in [1, 7, 50, usize::MAX] {
            let mut op = planner(ramp);
            let (calls, per_call) = sliced(&mut op, 4.0, slice);
            assert!(!op.resweep_in_progress());
            assert_eq!(fingerprint(op.plan()), want, "ramp {ramp}, slice {slice}");
            // No call did more than the slice (rejected steps come on top of the accepted ones
            // counted in `work`), and the calls are about the work over the slice.
            assert!(per_call.iter().all(|&n| n <= slice), "{per_call:?}");
            let least = work.div_ceil(slice.min(work));
            assert!(
                calls >= least && calls <= 2 * least + 2,
                "ramp {ramp}, slice {slice}: {calls} calls for {work} steps"
            );
        }
    }
}

#[test]
fn time_sliced_resweeps_allocate_nothing_and_leave_the_plan_until_they_finish() {
    let mut op = planner(true);
    let before = fingerprint(op.plan());
    let (mut calls, mut finished) = (0, 0);
    let info = allocation_counter::measure(|| {
        for k in 0..3 {
            let t = 2.0 + k as f64;
            assert!(op.begin_resweep_to(t, &x_now(), &goal()).unwrap());
            loop {
                calls += 1;
                match op.advance_resweep(20) {
                    ResweepProgress::Running => {}
                    ResweepProgress::Finished(st) => {
                        finished += st.is_ok() as usize;
                        break;
                    }
                    _ => unreachable!(),
                }
            }
        }
    });
    assert_eq!((finished, info.count_total), (3, 0), "{info:?}");
    assert!(calls > 3 * 5, "{calls} calls");
    // Mid-way, the current plan is the old one; after the swap it covers [t_start, tf].
    let mut op = planner(true);
    op.begin_resweep_to(3.0, &x_now(), &goal()).unwrap();
    assert_eq!(op.advance_resweep(5), ResweepProgress::Running);
    assert_eq!(fingerprint(op.plan()), before);
    while op.advance_resweep(5) == ResweepProgress::Running {}
    assert_eq!(op.plan().horizon().t0, 3.0);
    assert_eq!(op.advance_resweep(5), ResweepProgress::Idle);
    // Cancelled: the old plan stays.
    let mut op = planner(true);
    op.begin_resweep_to(3.0, &x_now(), &goal()).unwrap();
    op.advance_resweep(5);
    op.cancel_resweep();
    assert_eq!(op.advance_resweep(5), ResweepProgress::Idle);
    assert_eq!(fingerprint(op.plan()), before);
}

#[test]
fn a_background_resweep_gives_the_same_plan_and_its_tick_side_allocates_nothing() {
    background_resweeps(hrc_planner::BackgroundWake::Notify);
}

/// The same with a polling worker (the tick makes no system call), and a change of `wake` that
/// restarts the worker.
#[test]
fn a_polling_background_worker_gives_the_same_plan() {
    let poll = hrc_planner::BackgroundWake::Poll(std::time::Duration::from_micros(200));
    background_resweeps(poll);
    let mut op = planner(true);
    op.start_background(hrc_planner::BackgroundWake::Notify)
        .unwrap();
    op.start_background(poll).unwrap();
    assert!(op.is_background());
    assert!(op.begin_resweep_to(4.0, &x_now(), &goal()).unwrap());
    let mut polls = 0u64;
    let end = loop {
        match op.advance_resweep(0) {
            ResweepProgress::Running => std::thread::yield_now(),
            other => break other,
        }
        polls += 1;
        // A liveness bound, not a timing (see `background_resweeps`).
        assert!(polls < 1 << 27, "the polling worker never answered");
    };
    assert!(
        matches!(end, ResweepProgress::Finished(PlanStatus::Converged)),
        "{end:?}"
    );
}

fn background_resweeps(wake: hrc_planner::BackgroundWake) {
    let mut reference = planner(true);
    assert!(reference
        .resweep_to(4.0, &x_now(), &goal())
        .unwrap()
        .is_ok());
    let want = fingerprint(reference.plan());
    let mut op = planner(true);
    op.start_background(wake).unwrap();
    assert!(op.is_background());
    for round in 0..3 {
        let (mut polls, mut status) = (0u64, None);
        let info = allocation_counter::measure(|| {
            assert!(op.begin_resweep_to(4.0, &x_now(), &goal()).unwrap());
            // A second start while one is in flight starts nothing.
            if op.resweep_in_progress() {
                assert!(!op.begin_resweep_to(4.0, &x_now(), &goal()).unwrap());
            }
            loop {
                polls += 1;
                match op.advance_resweep(0) {
                    ResweepProgress::Running => std::thread::yield_now(),
                    ResweepProgress::Finished(st) => {
                        status = Some(st);
                        break;
                    }
                    other => panic!("{other:?}"),
                }
                // A liveness bound, not a timing: a re-sweep takes about 10^4 polls here (each a
                // yield), so 2^27 is over 10^4 times that, and a worker that never answers fails the
                // test in seconds instead of hanging it (cargo-mutants found the hang).
                assert!(polls < 1 << 27, "the worker never answered");
            }
        });
        assert_eq!(status, Some(PlanStatus::Converged));
        assert_eq!(info.count_total, 0, "round {round}: {info:?}");
        assert_eq!(fingerprint(op.plan()), want, "round {round}");
    }
    // An in-tick re-sweep while a background one is in flight makes the latter's result stale.
    assert!(op.begin_resweep_to(5.0, &x_now(), &goal()).unwrap());
    assert!(op.resweep_to(6.0, &x_now(), &goal()).unwrap().is_ok());
    for polls in 0.. {
        match op.advance_resweep(0) {
            ResweepProgress::Running => std::thread::yield_now(),
            ResweepProgress::Discarded => break,
            other => panic!("{other:?}"),
        }
        // The same liveness bound as above.
        assert!(polls < 1 << 27, "the worker never answered");
    }
    assert_eq!(op.plan().horizon().t0, 6.0);
    drop(op); // joins the worker
}
