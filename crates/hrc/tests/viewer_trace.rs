//! The report's 3-D viewer data, as `hrc run` writes it: frames from forward kinematics of the
//! logged joint angles, decimated to 500, with the end effector where the summary says it is.

use std::path::Path;

/// The arm data block of a written report.html (which must reference no URL).
fn viewer_data(dir: &Path) -> serde_json::Value {
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(html.contains(hrc_report::THREE_JS), "three.js is inlined");
    let lower = html.to_ascii_lowercase();
    for bad in ["http://", "https://", "//cdn"] {
        assert!(!lower.contains(bad), "found {bad:?} in report.html");
    }
    let open = "<script type=\"application/json\" id=\"hrc-arm-data\">";
    let i = html.find(open).expect("the report has the viewer's data") + open.len();
    let j = i + html[i..].find("</script>").unwrap();
    serde_json::from_str(&html[i..j]).unwrap()
}

fn check(sc: &hrc::Scenario, joints: usize, planar: bool) {
    let report = hrc::run(sc, &hrc::RunOptions::default()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    hrc::write_run(&report, dir.path(), &hrc::WriteOptions::default()).unwrap();
    let d = viewer_data(dir.path());
    let f = |k: &str| -> Vec<f64> {
        d[k].as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    let (t, xyz, goal) = (f("t"), f("joints"), f("goal"));
    assert_eq!(t.len(), hrc_report::MAX_VIEWER_FRAMES, "{}", sc.name());
    assert_eq!(d["n_joints"].as_u64(), Some(joints as u64), "{}", sc.name());
    assert_eq!(d["planar"].as_bool(), Some(planar), "{}", sc.name());
    assert_eq!(t[0], 0.0);
    // The last frame's end effector (the last point) is as far from the goal as the summary's
    // final end-effector error (both from forward kinematics of the last logged q; the page
    // rounds coordinates to 0.01 mm).
    let ee = &xyz[xyz.len() - 3..];
    let dist = (0..3)
        .map(|k| (ee[k] - goal[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    let summary = report.summary.final_ee_error_m.unwrap();
    assert!(
        (dist - summary).abs() < 3e-5,
        "{}: {dist} vs {summary}",
        sc.name()
    );
    // Every frame's base is the origin.
    for k in 0..t.len() {
        let b = &xyz[3 * joints * k..3 * joints * k + 3];
        assert!(b.iter().all(|v| *v == 0.0), "{}: base {b:?}", sc.name());
    }
}

#[test]
fn paper_run_viewer_is_planar_with_base_two_joints_and_tip() {
    check(&hrc::Scenario::paper(), 4, true);
}

#[test]
fn panda_run_viewer_is_spatial_with_base_seven_joints_and_hand() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/panda_handover.toml");
    let sc = hrc::load(Some(&root)).unwrap();
    check(&sc, 9, false);
}
