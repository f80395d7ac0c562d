//! The ISO/TS 15066 check wired into runs (issue #31): the margins of the shipped scenarios for the
//! hand and the lower arm (the numbers of docs/SAFETY.md "Run-level numbers"), a faster variant's
//! negative margin with its time, `[safety] enforce` bringing it back to margins >= 0 with its new
//! horizon, the online run's check, and `[safety]` errors located at their key.

use std::path::{Path, PathBuf};

use hrc::{EnforcementOutcome, RunOptions, RunReport, SafetyStatus, SafetySummary, Scenario};

fn scenario(name: &str) -> Scenario {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name);
    Scenario::load(&p).unwrap()
}

/// The shipped scenario's text with `task.tf` replaced and extra `[safety]` lines.
fn variant(name: &str, tf: &str, safety_extra: &str) -> Scenario {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name);
    let text = std::fs::read_to_string(&p).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        if line.starts_with("tf = ") {
            out.push_str(&format!("tf = {tf}\n"));
        } else {
            out.push_str(line);
            out.push('\n');
        }
        if line == "[safety]" {
            out.push_str(safety_extra);
        }
    }
    Scenario::from_toml_str(&out, name).unwrap()
}

fn offline(sc: &Scenario) -> RunReport {
    hrc::run(sc, &RunOptions::default()).unwrap()
}

fn safety(r: &RunReport) -> &SafetySummary {
    r.summary.safety.as_ref().expect("a safety block")
}

/// `(region, worst transient margin m/s, its time s)`, pinned to 5e-4 m/s and 1.5 ms (a sample).
fn assert_margins(s: &SafetySummary, want: &[(&str, f64, f64)]) {
    for (name, margin, t) in want {
        let r = s.report.region(name).unwrap();
        let w = r.worst_transient.unwrap();
        assert!(
            (w.speed_margin_mps - margin).abs() < 5e-4,
            "{name}: margin {} vs {margin}",
            w.speed_margin_mps
        );
        assert!(
            (w.time_s - t).abs() < 1.5e-3,
            "{name}: t {} vs {t}",
            w.time_s
        );
    }
}

/// (scenario, its margins `(region, m/s, s)`, status, the planned motion's worst margin)
type Shipped = (&'static str, [Margin; 2], SafetyStatus, f64);
/// `(region, worst transient margin m/s, its time s)`.
type Margin = (&'static str, f64, f64);

#[test]
fn shipped_scenarios_report_hand_and_lower_arm_margins() {
    // (scenario, margins, status, the planned motion's worst margin)
    let cases: [Shipped; 3] = [
        (
            "panda_handover.toml",
            [("hand", 1.3634, 0.288), ("lower_arm", 1.3108, 0.0)],
            SafetyStatus::Pass,
            1.2981,
        ),
        (
            "ur5_handover.toml",
            [("hand", 1.2031, 0.277), ("lower_arm", 1.1834, 0.277)],
            SafetyStatus::Pass,
            1.2313,
        ),
        (
            "paper_recommended.toml",
            [("hand", -3.4537, 0.187), ("lower_arm", -3.2944, 0.188)],
            SafetyStatus::Violated,
            0.8561,
        ),
    ];
    for (name, want, status, planned) in cases {
        let r = offline(&scenario(name));
        let s = safety(&r);
        assert_eq!(s.motion, "closed_loop", "{name}");
        assert_eq!(s.report.status, status, "{name}");
        let names: Vec<&str> = s.report.regions.iter().map(|g| g.name.as_str()).collect();
        assert_eq!(names, ["hand", "lower_arm"], "{name}");
        assert_margins(s, &want);
        assert!(s.report.samples > 1000, "{name}");
        // The planned motion (the joint reference) is checked beside the simulated one.
        let p = s.planned.as_ref().unwrap();
        assert!(p.status == SafetyStatus::Pass, "{name}");
        let pw = hrc::worst_margin(p).unwrap().speed_margin_mps;
        assert!((pw - planned).abs() < 5e-4, "{name}: planned {pw}");
    }
}

/// `handover_change` offline (docs/ONLINE.md §2, docs/SAFETY.md): with `task.origin = "goal"` its
/// human pulls toward the hand-over point as the online model's does, so the offline run stays in
/// reach and slow. Without the origin (the file until 2026-12-24) the plan left the reach and the
/// tip reached 11.4 m/s, a hand margin of −9.98 m/s.
#[test]
fn handover_change_offline_stays_in_reach_and_within_the_limits() {
    let r = offline(&scenario("handover_change.toml"));
    assert!(r.summary.warnings.is_empty(), "{:?}", r.summary.warnings);
    let e = r.summary.final_ee_error_m.unwrap();
    assert!((e - 7.03e-4).abs() < 2e-5, "final error {e} m");
    let s = safety(&r);
    let v = s.report.max_speed_mps.unwrap();
    assert!((v - 0.5666).abs() < 5e-4, "max speed {v} m/s");
    assert_eq!(s.report.status, SafetyStatus::Pass);
    assert_margins(s, &[("hand", 0.8550, 0.358), ("lower_arm", 0.8338, 0.352)]);
}

#[test]
fn the_paper_arms_violation_is_the_catch_up_not_the_plan() {
    // paper_recommended starts 1.5 m off its plan (sim.q0 is not IK of task.x0): the closed loop
    // catches up at about 5 m/s; the plan itself passes with +0.856 m/s.
    let r = offline(&scenario("paper_recommended.toml"));
    let s = safety(&r);
    let w = s.worst.as_ref().unwrap();
    assert_eq!(w.region, "hand");
    assert!(w.time_s < 0.2, "{}", w.time_s);
    assert!(s.report.max_speed_mps.unwrap() > 5.0);
    let planned = hrc::worst_margin(s.planned.as_ref().unwrap()).unwrap();
    assert!(
        (planned.speed_margin_mps - 0.8561).abs() < 5e-4,
        "{planned:?}"
    );
}

#[test]
fn faster_panda_handovers_lose_margin_until_it_is_negative() {
    // task.tf 4 -> 2 -> 1 -> 0.5 s: the hand's worst margin (m/s) and its time.
    for (tf, margin, t, speed) in [
        ("4.0", 1.3634, 0.288, 0.2872),
        ("2.0", 1.1444, 0.329, 0.5076),
        ("1.0", 0.2767, 0.350, 1.3649),
        ("0.5", -1.6605, 0.224, 3.2658),
    ] {
        let r = offline(&variant("panda_handover.toml", tf, ""));
        let s = safety(&r);
        assert_margins(s, &[("hand", margin, t)]);
        // The contact speed at the worst sample (m/s).
        let w = s.report.region("hand").unwrap().worst_transient.unwrap();
        assert!(
            (w.speed_mps - speed).abs() < 5e-4,
            "tf = {tf}: {}",
            w.speed_mps
        );
        if tf == "0.5" {
            assert!((w.permissible_speed_mps - 1.6052).abs() < 5e-4);
        }
        let violated = margin < 0.0;
        assert_eq!(s.violated(), violated, "tf = {tf}");
        if violated {
            let w = s.worst.as_ref().unwrap();
            assert_eq!(w.region, "hand");
            assert!((w.time_s - t).abs() < 1.5e-3);
            assert!(s.report.region("hand").unwrap().transient_violations > 100);
        }
    }
}

#[test]
fn enforce_slows_the_fast_handover_until_every_margin_is_non_negative() {
    let r = offline(&variant("panda_handover.toml", "0.5", "enforce = true\n"));
    assert!(r.status().is_ok());
    let s = safety(&r);
    assert_eq!(s.report.status, SafetyStatus::Pass);
    for g in &s.report.regions {
        assert!(
            g.worst_transient.unwrap().speed_margin_mps >= 0.0,
            "{}",
            g.name
        );
    }
    let e = s.enforced.as_ref().unwrap();
    assert_eq!(e.outcome, EnforcementOutcome::Slowed);
    assert_eq!(e.old_tf_s, 0.5);
    assert!((e.new_tf_s - 0.890625).abs() < 1e-9, "{}", e.new_tf_s);
    assert!((e.horizon_factor - 1.78125).abs() < 1e-9);
    // Growth 0.5 -> 0.75 (fails) -> 1.125 (passes), then bisection to 1 % of the horizon.
    assert_eq!(e.candidates.len(), 9);
    assert_eq!(e.candidates[0].status, SafetyStatus::Violated);
    assert!((e.candidates[0].worst_margin_mps.unwrap() + 1.6605).abs() < 5e-4);
    assert_eq!(e.candidates[1].tf_s, 0.75);
    assert!((e.candidates[1].worst_margin_mps.unwrap() + 0.4437).abs() < 5e-4);
    assert_eq!(e.candidates[2].tf_s, 1.125);
    assert_eq!(e.candidates[2].status, SafetyStatus::Pass);
    assert_margins(s, &[("hand", 0.0097, 0.336), ("lower_arm", 0.2616, 0.341)]);
    // The reported run is re-planned with the new horizon.
    let plan = r.plan.as_ref().unwrap();
    assert!((plan.grid.tf - 0.890625).abs() < 2e-3);
    assert!(r.summary.warnings.iter().any(|w| w.contains("0.8906")));
    // A scenario that already passes is left alone.
    let r = offline(&variant("panda_handover.toml", "4.0", "enforce = true\n"));
    let e = safety(&r).enforced.clone().unwrap();
    assert_eq!(e.outcome, EnforcementOutcome::AlreadySafe);
    assert_eq!((e.old_tf_s, e.new_tf_s, e.candidates.len()), (4.0, 4.0, 1));
}

#[test]
fn summary_json_has_the_safety_block_and_no_nan() {
    let r = offline(&scenario("panda_handover.toml"));
    let v = serde_json::to_value(&r.summary).unwrap();
    let s = &v["safety"];
    assert_eq!(s["status"], "pass");
    assert_eq!(s["contact_frame"], "panda_hand_tcp");
    assert_eq!(s["regions"][0]["name"], "hand");
    assert!(s["regions"][0]["worst_transient"]["time_s"].is_number());
    assert!(s["regions"][0]["worst_transient"]["position"].is_array());
    assert!(!serde_json::to_string(&v).unwrap().contains("NaN"));
    // Without a [safety] section the run has no safety block.
    let r = offline(&Scenario::paper());
    assert!(r.summary.safety.is_none());
}

#[test]
fn online_runs_are_checked_tick_by_tick() {
    let opts = RunOptions {
        online: true,
        ..Default::default()
    };
    let r = hrc::run(&scenario("handover_change.toml"), &opts).unwrap();
    let s = safety(&r);
    assert_eq!(s.motion, "online");
    assert_eq!(s.report.status, SafetyStatus::Pass);
    assert_margins(s, &[("hand", 0.8817, 0.352), ("lower_arm", 0.8600, 0.346)]);
    let replay = s.offline_replay.as_ref().unwrap();
    assert_eq!(replay.samples, s.report.samples);
    // The streamed run (`hrc run --no-report`) gives the same block.
    let dir = tempfile::tempdir().unwrap();
    let res = hrc::resolve(&scenario("handover_change.toml")).unwrap();
    let streamed = hrc::run_streamed(&res, &opts, dir.path()).unwrap();
    let a = serde_json::to_value(&s.report).unwrap();
    let b = serde_json::to_value(&safety(&streamed).report).unwrap();
    assert_eq!(a, b);
}

#[test]
fn streamed_offline_run_gives_the_same_block() {
    let sc = variant("panda_handover.toml", "0.5", "enforce = true\n");
    let stored = offline(&sc);
    let dir = tempfile::tempdir().unwrap();
    let res = hrc::resolve(&sc).unwrap();
    let streamed = hrc::run_streamed(&res, &RunOptions::default(), dir.path()).unwrap();
    let a = serde_json::to_value(safety(&stored)).unwrap();
    let b = serde_json::to_value(safety(&streamed)).unwrap();
    assert_eq!(a, b);
}

#[test]
fn check_safety_uses_hand_and_lower_arm_without_a_section() {
    let res = hrc::resolve(&Scenario::paper()).unwrap();
    let r = hrc::check_safety(&res, &RunOptions::default()).unwrap();
    let names: Vec<String> = safety(&r)
        .report
        .regions
        .iter()
        .map(|g| g.name.clone())
        .collect();
    assert_eq!(names, hrc::DEFAULT_REGIONS);
}

fn error_of(extra: &str) -> String {
    let text = format!("{}\n[safety]\n{extra}\n", hrc_scenario::PAPER_TOML);
    let sc = Scenario::from_toml_str(&text, "s.toml").unwrap();
    hrc::resolve(&sc).unwrap_err().to_string()
}

#[test]
fn safety_errors_name_the_key_value_and_what_was_expected() {
    for (extra, key, what) in [
        ("regions = [\"elbow_pit\"]", "safety.regions", "elbow_pit"),
        ("regions = []", "safety.regions", "at least one"),
        ("payload_kg = -1.0", "safety.payload_kg", "-1"),
        ("contact_frame = \"nope\"", "safety.contact_frame", "nope"),
        (
            "regions_file = \"missing.toml\"",
            "safety.regions_file",
            "missing.toml",
        ),
        (
            "max_horizon_factor = 0.5",
            "safety.max_horizon_factor",
            "0.5",
        ),
        ("mass_model = \"heavy\"", "safety.mass_model", "heavy"),
        ("bogus = 1", "safety.bogus", "bogus"),
    ] {
        let e = error_of(extra);
        assert!(e.starts_with("s.toml:"), "{extra}: {e}");
        assert!(e.contains(key), "{extra}: {e}");
        assert!(e.contains(what), "{extra}: {e}");
    }
}

#[test]
fn a_regions_file_overrides_the_builtin_table() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("cell.toml"),
        hrc_safety::EXAMPLE_OVERRIDE_TOML,
    )
    .unwrap();
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/panda_handover.toml");
    let text = std::fs::read_to_string(p).unwrap() + "regions_file = \"cell.toml\"\n";
    let path: &Path = &dir.path().join("s.toml");
    std::fs::write(path, text).unwrap();
    let r = offline(&Scenario::load(path).unwrap());
    let s = safety(&r);
    assert_eq!(s.report.region_table, "builtin + cell.toml");
    // The example's conservative hand (140 N transient instead of 280 N) halves its v_max.
    let w = s.report.region("hand").unwrap().worst_transient.unwrap();
    assert!(
        (w.speed_margin_mps - (1.6507 / 2.0 - 0.2872)).abs() < 0.02,
        "{w:?}"
    );
}
