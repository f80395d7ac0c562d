//! Redundancy resolution (`resolve_redundancy`) on the shipped hand-over scenarios: task tracking,
//! continuity, mutual consistency of `q_d, q̇_d, q̈_d`, the null-space objective, limits, and
//! graceful failure on an unreachable path.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
use std::path::PathBuf;

use hrc_robot::*;
use nalgebra::DVector;

fn scenario_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../scenarios/{name}.toml"))
}

#[derive(serde::Deserialize, Default)]
#[serde(default)]
struct RobotPart {
    model: String,
}

#[derive(serde::Deserialize, Default)]
#[serde(default)]
struct SimPart {
    q0: Vec<f64>,
}

#[derive(serde::Deserialize, Default)]
#[serde(default)]
struct ReferencePart {
    q_rest: Vec<f64>,
}

/// The robot of a scenario: `[robot] model`, `[sim] q0` and `[reference] q_rest`.
fn robot_section(sc: &hrc_scenario::Scenario) -> (String, Vec<f64>, Vec<f64>) {
    let r: RobotPart = sc.section_as("robot").expect("[robot]");
    let s: SimPart = sc.section_as("sim").expect("[sim]");
    let q: ReferencePart = sc.section_as("reference").expect("[reference]");
    (r.model, s.q0, q.q_rest)
}

struct Case {
    model: RobotModel,
    problem: RedundancyProblem,
}

/// Loads and plans a shipped scenario and samples its task reference at 1 kHz.
fn case(name: &str) -> Case {
    let sc = hrc_scenario::Scenario::load(&scenario_path(name)).expect("scenario loads");
    let plan = sc.plan().expect("plans");
    assert!(plan.status().is_ok(), "{:?}", plan.status());
    assert_eq!(plan.task_dim(), 3);
    let hrc_planner::Horizon { t0, tf } = plan.horizon();
    let samples = TaskReferenceSamples::from_fn(t0, tf, 1e-3, |t| {
        let p = plan.task_point(t);
        (p.x, p.xd, p.xdd)
    })
    .unwrap();
    let (robot, q0, q_rest) = robot_section(&sc);
    let model = load_robot(&robot).unwrap();
    let problem = RedundancyProblem {
        frame: model.ee_frame(),
        samples,
        q_start: DVector::from_vec(q0),
        q_rest: DVector::from_vec(q_rest),
    };
    Case { model, problem }
}

fn task_error(
    model: &RobotModel,
    data: &mut RobotData,
    r: &RedundancyResult,
    p: &RedundancyProblem,
) -> f64 {
    let mut e: f64 = 0.0;
    for (k, q) in r.q.iter().enumerate() {
        let x = frame_position(model, data, q.as_slice(), p.frame).unwrap();
        e = e.max((x - &p.samples.x[k]).norm());
    }
    e
}

/// Largest central-difference mismatches `(q̇ vs Δq, q̈ vs Δq̇)` over the interior samples.
fn consistency(r: &RedundancyResult, dt: f64) -> (f64, f64) {
    let (mut eq, mut edq): (f64, f64) = (0.0, 0.0);
    for k in 1..r.q.len() - 1 {
        let fd_q = (&r.q[k + 1] - &r.q[k - 1]) / (2.0 * dt);
        let fd_dq = (&r.dq[k + 1] - &r.dq[k - 1]) / (2.0 * dt);
        eq = eq.max((fd_q - &r.dq[k]).amax());
        edq = edq.max((fd_dq - &r.ddq[k]).amax());
    }
    (eq, edq)
}

/// Asserts `|actual − doc| ≤ tol`: `doc` is a number printed in docs/PANDA.md, `tol` half a unit
/// of its last printed digit.
fn near(what: &str, actual: f64, doc: f64, tol: f64) {
    assert!(
        (actual - doc).abs() <= tol * (1.0 + 1e-9),
        "{what}: measured {actual:e}, docs/PANDA.md says {doc:e} (±{tol:e})"
    );
}

/// docs/PANDA.md's redundancy table for one robot (values as printed).
struct PandaDoc {
    task_error: f64,
    dq_consistency: f64,
    ddq_consistency: f64,
    sigma_min: f64,
    limit_margin: f64,
    velocity_ratio: f64,
}

fn check_tracked(name: &str, doc: &PandaDoc) -> (RedundancyResult, Case) {
    let c = case(name);
    let mut data = c.model.create_data();
    let s = RedundancySettings::default();
    let r = resolve_redundancy(&c.model, &mut data, &c.problem, &s).unwrap();
    let st = &r.stats;
    eprintln!("{name}: status {:?}, stats {st:?}", r.status);
    assert_eq!(r.status, RedundancyStatus::Tracked, "{st:?}");
    assert_eq!(r.q.len(), c.problem.samples.len());
    // Task tracking: independent FK, 1e-4 m required (achieved ≈ 1e-9).
    let e = task_error(&c.model, &mut data, &r, &c.problem);
    eprintln!("{name}: max task error (independent FK) {e:.3e} m");
    assert!(e <= 1e-6, "task error {e}");
    assert!((e - st.max_task_error).abs() < 1e-9);
    // Continuity: per-sample jump below v_max Δt.
    let dt = c.problem.samples.dt;
    let vmax = c.model.velocity_limits();
    for k in 1..r.q.len() {
        for i in 0..c.model.dof() {
            assert!(
                (r.q[k][i] - r.q[k - 1][i]).abs() <= vmax[i] * dt,
                "jump at {k}, joint {i}"
            );
        }
    }
    // Consistency: central differences are O(Δt²) accurate, |q⃛| Δt²/6 with |q⃛| ≲ 10 rad/s³
    // here gives ≲ 2e-6; the RK4 error of q_d adds O(Δt⁴)/Δt. Tolerances 1e-5 and 1e-4.
    let (eq, edq) = consistency(&r, dt);
    eprintln!("{name}: consistency |dq - D q| {eq:.3e} rad/s, |ddq - D dq| {edq:.3e} rad/s²");
    assert!(eq < 1e-5, "dq vs FD(q): {eq}");
    assert!(edq < 1e-4, "ddq vs FD(dq): {edq}");
    // Limits hold with margin, and velocities below the URDF limits.
    assert!(st.limit_violations.is_empty());
    assert!(st.min_limit_margin > 0.1, "margin {}", st.min_limit_margin);
    assert!(st.max_velocity_ratio < 0.5, "{}", st.max_velocity_ratio);
    assert_eq!(st.damped_samples, 0);
    assert!(
        st.max_null_task_velocity < 1e-12,
        "{}",
        st.max_null_task_velocity
    );
    near("max task error", e, doc.task_error, 0.05e-11);
    near("|dq - D q|", eq, doc.dq_consistency, 0.05e-6);
    near("|ddq - D dq|", edq, doc.ddq_consistency, 0.05e-5);
    near("sigma_min", st.min_singular_value, doc.sigma_min, 0.5e-3);
    near(
        "limit margin",
        st.min_limit_margin,
        doc.limit_margin,
        0.5e-3,
    );
    near(
        "velocity ratio",
        st.max_velocity_ratio,
        doc.velocity_ratio,
        0.5e-3,
    );
    (r, c)
}

#[test]
fn panda_handover_is_tracked_consistently() {
    let doc = PandaDoc {
        task_error: 2.8e-11,
        dq_consistency: 5.2e-6,
        ddq_consistency: 6.1e-5,
        sigma_min: 0.272,
        limit_margin: 0.872,
        velocity_ratio: 0.085,
    };
    let (r, c) = check_tracked("panda_handover", &doc);
    // Task acceleration: J q̈ + J̇ q̇ = ẍ_d + K_p (ẋ_d − J q̇) ≈ ẍ_d on the path.
    let mut data = c.model.create_data();
    let mut worst: f64 = 0.0;
    for k in (0..r.q.len()).step_by(97) {
        let (q, dq, ddq) = (&r.q[k], &r.dq[k], &r.ddq[k]);
        let j = frame_task_jacobian(&c.model, &mut data, q.as_slice(), c.problem.frame, 3)
            .unwrap()
            .into_owned();
        let a = frame_jdot_qdot(
            &c.model,
            &mut data,
            q.as_slice(),
            dq.as_slice(),
            c.problem.frame,
        )
        .unwrap();
        let acc = j * ddq + DVector::from_column_slice(a.lin.as_slice());
        worst = worst.max((acc - &c.problem.samples.xdd[k]).norm());
    }
    eprintln!("panda: max |J ddq + Jdot dq - xdd_d| {worst:.3e} m/s²");
    assert!(worst < 1e-4, "{worst}");
    near("|J ddq + Jdot dq - xdd_d|", worst, 1.1e-7, 0.05e-7);
}

#[test]
fn ur5_handover_is_tracked_consistently() {
    let doc = PandaDoc {
        task_error: 2.8e-11,
        dq_consistency: 5.7e-6,
        ddq_consistency: 6.3e-5,
        sigma_min: 0.304,
        limit_margin: 1.246,
        velocity_ratio: 0.111,
    };
    check_tracked("ur5_handover", &doc);
}

#[test]
fn null_space_term_lowers_posture_cost_without_disturbing_task() {
    // Warm-start the IK away from the rest posture, so that q_d(0) is an uncomfortable solution
    // of the same task point that the null-space term has to bring back.
    let mut c = case("panda_handover");
    c.problem.q_start += DVector::from_vec(vec![0.3, 0.0, 0.5, 0.0, -0.4, 0.0, 0.8]);
    let mut data = c.model.create_data();
    let on = resolve_redundancy(
        &c.model,
        &mut data,
        &c.problem,
        &RedundancySettings::default(),
    )
    .unwrap();
    let off_settings = RedundancySettings {
        null_gain: 0.0,
        ..Default::default()
    };
    let off = resolve_redundancy(&c.model, &mut data, &c.problem, &off_settings).unwrap();
    let (h_on, h_off) = (on.stats.mean_posture_cost, off.stats.mean_posture_cost);
    eprintln!("mean posture cost: k_null = 2: {h_on:.4e}, k_null = 0: {h_off:.4e}");
    assert!(h_on < 0.8 * h_off, "{h_on} vs {h_off}");
    near("mean posture cost, k_null = 2", h_on, 0.0418, 0.5e-4);
    near("mean posture cost, k_null = 0", h_off, 0.0572, 0.5e-4);
    let end = |r: &RedundancyResult| {
        posture_cost(
            &c.model,
            r.q.last().unwrap().as_slice(),
            c.problem.q_rest.as_slice(),
            &[],
        )
        .unwrap()
    };
    eprintln!("final posture cost: {:.4e} vs {:.4e}", end(&on), end(&off));
    assert!(end(&on) < end(&off));
    assert!(on.stats.max_task_error < 1e-6 && off.stats.max_task_error < 1e-6);
    assert!(on.stats.max_null_task_velocity < 1e-12);
}

#[test]
fn unreachable_path_is_a_status_not_nan() {
    // A straight line from inside the workspace to 1.6 m away (Panda reach ≈ 0.86 m).
    let model = sample_models::panda().unwrap();
    let mut data = model.create_data();
    let a = [0.45, -0.25, 0.35];
    let b = [1.6, 0.0, 0.35];
    let samples = TaskReferenceSamples::from_fn(0.0, 2.0, 1e-3, |t| {
        // Quintic rest-to-rest profile.
        let s = t / 2.0;
        let (p, dp, ddp) = (
            s * s * s * (10.0 - 15.0 * s + 6.0 * s * s),
            30.0 * s * s * (1.0 - s) * (1.0 - s) / 2.0,
            60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / 4.0,
        );
        (
            DVector::from_fn(3, |i, _| a[i] + (b[i] - a[i]) * p),
            DVector::from_fn(3, |i, _| (b[i] - a[i]) * dp),
            DVector::from_fn(3, |i, _| (b[i] - a[i]) * ddp),
        )
    })
    .unwrap();
    let q_ready = DVector::from_vec(vec![
        0.0,
        -FRAC_PI_4,
        0.0,
        -3.0 * FRAC_PI_4,
        0.0,
        FRAC_PI_2,
        FRAC_PI_4,
    ]);
    let problem = RedundancyProblem {
        frame: model.ee_frame(),
        samples,
        q_start: q_ready.clone(),
        q_rest: q_ready,
    };
    let r =
        resolve_redundancy(&model, &mut data, &problem, &RedundancySettings::default()).unwrap();
    eprintln!(
        "unreachable: status {:?}, max task error {:.3} m, sigma_min {:.3e}, damped {}",
        r.status, r.stats.max_task_error, r.stats.min_singular_value, r.stats.damped_samples
    );
    assert_eq!(r.status, RedundancyStatus::TaskErrorExceeded);
    assert!(r.stats.max_task_error > 0.5);
    // docs/PANDA.md: task error 0.65 m, σ_min 1.1e-4 to 2.9e-4 m, 1088 damped samples (the damped
    // path). σ_min is the path's closest approach to the stretched-out singularity, and that is
    // ill-conditioned: a change of one start angle by 1 ulp moves it within that range (so does a
    // `sin_cos` 1 ulp away from glibc's, tried in issue #29). So the start and its seven 1-ulp
    // neighbours are all checked against the range, with a 10 % margin.
    let mut sigmas = vec![r.stats.min_singular_value];
    for j in 0..7 {
        let mut p = problem.clone();
        let v = p.q_start[j];
        p.q_start[j] = if v == 0.0 {
            1e-16
        } else {
            f64::from_bits(v.to_bits() + 1)
        };
        p.q_rest = p.q_start.clone();
        let rj = resolve_redundancy(&model, &mut data, &p, &RedundancySettings::default()).unwrap();
        assert_eq!(rj.status, RedundancyStatus::TaskErrorExceeded);
        near(
            "unreachable task error",
            rj.stats.max_task_error,
            0.654,
            0.0005,
        );
        assert_eq!(rj.stats.damped_samples, 1088);
        sigmas.push(rj.stats.min_singular_value);
    }
    near(
        "unreachable task error",
        r.stats.max_task_error,
        0.654,
        0.0005,
    );
    for (j, s) in sigmas.iter().enumerate() {
        assert!(
            (1.0e-4..=1.8e-4).contains(s),
            "sigma_min {s:e} (perturbation {j}) outside docs/PANDA.md's 1.1e-4 to 1.6e-4"
        );
    }
    let spread =
        sigmas.iter().cloned().fold(0.0, f64::max) / sigmas.iter().cloned().fold(1.0, f64::min);
    // The range is real: the 1-ulp neighbours do not all agree (else the docs' range is stale).
    // (1.42 with hrc's sine and cosine, 2.6 with glibc's; docs/PANDA.md.)
    assert!(spread > 1.3, "sigma_min spread {spread} over {sigmas:?}");
    assert_eq!(r.stats.damped_samples, 1088);
    assert!(r.stats.damped_samples > 0);
    assert!(r.stats.min_singular_value < RedundancySettings::default().singular_threshold);
    for k in 0..r.q.len() {
        assert!(r.q[k]
            .iter()
            .chain(r.dq[k].iter())
            .chain(r.ddq[k].iter())
            .all(|v| v.is_finite()));
    }
    // Start unreachable too: the IK status is reported.
    let mut p2 = problem.clone();
    for x in p2.samples.x.iter_mut() {
        x[0] += 1.2;
    }
    let r2 = resolve_redundancy(&model, &mut data, &p2, &RedundancySettings::default()).unwrap();
    assert_eq!(r2.status, RedundancyStatus::InitialIkNotConverged);
    assert!(r2.q.iter().all(|q| q.iter().all(|v| v.is_finite())));
}

#[test]
fn limits_are_reported_never_silent() {
    // Velocity: the Panda hand-over at 5 % of the URDF velocity limits.
    let c = case("panda_handover");
    let mut data = c.model.create_data();
    let s = RedundancySettings {
        velocity_limit_fraction: 0.05,
        ..Default::default()
    };
    let r = resolve_redundancy(&c.model, &mut data, &c.problem, &s).unwrap();
    assert_eq!(r.status, RedundancyStatus::LimitsViolated);
    assert!(r.stats.velocity_limit_hits > 0);
    assert!(r
        .stats
        .limit_violations
        .iter()
        .any(|v| v.kind == LimitKind::Velocity && v.value.abs() > v.limit.abs()));
    // Scaled: the velocity stays within the reduced limit, the task error is reported.
    let s = RedundancySettings {
        velocity_policy: VelocityLimitPolicy::Scale,
        ..s
    };
    let r = resolve_redundancy(&c.model, &mut data, &c.problem, &s).unwrap();
    let vmax = c.model.velocity_limits();
    for dq in &r.dq {
        for i in 0..7 {
            assert!(dq[i].abs() <= 0.05 * vmax[i] * (1.0 + 1e-12));
        }
    }
    assert!(r.stats.min_velocity_scale < 1.0);
    assert!(r.stats.velocity_limit_hits > 0);
    eprintln!(
        "scaled: status {:?}, task error {:.3e}, min scale {:.3}",
        r.status, r.stats.max_task_error, r.stats.min_velocity_scale
    );
    // Position: a rest posture beyond joint 7's upper limit (joint 7 turns about the TCP axis, so
    // it is free in the null space) drags joint 7 toward it; without the limit term it crosses the
    // limit, which must be reported.
    let mut p = c.problem.clone();
    p.q_rest[6] = 3.5;
    let s = RedundancySettings {
        limit_weight: 0.0,
        null_gain: 5.0,
        ..Default::default()
    };
    let r = resolve_redundancy(&c.model, &mut data, &p, &s).unwrap();
    let upper = c.model.upper_limits()[6];
    let crossed = r.q.iter().any(|q| q[6] > upper);
    assert!(crossed);
    assert_eq!(r.status, RedundancyStatus::LimitsViolated);
    let v = r
        .stats
        .limit_violations
        .iter()
        .find(|v| v.kind == LimitKind::Position && v.joint == 6)
        .unwrap();
    assert!(v.value > v.limit && v.limit == upper);
    // With the default limit weight the band keeps it inside.
    let s = RedundancySettings {
        null_gain: 5.0,
        ..Default::default()
    };
    let r = resolve_redundancy(&c.model, &mut data, &p, &s).unwrap();
    assert!(
        r.q.iter().all(|q| q[6] <= upper),
        "margin {}",
        r.stats.min_limit_margin
    );
    // (The pull toward q_rest,7 = 3.5 rad at k_null = 5 exceeds joint 7's velocity limit at the
    // start; that is reported as a velocity violation.)
    assert!(
        r.stats
            .limit_violations
            .iter()
            .all(|v| v.kind == LimitKind::Velocity),
        "{:?}",
        r.stats.limit_violations
    );
    eprintln!(
        "limit band: joint 7 max {:.4} rad (limit {upper})",
        r.q.iter().map(|q| q[6]).fold(f64::MIN, f64::max)
    );
}

#[test]
fn bad_input_is_an_error() {
    let c = case("ur5_handover");
    let mut data = c.model.create_data();
    let s = RedundancySettings::default();
    let mut p = c.problem.clone();
    p.q_rest = DVector::zeros(5);
    assert!(matches!(
        resolve_redundancy(&c.model, &mut data, &p, &s),
        Err(RobotError::DimensionMismatch {
            what: "q_rest",
            expected: 6,
            found: 5
        })
    ));
    let mut p = c.problem.clone();
    p.q_start = DVector::zeros(7);
    assert!(matches!(
        resolve_redundancy(&c.model, &mut data, &p, &s),
        Err(RobotError::DimensionMismatch {
            what: "q_start",
            ..
        })
    ));
    let mut p = c.problem.clone();
    p.samples.x[10][1] = f64::NAN;
    assert!(matches!(
        resolve_redundancy(&c.model, &mut data, &p, &s),
        Err(RobotError::NonFinite {
            what: "samples.x",
            ..
        })
    ));
    let mut p = c.problem.clone();
    p.samples.xd[3] = DVector::zeros(2);
    assert!(matches!(
        resolve_redundancy(&c.model, &mut data, &p, &s),
        Err(RobotError::DimensionMismatch {
            what: "samples.xd",
            ..
        })
    ));
    let mut p = c.problem.clone();
    p.samples.xdd.pop();
    assert!(matches!(
        resolve_redundancy(&c.model, &mut data, &p, &s),
        Err(RobotError::DimensionMismatch {
            what: "samples.xdd",
            ..
        })
    ));
    let mut p = c.problem.clone();
    p.samples.dt = 0.0;
    assert!(matches!(
        resolve_redundancy(&c.model, &mut data, &p, &s),
        Err(RobotError::InvalidParameter {
            name: "samples.dt",
            ..
        })
    ));
    let mut wrong = sample_models::panda().unwrap().create_data();
    assert!(resolve_redundancy(&c.model, &mut wrong, &c.problem, &s).is_err());
    for (name, bad) in [
        (
            "task_gain",
            RedundancySettings {
                task_gain: -1.0,
                ..Default::default()
            },
        ),
        (
            "limit_band",
            RedundancySettings {
                limit_band: 0.5,
                ..Default::default()
            },
        ),
        (
            "velocity_limit_fraction",
            RedundancySettings {
                velocity_limit_fraction: 0.0,
                ..Default::default()
            },
        ),
        (
            "posture_weights",
            RedundancySettings {
                posture_weights: vec![1.0, f64::NAN],
                ..Default::default()
            },
        ),
        (
            "singular_threshold",
            RedundancySettings {
                singular_threshold: 0.0,
                ..Default::default()
            },
        ),
        (
            "null_gain",
            RedundancySettings {
                null_gain: f64::INFINITY,
                ..Default::default()
            },
        ),
    ] {
        match bad.validate() {
            Err(RobotError::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
    }
    let s = RedundancySettings {
        posture_weights: vec![1.0; 4],
        ..Default::default()
    };
    assert!(matches!(
        resolve_redundancy(&c.model, &mut data, &c.problem, &s),
        Err(RobotError::DimensionMismatch {
            what: "posture_weights",
            ..
        })
    ));
}
