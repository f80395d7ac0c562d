//! `[sim.divergence]` through the facade: a scenario that diverges offline by its joint-velocity
//! bound (time and values those of the unbounded run), the same run's status words in
//! `summary.json`, bad values naming the key, and the old `sim.stop_on_limits` naming its new place.

use hrc::{DivergenceReason, RunOptions, RunStatus, Scenario};

fn paper_with(extra: &str) -> Scenario {
    let src = format!("{}\n{extra}\n", Scenario::paper().source());
    Scenario::from_toml_str(&src, "paper_divergence.toml").unwrap()
}

#[test]
fn the_paper_run_diverges_offline_where_a_joint_first_passes_the_velocity_bound() {
    let free = hrc::run(&Scenario::paper(), &RunOptions::default()).unwrap();
    let cl = free.closed_loop.as_ref().unwrap();
    let s = &cl.result.series;
    assert!(cl.result.status.is_ok());
    let sched = cl.result.schedule;
    assert_eq!((sched.decimation, sched.samples()), (1, s.len()));
    let speed = |k: usize| s.row(&s.dq, k).iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let peak = (0..s.len()).map(speed).fold(0.0, f64::max);
    let bound = 0.5 * peak;
    // Checked after each plant step (= each sample here): the first sample k ≥ 1 beyond it.
    let k = (1..s.len()).find(|&k| speed(k) > bound).unwrap();
    let joint = (0..2)
        .find(|&i| s.row(&s.dq, k)[i].abs() == speed(k))
        .unwrap();
    let sc = paper_with(&format!("[sim.divergence]\nmax_joint_velocity = {bound:?}"));
    let r = hrc::run(&sc, &RunOptions::default()).unwrap();
    let res = &r.closed_loop.as_ref().unwrap().result;
    let RunStatus::Diverged { t, reason } = &res.status else {
        panic!("expected a divergence, got {:?}", res.status)
    };
    assert_eq!(*t, s.t[k]);
    assert_eq!(
        *reason,
        DivergenceReason::VelocityRunaway {
            joint,
            dq: speed(k),
            bound
        }
    );
    assert_eq!(res.series.len(), k, "the samples before it are kept");
    assert_eq!(r.summary.status.as_str(), "diverged");
    assert_eq!(
        r.summary.status_detail.as_deref(),
        Some(
            format!(
                "diverged at t = {t} s: runaway joint velocity {:.1} rad/s",
                speed(k)
            )
            .as_str()
        )
    );
}

#[test]
fn bad_bounds_and_the_old_key_name_their_key() {
    for (extra, key, words) in [
        (
            "[sim.divergence]\nmax_joint_velocity = 0.0",
            "sim.divergence.max_joint_velocity",
            "a value > 0 rad/s",
        ),
        (
            "[sim.divergence]\nmax_interaction_force = -1.0",
            "sim.divergence.max_interaction_force",
            "a value > 0 N",
        ),
        (
            "[sim.divergence]\njoint_limit = true",
            "joint_limit",
            "unknown field",
        ),
        (
            "[sim.divergence]\njoint_limits = 1",
            "joint_limits",
            "true or false",
        ),
    ] {
        let e = match Scenario::from_toml_str(
            &format!("{}\n{extra}\n", Scenario::paper().source()),
            "bad.toml",
        ) {
            Ok(sc) => hrc::check(&sc).unwrap_err().to_string(),
            Err(e) => e.to_string(),
        };
        assert!(e.contains(key) && e.contains(words), "{extra}: {e}");
        assert!(e.starts_with("bad.toml:"), "located: {e}");
    }
    let e = hrc::check(&paper_with("[sim]\nstop_on_limits = false"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("sim.stop_on_limits")
            && e.contains("[sim.divergence]")
            && e.contains("joint_limits"),
        "{e}"
    );
}

/// The schedule of `summary.json` is the grid the run used: at 250 Hz every 4th plant step is a
/// sample, `steps / 4 + 1` of them.
#[test]
fn the_summary_schedule_is_the_grid_of_the_series() {
    let r = hrc::run(
        &paper_with("[sim]\ncontroller_rate_hz = 250.0"),
        &RunOptions::default(),
    )
    .unwrap();
    let sched = r.summary.schedule.unwrap();
    assert_eq!((sched.steps, sched.decimation, sched.dt), (10_000, 4, 1e-3));
    let res = &r.closed_loop.as_ref().unwrap().result;
    assert_eq!(res.series.len(), sched.samples());
    assert_eq!(res.series.len(), 2501);
    assert_eq!(res.sample_period, sched.period());
    let json = serde_json::to_value(&r.summary).unwrap();
    assert_eq!(
        json["schedule"],
        serde_json::json!({"t0": 0.0, "dt": 0.001, "steps": 10000, "decimation": 4})
    );
}
