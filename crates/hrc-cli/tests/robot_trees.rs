//! Issue #13 end to end: the upstream Panda with its fingers locked, a scenario made by
//! `hrc init --robot` for the xArm7, `hrc robot info`, `hrc dynamics --lock/--ee` with negative
//! numbers, and bad robot files through `hrc check` (exit 2, naming the link).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn hrc(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hrc"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap()
}

fn urdf(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/robot/trees/urdf")
        .join(name)
        .canonicalize()
        .unwrap()
        .display()
        .to_string()
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn upstream_panda_with_locked_fingers_reaches_the_goal() {
    let tmp = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/panda_handover.toml"),
    )
    .unwrap();
    let text = base.replace(
        "model = \"panda\"",
        &format!(
            "model = \"{}\"\nlocked_joints = {{ panda_finger_joint1 = 0.04, panda_finger_joint2 = 0.04 }}",
            urdf("panda.urdf")
        ),
    );
    assert_ne!(text, base);
    std::fs::write(tmp.path().join("pf.toml"), text).unwrap();
    let o = hrc(
        tmp.path(),
        &["run", "pf.toml", "--out", "out", "--no-report"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&tmp.path().join("out"));
    assert_eq!(s["status"], "ok");
    let err = s["final_ee_error_m"].as_f64().unwrap();
    // Measured 3.4 mm (the issue asks for 5 mm).
    assert!(err < 4e-3, "final error {err} m");
    let w = s["warnings"].to_string();
    assert!(
        w.contains("locked joints (not controlled): panda_finger_joint1 = 0.04, panda_finger_joint2 = 0.04"),
        "{w}"
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("locked joints"));
}

#[test]
fn init_robot_xarm7_runs_as_written() {
    let tmp = tempfile::tempdir().unwrap();
    let o = hrc(
        tmp.path(),
        &["init", "--robot", &urdf("xarm7.urdf"), "x.toml"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(tmp.path().join("x.toml")).unwrap();
    for section in ["[robot]", "[controller]", "[sim]", "[impedance]", "[human]"] {
        assert!(text.contains(section), "{section}");
    }
    let o = hrc(tmp.path(), &["check", "x.toml"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = hrc(
        tmp.path(),
        &["run", "x.toml", "--out", "out", "--no-report"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&tmp.path().join("out"));
    assert_eq!(s["status"], "ok");
    let err = s["final_ee_error_m"].as_f64().unwrap();
    // Measured 1.9 mm (the issue asks for 1 cm).
    assert!(err < 2.5e-3, "final error {err} m");
    // The start-to-goal distance is the stated 0.3 m.
    let nums = |key: &str| -> Vec<f64> {
        let line = text.lines().find(|l| l.starts_with(key)).unwrap();
        let inner = &line[line.find('[').unwrap() + 1..line.find(']').unwrap()];
        inner
            .split(',')
            .map(|x| x.trim().parse().unwrap())
            .collect()
    };
    let (x0, xf) = (nums("x0 ="), nums("xf ="));
    let d: f64 = x0
        .iter()
        .zip(&xf)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!((d - 0.3).abs() < 1e-5, "{d}");
}

#[test]
fn robot_info_prints_the_tree() {
    let tmp = tempfile::tempdir().unwrap();
    let o = hrc(tmp.path(), &["robot", "info", &urdf("panda.urdf")]);
    assert!(o.status.success());
    let t = String::from_utf8_lossy(&o.stdout);
    assert!(t.contains("9 DOF"), "{t}");
    assert!(t.contains("    - panda_joint3 [revolute]"), "{t}");
    assert!(
        t.contains("panda_finger_joint2 [prismatic]") && t.contains("<mimic>"),
        "{t}"
    );
    assert!(
        t.contains("end effector panda_hand_tcp: chain panda_joint1 →"),
        "{t}"
    );
    let o = hrc(
        tmp.path(),
        &["robot", "info", &urdf("baxter.urdf"), "--format", "json"],
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["dof"], 19);
    assert_eq!(v["joints"][0]["name"], "head_pan");
    assert!(v["total_mass"].as_f64().unwrap() > 10.0);
}

#[test]
fn dynamics_takes_negative_numbers_locks_and_names_joints() {
    let tmp = tempfile::tempdir().unwrap();
    let o = hrc(
        tmp.path(),
        &[
            "dynamics", "--robot", "planar2", "--q", "-0.5,1.0", "--qd", "-1,-2",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["joint_names"], serde_json::json!(["joint1", "joint2"]));
    let o = hrc(
        tmp.path(),
        &[
            "dynamics",
            "--robot",
            &urdf("panda.urdf"),
            "--q",
            "0,-0.3,0,-2,0,1.6,0.7",
            "--lock",
            "panda_finger_joint1=0.04,panda_finger_joint2=0.04",
            "--ee",
            "panda_hand_tcp",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["joint_names"].as_array().unwrap().len(), 7);
    let o = hrc(
        tmp.path(),
        &[
            "dynamics", "--robot", "planar2", "--q", "0,0", "--qd", "1e200,1",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stdout.is_empty());
    assert!(String::from_utf8_lossy(&o.stderr).contains("numerical overflow"));
}

#[test]
fn check_refuses_a_bad_robot_file_naming_the_link() {
    let tmp = tempfile::tempdir().unwrap();
    let bad = std::fs::read_to_string(urdf("double_pendulum.urdf"))
        .unwrap()
        .replacen("value=\"0.10159\"", "value=\"-0.10159\"", 1);
    let p = tmp.path().join("bad.urdf");
    std::fs::write(&p, bad).unwrap();
    let sc =
        hrc_scenario::PAPER_TOML.to_string() + &format!("\n[robot]\nmodel = \"{}\"\n", p.display());
    std::fs::write(tmp.path().join("s.toml"), sc).unwrap();
    let o = hrc(tmp.path(), &["check", "s.toml"]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("invalid link `") && e.contains("negative"),
        "{e}"
    );
}
