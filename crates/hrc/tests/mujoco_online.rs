//! The MuJoCo replay of an online Panda run (fixtures/mujoco/panda_online_run, project issue #16):
//! the committed log is what the current code writes (the online run of
//! `scenarios/panda_handover.toml`, regenerated here), and the committed replay result
//! (made by fixtures/mujoco/replay_mujoco.py with MuJoCo; the Python suite reruns it) meets the
//! bound: MuJoCo, driven by the logged torques and the logged human force at every RK4 stage,
//! follows the logged joint trajectory to ≤ 1e-3 rad over 4 s.
//!
//! `HRC_UPDATE_MUJOCO_FIXTURE=1 cargo test --release -p hrc --test suite mujoco_online::` rewrites the log
//! (then rerun the replay, see fixtures/mujoco/README.md).

use std::path::{Path, PathBuf};

/// The whole 4 s run is replayed (`t = 0 … REPLAY_S`).
const REPLAY_S: f64 = 4.0;
/// The columns of online.csv the replay reads (`x` only for its end-effector check).
fn columns() -> Vec<String> {
    let g = |p: &'static str, n: usize| (1..=n).map(move |i| format!("{p}{i}"));
    let mut c = vec!["t".to_string()];
    c.extend(g("x", 3));
    c.extend(g("q", 7));
    c.extend(g("dq", 7));
    c.extend(g("tau", 7));
    for p in ["f_h", "f_h_s2_", "f_h_s3_", "f_h_s4_"] {
        c.extend(g(p, 3));
    }
    c
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn fixture() -> PathBuf {
    root().join("fixtures/mujoco/panda_online_run")
}

/// The replay log as the current code makes it: `hrc run --online` of the scenario, online.csv
/// restricted to [`columns`] and the rows with `t ≤ REPLAY_S`.
fn regenerate() -> String {
    let sc = hrc::load(Some(&root().join("scenarios/panda_handover.toml"))).unwrap();
    let opts = hrc::RunOptions {
        online: true,
        ..Default::default()
    };
    let report = hrc::run(&sc, &opts).unwrap();
    assert!(report.status().is_ok(), "{}", report.status());
    let dir = tempfile::tempdir().unwrap();
    hrc::write_run(&report, dir.path(), &hrc::WriteOptions { figures: false }).unwrap();
    let text = std::fs::read_to_string(dir.path().join("online.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let idx: Vec<usize> = columns()
        .iter()
        .map(|c| {
            head.iter()
                .position(|h| h == c)
                .unwrap_or_else(|| panic!("no column {c}"))
        })
        .collect();
    let mut out = columns().join(",");
    out.push('\n');
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        if f[0].parse::<f64>().unwrap() > REPLAY_S + 1e-9 {
            break;
        }
        out.push_str(&idx.iter().map(|&i| f[i]).collect::<Vec<_>>().join(","));
        out.push('\n');
    }
    out
}

#[test]
fn committed_online_log_is_what_the_code_writes() {
    let fresh = regenerate();
    let path = fixture().join("online_replay_log.csv");
    if std::env::var_os("HRC_UPDATE_MUJOCO_FIXTURE").is_some() {
        std::fs::write(&path, &fresh).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap();
    let (a, b): (Vec<&str>, Vec<&str>) = (fresh.lines().collect(), committed.lines().collect());
    assert_eq!(a[0], b[0], "header");
    assert_eq!(a.len(), b.len(), "rows");
    assert_eq!(a.len(), 4002, "header and 4001 rows (t = 0 … 4 s at 1 ms)");
    let mut worst = 0.0f64;
    let head: Vec<&str> = a[0].split(',').collect();
    let last = a.len() - 1;
    for (k, (ra, rb)) in a.iter().zip(&b).enumerate().skip(1) {
        for (c, (x, y)) in ra.split(',').zip(rb.split(',')).enumerate() {
            let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
            // The run ends at t = 4 s: its last row takes no step, so stages 2–4 are NaN there.
            if k == last && head[c].starts_with("f_h_s") {
                assert!(x.is_nan() && y.is_nan(), "row {k} {}: {x} {y}", head[c]);
                continue;
            }
            assert!(x.is_finite() && y.is_finite(), "row {k}: {x} {y}");
            let d = (x - y).abs() / y.abs().max(1.0);
            worst = worst.max(d);
            assert!(d <= 1e-12, "row {k}: {x} vs committed {y}");
        }
    }
    eprintln!("largest difference from the committed log: {worst:e}");
}

#[test]
fn committed_mujoco_result_meets_the_bound() {
    let text = std::fs::read_to_string(fixture().join("replay_result.json")).unwrap();
    let r: serde_json::Value = serde_json::from_str(&text).unwrap();
    let num = |p: &str| {
        r.pointer(p)
            .and_then(|v| v.as_f64())
            .unwrap_or_else(|| panic!("replay_result.json has no number at {p}"))
    };
    assert_eq!(num("/samples"), 4001.0);
    assert_eq!(num("/duration_s"), REPLAY_S);
    let dev = num("/max_joint_deviation_rad");
    // The bound of issue #16 (the value itself is pinned with the quoted numbers below).
    assert!(dev <= 1e-3, "{dev}");
    assert!(num("/max_joint_deviation_first_1s_rad") < 1e-13);
    assert!(num("/max_joint_deviation_first_2s_rad") < 1e-10);
    // Reset to the logged state every 0.5 s: rounding only (the model mismatch per window).
    assert!(num("/resync_0.5s/max_joint_deviation_rad") < 1e-14);
    // Exactly the plant's RK4 stages, and the logged force and its per-stage values matter.
    assert_eq!(num("/rk4_stage_callback/control_callback_calls"), 16000.0);
    assert_eq!(num("/rk4_stage_callback/calls_per_step"), 4.0);
    for k in ["without_force", "force_held_per_step"] {
        let d = num(&format!("/{k}/max_joint_deviation_first_1s_rad"));
        assert!(d > 1e-2, "{k}: {d}");
    }
    // The numbers fixtures/mujoco/README.md, docs/PANDA.md §3 and docs/ONLINE.md quote (2 digits).
    for (p, quoted) in [
        ("/max_joint_deviation_rad", 3.2e-7),
        ("/max_joint_deviation_first_1s_rad", 6.0e-14),
        ("/max_joint_deviation_first_2s_rad", 7.7e-11),
        ("/resync_0.5s/max_joint_deviation_rad", 2.7e-15),
        ("/without_force/max_joint_deviation_first_1s_rad", 13.0),
        (
            "/force_held_per_step/max_joint_deviation_first_1s_rad",
            4.8e-2,
        ),
        ("/human_force/max_abs_component_N", 8.0),
    ] {
        let v = num(p);
        assert!(
            (v - quoted).abs() <= 0.05 * quoted,
            "{p}: {v}, quoted {quoted}"
        );
    }
    assert!(num("/ee_check/max_abs_err_position_vs_logged_x_m") < 1e-14);
    assert!(num("/ee_check/max_abs_err_position_vs_pinocchio_frame_m") < 1e-14);
    // The payload the replay put at the end effector is the scenario's (none).
    let sc = hrc::load(Some(&root().join("scenarios/panda_handover.toml"))).unwrap();
    let cfg = hrc_sim::OnlineConfig::from_scenario(&sc).unwrap();
    assert_eq!(num("/payload_kg"), cfg.sim.payload_kg);
    assert_eq!(r["versions"]["mujoco"].as_str(), Some("4.0.1"));
}
