//! Scenario files: the embedded paper scenario, every matrix form, time-varying schedules, and located
//! errors for bad input (no panics, checked by proptest).

use hrc_model::Interp;
use hrc_scenario::{Location, Scenario, ScenarioError, PAPER_TOML};
use proptest::prelude::*;

fn err(src: &str) -> ScenarioError {
    Scenario::from_toml_str(src, "s.toml").expect_err("expected an error")
}

fn with(section_key: &str, replacement: &str) -> String {
    // Replace one `key = value` line of the paper scenario.
    let mut out = String::new();
    let mut done = false;
    for line in PAPER_TOML.lines() {
        let k = section_key;
        if !done && line.trim_start().starts_with(&format!("{k} ")) {
            out.push_str(replacement);
            done = true;
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    assert!(done, "key {section_key} not found");
    out
}

#[test]
fn the_paper_scenario_is_the_default() {
    let s = Scenario::paper();
    assert_eq!(s.name(), "paper");
    assert_eq!(s.boundary().tf, 10.0);
    assert_eq!(s.boundary().x0.as_slice(), &[-0.5, 1.0, 0.0, 0.0, 0.0, 0.0]);
    assert_eq!(s.boundary().xf.as_slice(), &[0.8, -0.6, 0.0, 0.0, 0.0, 0.0]);
    assert_eq!(s.model().impedance.M.eval_dyn(0.0)[(1, 1)], -3.0);
    assert_eq!(s.model().human.Kd.eval_dyn(0.0)[(0, 0)], 10.0);
    assert_eq!(s.model().human.Kd.eval_dyn(0.0)[(0, 1)], 0.0);
    assert_eq!(s.model().cost.Q.shape(), (6, 6));
    assert_eq!(s.slug(), "paper");
}

#[test]
fn matrix_forms_and_schedules() {
    let src = with("K =", "K = { times = [0.0, 5.0], values = [[[1.0, 0.5], [0.0, 0.0]], { diag = [3, 1] }], interp = \"smooth\" }");
    let src = src.replace("Q = 1.0", "Q = { diag = [1, 1, 2, 2, 0, 0] }");
    let s = Scenario::from_toml_str(&src, "s.toml").unwrap();
    assert_eq!(s.model().impedance.K.interp(), Interp::Smooth);
    assert_eq!(s.model().impedance.K.eval_dyn(5.0)[(0, 0)], 3.0);
    assert_eq!(s.model().impedance.K.eval_dyn(2.5)[(0, 0)], 2.0);
    assert_eq!(s.model().cost.Q.eval_dyn(0.0)[(3, 3)], 2.0);
    let src = with(
        "free_terminal",
        "free_terminal = [\"fh\"]\nfhf = [1.0, 2.0]\nv0 = [0.1, 0]",
    );
    let s = Scenario::from_toml_str(&src, "s.toml").unwrap();
    assert_eq!(
        s.boundary().free_terminal,
        vec![false, false, false, false, true, true]
    );
    assert_eq!(s.boundary().xf[4], 1.0);
    assert_eq!(s.boundary().x0[2], 0.1);
}

#[test]
fn errors_name_file_line_column_and_key() {
    let e = err(&with("M =", "M = [[5.0, 1.0], [1.0, -3.0], [0.0, 0.0]]"));
    let msg = e.to_string();
    assert!(
        msg.starts_with("s.toml:23:1: impedance.M: expected a 2×2 matrix, found 3 rows"),
        "{msg}"
    );
    let msg = err(&with("M =", "M = [[5.0, 1.0], [1.0]]")).to_string();
    assert!(
        msg.contains("impedance.M") && msg.contains("row 1 has 1 columns"),
        "{msg}"
    );
    let msg = err(&with("M =", "M = [[1.0, 2.0], [2.0, 4.0]]")).to_string();
    assert!(
        msg.contains("s.toml:23:1: impedance.M: must be invertible"),
        "{msg}"
    );
    let msg = err(&with("R =", "R = -1.0")).to_string();
    assert!(msg.contains("cost.R: must be positive definite"), "{msg}");
    let msg = err(&with("Kd =", "Kd = 0.0")).to_string();
    assert!(msg.contains("human.Kd: must be invertible"), "{msg}");
    let msg = err(&with("tf =", "tf = -1.0")).to_string();
    assert!(
        msg.contains("task.tf") && msg.contains("greater than task.t0"),
        "{msg}"
    );
    let msg = err(&with("x0 =", "x0 = [1.0]")).to_string();
    assert!(
        msg.contains("task.x0: expected 2 components (task.dim = 2), found 1"),
        "{msg}"
    );
    let msg = err(&with("dim =", "dim = 4")).to_string();
    assert!(
        msg.contains("task.dim: expected 1, 2 or 3, found 4"),
        "{msg}"
    );
    let msg = err(&with("free_terminal", "free_terminal = [\"q\"]")).to_string();
    assert!(
        msg.contains("task.free_terminal: expected \"x\", \"v\" or \"fh\", found \"q\""),
        "{msg}"
    );
    let msg = err(&with("method", "method = \"shooting\"")).to_string();
    assert!(msg.contains("planner.method"), "{msg}");
    let msg = err(&with("rtol", "rtol = 0.0")).to_string();
    assert!(msg.contains("planner.rtol"), "{msg}");
    let msg = err(&with(
        "K =",
        "K = { times = [0.0, 0.0], values = [0.0, 1.0] }",
    ))
    .to_string();
    assert!(
        msg.contains("impedance.K") && msg.contains("strictly increasing"),
        "{msg}"
    );
    let msg = err(&with("K =", "K = [1.0, 0.5]")).to_string();
    assert!(msg.contains("flat list"), "{msg}");
    let msg = err(&with("ke =", "ke = [[1.0, 0.0], [0.0, 0.0]]")).to_string();
    assert!(
        msg.contains("not controllable") && msg.contains("human.ke"),
        "{msg}"
    );
}

#[test]
fn unknown_keys_and_malformed_toml_are_located() {
    let msg = err(&with("Kp =", "Kp = 2.0\nKq = 1.0")).to_string();
    assert!(msg.starts_with("s.toml:"), "{msg}");
    assert!(msg.contains("unknown field `Kq`"), "{msg}");
    let msg = err("name = \"x\"\n[task\ndim = 2").to_string();
    assert!(msg.starts_with("s.toml:2:"), "{msg}");
    let msg = err(&PAPER_TOML.replace("[cost]", "[costs]")).to_string();
    assert!(msg.contains("costs"), "{msg}");
    let msg = err(&with("tf =", "tf = \"ten\"")).to_string();
    assert!(msg.contains("s.toml:9:"), "{msg}");
}

proptest! {
    // 100 000 cases per property (issue: ≥ 1e5 cases on the scenario parser with no panic).
    #![proptest_config(ProptestConfig { cases: 100_000, failure_persistence: None, ..ProptestConfig::default() })]
    /// Arbitrary text never panics the parser.
    #[test]
    fn arbitrary_text_never_panics(s in "\\PC{0,200}") {
        let _ = Scenario::from_toml_str(&s, "fuzz.toml");
    }

    /// Mutating one line of a valid file never panics: an error or a valid scenario.
    #[test]
    fn mutated_scenarios_never_panic(line in 0usize..40, text in "[ -~]{0,40}") {
        let mut lines: Vec<String> = PAPER_TOML.lines().map(String::from).collect();
        let i = line % lines.len();
        lines[i] = text;
        let src = lines.join("\n");
        let _ = Scenario::from_toml_str(&src, "fuzz.toml");
    }

    /// Random numbers in every matrix never panic, whatever their definiteness.
    #[test]
    fn random_matrices_never_panic(v in proptest::collection::vec(-1e3f64..1e3, 12)) {
        let src = PAPER_TOML
            .replace("M = [[5.0, 1.0], [1.0, -3.0]]", &format!("M = [[{}, {}], [{}, {}]]", v[0], v[1], v[2], v[3]))
            .replace("R = 1.0", &format!("R = [[{}, {}], [{}, {}]]", v[4], v[5], v[5], v[6]))
            .replace("Kd = 10.0", &format!("Kd = {{ diag = [{}, {}] }}", v[7], v[8]))
            .replace("tf = 10.0", &format!("tf = {}", v[9]));
        let _ = Scenario::from_toml_str(&src, "fuzz.toml");
    }
}

/// `task.origin`: the planner works relative to it, and the plan is handed back in world
/// coordinates: positions shifted by the origin, velocities, forces and inputs unchanged; with
/// `origin = "goal"` and `k_e < 0` the human's force vanishes at rest at the goal.
#[test]
fn task_origin_shifts_the_planner_frame_and_the_plan_back() {
    let paper = Scenario::paper();
    let src = with("free_terminal", "origin = [0.3, -0.2]");
    let s = Scenario::from_toml_str(&src, "s.toml").unwrap();
    assert_eq!(s.task_origin().as_slice(), &[0.3, -0.2]);
    let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-15);
    assert!(close(&s.boundary().x0.as_slice()[..2], &[-0.8, 1.2]));
    assert!(close(&s.boundary().xf.as_slice()[..2], &[0.5, -0.4]));
    // The paper's human model is written in absolute coordinates, so a new origin is a different
    // problem; the plan's positions are world positions, and the endpoints are the same points.
    let p = s.plan().unwrap();
    assert_eq!(p.origin(), &[0.3, -0.2]);
    let x0 = p.eval(0.0).x;
    let xf = p.eval(paper.boundary().tf).x;
    assert!(
        (x0[0] + 0.5).abs() < 1e-8 && (x0[1] - 1.0).abs() < 1e-8,
        "{x0}"
    );
    assert!(
        (xf[0] - 0.8).abs() < 1e-8 && (xf[1] + 0.6).abs() < 1e-8,
        "{xf}"
    );
    // Shifting an existing plan moves positions only.
    let base = paper.plan().unwrap();
    let shifted = base.clone().with_origin(&[1.0, 2.0]).unwrap();
    let (sa, sb) = (base.eval(3.3), shifted.eval(3.3));
    let (a, ua, b, ub) = (sa.x, sa.u, sb.x, sb.u);
    assert!(close(&[b[0] - a[0], b[1] - a[1]], &[1.0, 2.0]));
    assert_eq!(a.as_slice()[2..], b.as_slice()[2..]);
    assert_eq!(ua, ub);
    let (ta, tb) = (base.task_point(3.3), shifted.task_point(3.3));
    assert!(close(&[tb.x[0] - ta.x[0]], &[1.0]));
    assert_eq!(
        (ta.xd.clone(), ta.xdd.clone(), ta.fh.clone()),
        (tb.xd, tb.xdd, tb.fh)
    );
    let (ra, rb) = (base.sample(&[0.0, 5.0]), shifted.sample(&[0.0, 5.0]));
    assert!(close(&[rb[8] - ra[8]], &[1.0])); // second row, x
    assert_eq!(ra[10..16], rb[10..16]);
    assert!(base.clone().with_origin(&[1.0]).is_err());
    assert!(base.with_origin(&[1.0, f64::NAN]).is_err());
    // "goal": the task frame at the goal; a goal-centred human (k_e < 0) then ends at zero force
    // with f_h(tf) pinned.
    let src = with("free_terminal", "origin = \"goal\"").replace("ke = 1.0", "ke = -1.0");
    let s = Scenario::from_toml_str(&src, "s.toml").unwrap();
    assert_eq!(s.task_origin().as_slice(), &[0.8, -0.6]);
    assert_eq!(s.boundary().xf.as_slice()[..2], [0.0, 0.0]);
    let xf = s.plan().unwrap().eval(10.0).x;
    assert!((xf[0] - 0.8).abs() < 1e-8 && xf[4].abs() < 1e-8, "{xf}");
    // Bad input is located.
    let e = err(&with("free_terminal", "origin = \"start\"")).to_string();
    assert!(e.contains("task.origin") && e.contains("goal"), "{e}");
    let e = err(&with("free_terminal", "origin = [1.0]")).to_string();
    assert!(
        e.contains("task.origin") && e.contains("expected 2 components"),
        "{e}"
    );
}

#[test]
fn later_sections_are_typed_with_key_located_errors() {
    #[derive(serde::Deserialize, Default, Debug)]
    #[serde(default, deny_unknown_fields)]
    struct Sim {
        dt: f64,
        q0: Vec<f64>,
    }
    let src = format!("{PAPER_TOML}[sim]\ndt = 0.002\n  q0 = [1.0, 2.0]\n");
    let s = Scenario::from_toml_str(&src, "s.toml").unwrap();
    let sim: Sim = s.section_as("sim").unwrap();
    assert_eq!((sim.dt, sim.q0.len()), (0.002, 2));
    let n = src.lines().count();
    assert_eq!(s.locate("sim.q0[1]"), Some(Location { line: n, column: 3 }));
    assert!(s.writes("sim.dt") && !s.writes("sim.qd0") && s.has_section("sim"));
    // A later stage's error naming a key is located at the key as written.
    let e = s.error_at("sim.dt", "too large").to_string();
    assert_eq!(e, format!("s.toml:{}:1: sim.dt: too large", n - 1));
    let bad = format!("{PAPER_TOML}[sim]\ndt = \"fast\"\n");
    let s = Scenario::from_toml_str(&bad, "s.toml").unwrap();
    let e = s.section_as::<Sim>("sim").unwrap_err();
    assert_eq!(e.key(), Some("sim.dt"));
    assert!(
        e.to_string().contains("expected a number without quotes"),
        "{e}"
    );
    let unknown = format!("{PAPER_TOML}[sim]\nqq = 1\n");
    let s = Scenario::from_toml_str(&unknown, "s.toml").unwrap();
    assert_eq!(
        s.section_as::<Sim>("sim").unwrap_err().key(),
        Some("sim.qq")
    );
}

#[test]
fn duplicate_keys_and_wrong_types_name_the_key() {
    let e = err(&with("tf =", "tf = 10.0\ntf = 11.0"));
    assert_eq!(e.key(), Some("task.tf"), "{e}");
    assert!(e.to_string().contains("set twice"), "{e}");
    let e = err(&with("tf =", "tf = \"10\""));
    assert_eq!(e.key(), Some("task.tf"));
    assert!(e.to_string().contains("a number without quotes"), "{e}");
}

#[test]
fn a_negative_apparent_mass_is_a_warning_and_a_positive_one_is_not() {
    let s = Scenario::paper();
    let w = &s.warnings()[0];
    assert_eq!(w.key, "impedance.M");
    assert!(w.message.contains("indefinite") && w.message.contains("paper's own"));
    let neg = Scenario::from_toml_str(&with("M =", "M = -2.0"), "s.toml").unwrap();
    assert!(neg.warnings()[0].message.contains("negative definite"));
    let pos = Scenario::from_toml_str(&with("M =", "M = 2.0"), "s.toml").unwrap();
    assert!(pos.warnings().is_empty());
}

/// A human pulling toward a target (`k_e ≺ 0`) with no `task.origin` pulls toward the world
/// origin, not the goal: `scenarios/handover_change.toml` had exactly that, and its offline plan
/// swung 2.2 m away and drove the arm out of reach at 11 m/s (the online model pulls toward the
/// goal). The warning names the key and the goal's distance; `origin = "goal"` or an explicit
/// origin silences it, and so does a `k_e` that is not negative definite.
#[test]
fn a_human_pulling_toward_the_world_origin_is_a_warning() {
    let change = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/handover_change.toml"
    ))
    .unwrap();
    let origin_line = change
        .lines()
        .find(|l| l.starts_with("origin = \"goal\""))
        .expect("the shipped file sets origin = \"goal\"");
    let shipped = Scenario::from_toml_str(&change, "h.toml").unwrap();
    assert!(shipped.warnings().is_empty(), "{:?}", shipped.warnings());
    let without = change.replace(origin_line, "");
    let w = Scenario::from_toml_str(&without, "h.toml").unwrap();
    let w = w.warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].key, "human.ke");
    let line = without.lines().position(|l| l.starts_with("ke =")).unwrap() + 1;
    assert_eq!(w[0].location.line, line);
    assert!(
        w[0].message
            .contains("1.237 m from the goal task.xf = [1.2, 0.3]")
            && w[0].message.contains("task.origin = \"goal\""),
        "{}",
        w[0].message
    );
    let explicit = change.replace(origin_line, "origin = [0.0, 0.0]");
    let explicit = Scenario::from_toml_str(&explicit, "h.toml").unwrap();
    assert!(explicit.warnings().is_empty());
    let pushing = without.replace("ke = -20.0", "ke = 20.0");
    let pushing = Scenario::from_toml_str(&pushing, "h.toml").unwrap();
    assert!(pushing.warnings().iter().all(|w| w.key != "human.ke"));
}
