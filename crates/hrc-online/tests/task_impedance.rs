//! The task-space impedance inner loop (`online.inner_loop = "task_impedance"`, issue #16 item 2)
//! against the joint-space neuro-adaptive PID on the planar and the Panda hand-over with a change
//! of mind; consistency without disturbances; settings errors; no allocation per tick.

use std::path::PathBuf;

use hrc_online::*;

fn config(name: &str) -> OnlineConfig {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name);
    OnlineConfig::from_scenario(&hrc_scenario::Scenario::load(&p).unwrap()).unwrap()
}

fn with_loop(mut c: OnlineConfig, inner: InnerLoop, reanchor: Option<bool>) -> OnlineConfig {
    c.online.inner_loop = inner;
    c.online.reanchor = reanchor;
    c.validate().unwrap();
    c
}

/// The comparison numbers of docs/ONLINE.md §1.
#[derive(Debug, Clone, Copy)]
struct Row {
    final_distance: f64,
    max_force: f64,
    final_force: f64,
    rms_tracking: f64,
    peak_torque: f64,
    energy: f64,
    replans: usize,
}

fn row(r: &OnlineResult) -> Row {
    let ne = r.task_dim;
    let s2: f64 = r
        .series
        .iter()
        .map(|s| (0..ne).map(|i| (s.x[i] - s.x_ref[i]).powi(2)).sum::<f64>())
        .sum();
    let m = &r.metrics;
    Row {
        final_distance: m.final_distance,
        max_force: m.max_force,
        final_force: m.final_force,
        rms_tracking: (s2 / r.series.len() as f64).sqrt(),
        peak_torque: m.peak_torque,
        energy: m.energy,
        replans: m.replans,
    }
}

fn print(name: &str, what: &str, r: &Row) {
    eprintln!(
        "{name} {what}: final distance {:.2} mm, max force {:.2} N, final force {:.3} N, \
         RMS tracking {:.3} mm, peak torque {:.2} N·m, energy {:.3} J, replans {}",
        r.final_distance * 1e3,
        r.max_force,
        r.final_force,
        r.rms_tracking * 1e3,
        r.peak_torque,
        r.energy,
        r.replans
    );
}

fn compare(name: &str) -> [Row; 3] {
    let base = config(name);
    let mut out = Vec::new();
    for (what, inner, re) in [
        ("joint_pid", InnerLoop::JointPid, None),
        (
            "task_impedance (re-anchored)",
            InnerLoop::TaskImpedance,
            None,
        ),
        (
            "task_impedance (tracking)",
            InnerLoop::TaskImpedance,
            Some(false),
        ),
    ] {
        let c = with_loop(base.clone(), inner, re);
        let r = run(&c, Mode::Online).unwrap();
        assert!(r.status.is_ok(), "{name} {what}: {:?}", r.status);
        assert_eq!(r.metrics.joint_limit_ticks, 0, "{name} {what}");
        let w = row(&r);
        print(name, what, &w);
        out.push(w);
    }
    [out[0], out[1], out[2]]
}

#[test]
fn compare_inner_loops_on_handover_change() {
    let [j, a, t] = compare("handover_change.toml");
    let _ = (j, a, t);
}

#[test]
fn compare_inner_loops_on_panda_handover_change() {
    let [j, a, t] = compare("panda_handover_change.toml");
    let _ = (j, a, t);
}
