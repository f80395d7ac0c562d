//! The paper's claims, checked honestly: every number of docs/REPRODUCTION.md §1–§4 that these
//! runs produce is pinned to the precision printed there (run with `--nocapture` to see them).

mod common;
use common::*;
use hrc_control::{ControllerSettings, Feedforward};
use hrc_sim::*;
use nalgebra::Vector2;

fn show(tag: &str, m: &Metrics) {
    eprintln!(
        "{tag:<34} {:<16} {} rms [{:.4}, {:.4}] rms2 [{:.4}, {:.4}] final [{:.4}, {:.4}] peak τ [{:.1}, {:.1}] effort {:.3e} max k_R {:.2} max‖θ̂‖ {:.3} max‖e_c‖ {:.3} tail‖e_c‖ {:.4}",
        m.controller, m.status, m.rms_error[0], m.rms_error[1], m.rms_error_second_half[0], m.rms_error_second_half[1], m.final_error[0], m.final_error[1],
        m.peak_torque[0], m.peak_torque[1], m.effort, m.max_k_r, m.max_theta_norm, m.max_ec_norm, m.ec_norm_tail
    );
}

/// Asserts that `actual` is the number `doc` printed in docs/REPRODUCTION.md, to half a unit of
/// its last printed digit (the precision the docs state).
fn pinned(what: &str, actual: f64, doc: &str) {
    let decimals = doc.split('.').nth(1).map_or(0, str::len) as i32;
    let tol = 0.5 * 10f64.powi(-decimals) * (1.0 + 1e-9);
    let d: f64 = doc.parse().unwrap();
    assert!(
        (actual - d).abs() <= tol,
        "{what}: measured {actual}, docs/REPRODUCTION.md says {doc} (±{tol:e})"
    );
}

/// [`pinned`] for one value per joint.
fn pinned2(what: &str, actual: &[f64], doc: [&str; 2]) {
    for i in 0..2 {
        pinned(&format!("{what} joint {}", i + 1), actual[i], doc[i]);
    }
}

/// One row of REPRODUCTION.md's §1/§2 tables: rms e, rms2 e, final e, peak τ, max k_R.
fn pin_row(tag: &str, m: &Metrics, row: [[&str; 2]; 4], max_k_r: &str) {
    pinned2(&format!("{tag} rms e"), &m.rms_error, row[0]);
    pinned2(&format!("{tag} rms2 e"), &m.rms_error_second_half, row[1]);
    pinned2(&format!("{tag} final e"), &m.final_error, row[2]);
    pinned2(&format!("{tag} peak τ"), &m.peak_torque, row[3]);
    pinned(&format!("{tag} max k_R"), m.max_k_r, max_k_r);
}

#[test]
fn gravity_load_met_by_the_paper_gains() {
    let plan = paper_plan(10.0);
    let p2 = hrc_robot::Planar2::new(hrc_robot::Planar2Params::default()).unwrap();
    // (m1 lc1 + m2 L1) g = 7.5 · 9.81 = 73.6 N·m: the link-1 term of G1, reached with link 1
    // horizontal and link 2 vertical (its weight then has no lever arm about joint 1).
    let coeff = (5.0 * 0.5 + 5.0 * 1.0) * 9.81;
    let g_link1 = p2.gravity(&Vector2::new(0.0, std::f64::consts::FRAC_PI_2));
    assert!((g_link1[0] - coeff).abs() < 1e-9, "{g_link1:?}");
    assert!(g_link1[1].abs() < 1e-9, "{g_link1:?}");
    let r = robot();
    let tr = JointTrajectory::build(&plan, &r, 1e-3, 10_001, &ReferenceOptions::default()).unwrap();
    let g_of = |k: usize| p2.gravity(&Vector2::new(tr.q_d[2 * k], tr.q_d[2 * k + 1]));
    let g_start = g_of(0);
    let g_goal = g_of(10_000);
    let g_max = (0..10_001).map(|k| g_of(k)[0].abs()).fold(0.0, f64::max);
    let g_q0 = p2.gravity(&Vector2::new(0.5, 1.0));
    eprintln!("G(q_d(0)) = {g_start:?}, G(q_d(tf)) = {g_goal:?}, max |G1| on the path = {g_max:.2} N·m, G(q(0)) = {g_q0:?}");
    // At the paper's q(0) joint 1 carries 66 N·m; k_rc = 50 alone needs e_c ≈ 1.3 rad/s to hold it.
    assert!((g_q0[0] - 66.30).abs() < 0.01, "{g_q0:?}");
    assert!(g_max > 45.0 && g_max < coeff, "{g_max}");
}

#[test]
fn literal_parameters_do_not_track_closely() {
    let plan = paper_plan(10.0);
    let res = run(
        &plan,
        &ControllerSettings::default(),
        &SimSettings::default(),
    );
    show("literal (ζ 0.1, b 2, tf 10)", &res.metrics);
    let lit = [
        ["0.731", "0.422"],
        ["0.561", "0.062"],
        ["0.075", "0.058"],
        ["85.9", "28.0"],
    ];
    pin_row("literal", &res.metrics, lit, "280.5");
    pinned("literal max ‖θ̂‖", res.metrics.max_theta_norm, "8.58");
    pinned("start mismatch", res.start_mismatch, "1.52");
    eprintln!(
        "start mismatch ‖FK(q(0)) − x0‖ = {:.4} m; reference {:?}",
        res.start_mismatch, res.reference
    );
    assert!(res.status.is_ok());
    assert!(res.start_mismatch > 1.5);
    // Honest outcome: with ζ = 0.1 the error decays like (1 − ζt) e^{−ζt}; the claim fails.
    assert!(res.metrics.rms_error_second_half[0] > 0.1);
    let on_ref = run(
        &plan,
        &ControllerSettings::default(),
        &SimSettings {
            start_on_reference: true,
            ..Default::default()
        },
    );
    show("literal, start on reference", &on_ref.metrics);
    let on = [
        ["0.339", "0.281"],
        ["0.375", "0.257"],
        ["0.054", "0.049"],
        ["59.1", "27.7"],
    ];
    pin_row("literal on reference", &on_ref.metrics, on, "239.4");
    pinned(
        "on reference max ‖θ̂‖",
        on_ref.metrics.max_theta_norm,
        "6.77",
    );
}

#[test]
fn recommended_configuration_meets_the_claim() {
    let plan = paper_plan(10.0);
    let res = run(&plan, &recommended(), &SimSettings::default());
    show("recommended (ζ 2, G ff)", &res.metrics);
    assert!(res.status.is_ok());
    let rec = [
        ["0.086", "0.118"],
        ["0.0066", "0.0028"],
        ["0.0064", "0.0024"],
        ["221.4", "192.8"],
    ];
    pin_row("recommended", &res.metrics, rec, "182.3");
    for i in 0..2 {
        assert!(
            res.metrics.final_error[i] <= 0.01,
            "final error joint {}: {}",
            i + 1,
            res.metrics.final_error[i]
        );
        assert!(
            res.metrics.rms_error_second_half[i] <= 0.02,
            "rms2 joint {}: {}",
            i + 1,
            res.metrics.rms_error_second_half[i]
        );
    }
}

/// Theorem 1: over 100 s holding the goal, θ̂, k_R, τ and e_c stay bounded and e_c settles in a
/// neighbourhood of zero; with σ = 0 the weights only grow.
#[test]
fn theorem1_bounded_signals_over_100s() {
    let plan = paper_plan(10.0);
    let ss = SimSettings {
        duration: Some(100.0),
        ..Default::default()
    };
    for (tag, cs) in [
        ("literal", ControllerSettings::default()),
        ("recommended", recommended()),
    ] {
        let res = run(&plan, &cs, &ss);
        assert!(res.status.is_ok(), "{tag}: {}", res.status);
        show(&format!("100 s {tag}, σ = 0.1"), &res.metrics);
        let s = &res.series;
        let n = s.len();
        assert_eq!(n, 100_001);
        // Bounded: the last 50 s never exceed the first 50 s (no growth), and everything is finite.
        let max_over =
            |v: &[f64], a: usize, b: usize| v[a..b].iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let (th1, th2) = (
            max_over(&s.theta_norm, 0, n / 2),
            max_over(&s.theta_norm, n / 2, n),
        );
        let (kr1, kr2) = (max_over(&s.k_r, 0, n / 2), max_over(&s.k_r, n / 2, n));
        let (ta1, ta2) = (
            max_over(&s.tau, 0, s.tau.len() / 2),
            max_over(&s.tau, s.tau.len() / 2, s.tau.len()),
        );
        assert!(
            th2 <= th1 && kr2 <= kr1 && ta2 <= ta1,
            "{tag}: growth θ̂ {th1}→{th2}, k_R {kr1}→{kr2}, τ {ta1}→{ta2}"
        );
        // Leakage: θ̂ settles at the equilibrium α‖e_c‖²φ/σ of the static load (no drift).
        let (a, b) = (s.theta_norm[n - 10_001], s.theta_norm[n - 1]);
        assert!(
            (a - b).abs() <= 0.05 * b || b < 0.01 * th1,
            "{tag}: ‖θ̂‖ still moving: {a} → {b}"
        );
        // e_c settles: its tail is the static load held by the integral, G(q)−Jᵀf_h over k_rc + k_R.
        let ec_end = (s.row(&s.e_c, n - 1)[0].powi(2) + s.row(&s.e_c, n - 1)[1].powi(2)).sqrt();
        eprintln!("{tag}: ‖e_c(100 s)‖ = {ec_end:.4} rad/s, final e = {:?}, ‖θ̂(100)‖ = {:.3e}, k_R(100) = {:.3e}", s.row(&s.e, n - 1), s.theta_norm[n - 1], s.k_r[n - 1]);
        assert!(res.metrics.ec_norm_tail < 2.0, "{tag}");
        let m = &res.metrics;
        if tag == "literal" {
            pinned("T1 literal max ‖θ̂‖", m.max_theta_norm, "8.58");
            pinned("T1 literal max k_R", m.max_k_r, "280.5");
            pinned2("T1 literal peak τ", &m.peak_torque, ["85.9", "28.0"]);
            pinned("T1 literal max ‖e_c‖", m.max_ec_norm, "0.686");
            pinned("T1 literal ‖e_c(100)‖", ec_end, "0.117");
            pinned2("T1 literal final e", &m.final_error, ["0.0034", "0.0017"]);
            pinned("T1 literal ‖θ̂(100)‖", s.theta_norm[n - 1], "4.93");
        } else {
            pinned("T1 recommended max ‖θ̂‖", m.max_theta_norm, "5.33");
            pinned("T1 recommended max k_R", m.max_k_r, "182.3");
            pinned2("T1 recommended peak τ", &m.peak_torque, ["221.4", "192.8"]);
            pinned("T1 recommended max ‖e_c‖", m.max_ec_norm, "4.42");
            assert!(ec_end < 1e-4, "{ec_end}");
            assert!(
                m.final_error.iter().all(|e| *e < 1e-14),
                "{:?}",
                m.final_error
            );
            let th = s.theta_norm[n - 1];
            assert!((th - 2.8e-4).abs() <= 0.05e-4, "‖θ̂(100)‖ = {th}");
        }
        assert!(
            res.metrics.final_error.iter().all(|e| *e < 1e-2),
            "{tag}: {:?}",
            res.metrics.final_error
        );
        // σ = 0: no leakage; θ̂ is nondecreasing (φ > 0), so it keeps the largest value it reached.
        let cs0 = ControllerSettings {
            sigma: 0.0,
            ..cs.clone()
        };
        let r0 = run(&plan, &cs0, &ss);
        show(&format!("100 s {tag}, σ = 0"), &r0.metrics);
        let s0 = &r0.series;
        assert!(r0.status.is_ok());
        assert!(
            s0.theta_norm.windows(2).all(|w| w[1] >= w[0] - 1e-12),
            "{tag}: θ̂ decreased with σ = 0"
        );
        let m0 = s0.len();
        assert!(s0.theta_norm[m0 - 1] > 2.0 * s.theta_norm[n - 1]);
        if tag == "literal" {
            // Without gravity compensation e_c does not vanish (static load held by the
            // integral), so with σ = 0 θ̂ drifts without bound.
            assert!(
                s0.theta_norm[m0 - 1] > s0.theta_norm[m0 - 10_001] + 1e-3,
                "{tag}: σ = 0 stopped growing"
            );
        }
        eprintln!(
            "{tag}: σ = 0 keeps ‖θ̂(100)‖ = {:.3}, k_R(100) = {:.2}",
            s0.theta_norm[s0.len() - 1],
            s0.k_r[s0.len() - 1]
        );
        let (th0, kr0) = (s0.theta_norm[m0 - 1], s0.k_r[m0 - 1]);
        if tag == "literal" {
            pinned("σ = 0 literal ‖θ̂(100)‖", th0, "19.0");
            pinned("σ = 0 literal k_R(100)", kr0, "674");
        } else {
            pinned("σ = 0 recommended ‖θ̂(100)‖", th0, "5.63");
            pinned("σ = 0 recommended k_R(100)", kr0, "199.6");
        }
    }
}

/// REPRODUCTION.md §4: rms2 (joint 1, 2) / final (joint 1, 2) per controller, for the columns
/// literal nominal, literal +3 kg, recommended nominal, recommended +3 kg.
const COMPARE_TABLE: [(&str, [[&str; 4]; 4]); 4] = [
    (
        "neuro_pid",
        [
            ["0.561", "0.062", "0.075", "0.058"],
            ["0.565", "0.102", "0.126", "0.112"],
            ["0.0066", "0.0028", "0.0064", "0.0024"],
            ["0.0059", "0.0120", "0.0064", "0.0058"],
        ],
    ),
    (
        "fixed_pid",
        [
            ["3.37", "1.59", "4.29", "1.01"],
            ["4.01", "2.48", "5.60", "2.44"],
            ["0.0211", "0.0095", "0.0141", "0.0062"],
            ["0.0349", "0.0752", "0.0391", "0.0283"],
        ],
    ),
    (
        "pd_gravity",
        [PDG_NOMINAL, PDG_PAYLOAD, PDG_NOMINAL, PDG_PAYLOAD],
    ),
    (
        "computed_torque",
        [CTC_NOMINAL, CTC_PAYLOAD, CTC_NOMINAL, CTC_PAYLOAD],
    ),
];
/// PD + G and computed torque ignore ζ, k_rc and the feed-forward: "(same)" in both settings.
const PDG_NOMINAL: [&str; 4] = ["0.045", "0.022", "0.030", "0.019"];
const PDG_PAYLOAD: [&str; 4] = ["0.089", "0.233", "0.167", "0.328"];
const CTC_NOMINAL: [&str; 4] = ["0.0006", "0.0016", "0.0000", "0.0001"];
const CTC_PAYLOAD: [&str; 4] = ["0.069", "0.201", "0.020", "0.224"];

#[test]
fn compare_table_nominal_and_payload() {
    let plan = paper_plan(10.0);
    let r = robot();
    let ratios = ["0.167", "0.141", "0.311", "0.170"];
    let mut col = 0;
    for (tag, cs) in [
        ("literal", ControllerSettings::default()),
        ("recommended", recommended()),
    ] {
        for payload in [0.0, 3.0] {
            let ss = SimSettings {
                payload_kg: payload,
                ..Default::default()
            };
            let t =
                compare_controllers(&plan, &r, &plant_model(&r, &ss).unwrap(), &cs, &ss).unwrap();
            assert_eq!(t.rows.len(), 4);
            for m in &t.rows {
                show(&format!("{tag}, payload {payload} kg"), m);
            }
            let (na, fx) = (t.row("neuro_pid").unwrap(), t.row("fixed_pid").unwrap());
            let ratio = na.rms_error_second_half[0] / fx.rms_error_second_half[0];
            eprintln!("{tag}, payload {payload} kg: neuro/fixed rms2 joint 1 = {ratio:.3}");
            for (name, cols) in COMPARE_TABLE {
                let m = t.row(name).unwrap();
                let d = cols[col];
                let what = format!("{name}, {tag}, payload {payload} kg");
                pinned2(
                    &format!("{what} rms2"),
                    &m.rms_error_second_half,
                    [d[0], d[1]],
                );
                pinned2(&format!("{what} final"), &m.final_error, [d[2], d[3]]);
            }
            pinned(&format!("{tag} {payload} kg ratio"), ratio, ratios[col]);
            col += 1;
            // The adaptive gain never makes the same-k_rc PID worse on this scenario.
            assert!(ratio <= 1.0, "{tag} payload {payload}: ratio {ratio}");
            // Computed torque with the exact model tracks closely (the human force Jᵀf_h is an
            // unmodelled disturbance for it, hence not exact).
            if payload == 0.0 {
                let ctc = t.row("computed_torque").unwrap();
                assert!(
                    ctc.rms_error_second_half.iter().all(|e| *e < 5e-3),
                    "{:?}",
                    ctc.rms_error_second_half
                );
            }
        }
    }
    // Link-mass mismatch (+30 % on both links) runs too.
    let ss = SimSettings {
        link_mass_scale: vec![1.3, 1.3],
        ..Default::default()
    };
    let t = compare_controllers(
        &plan,
        &r,
        &plant_model(&r, &ss).unwrap(),
        &recommended(),
        &ss,
    )
    .unwrap();
    for m in &t.rows {
        show("recommended, links +30 %", m);
    }
    for (name, doc) in [
        ("neuro_pid", ["0.011", "0.006"]),
        ("fixed_pid", ["0.043", "0.025"]),
        ("computed_torque", ["0.020", "0.035"]),
    ] {
        let m = t.row(name).unwrap();
        pinned2(
            &format!("{name}, links +30 % rms2"),
            &m.rms_error_second_half,
            doc,
        );
    }
}

#[test]
fn rbf_design_and_horizon_sensitivity() {
    // Documented in REPRODUCTION.md; here only the direction: narrow widths switch adaptation off.
    let plan = paper_plan(10.0);
    let ss = SimSettings::default();
    let narrow = ControllerSettings {
        rbf: hrc_control::RbfSettings {
            width: 0.1,
            ..Default::default()
        },
        ..Default::default()
    };
    let wide = ControllerSettings {
        rbf: hrc_control::RbfSettings {
            width: 20.0,
            ..Default::default()
        },
        ..Default::default()
    };
    let (a, b) = (run(&plan, &narrow, &ss), run(&plan, &wide, &ss));
    show("literal, b = 0.1", &a.metrics);
    show("literal, b = 20", &b.metrics);
    assert!(a.metrics.max_k_r < 1e-3);
    pinned2(
        "b = 0.1 rms2",
        &a.metrics.rms_error_second_half,
        ["3.37", "1.59"],
    );
    pinned2(
        "b = 20 rms2",
        &b.metrics.rms_error_second_half,
        ["0.444", "0.060"],
    );
    assert!(b.metrics.rms_error[0] < 0.5 * a.metrics.rms_error[0]);
    let gff = ControllerSettings {
        feedforward: Feedforward::Gravity,
        ..Default::default()
    };
    show("literal + gravity ff", &run(&plan, &gff, &ss).metrics);
}
