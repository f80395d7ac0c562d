//! Documented experiments behind docs/REPRODUCTION.md (run with `cargo test -p hrc-sim --test
//! experiments -- --ignored --nocapture`). They print tables; the asserted claims are in the other
//! test files.

mod common;
use common::*;
use hrc_control::{ControllerSettings, Feedforward, RbfLayout, RbfSettings};
use hrc_sim::SimSettings;

fn line(tag: &str, r: &hrc_sim::SimResult) {
    let m = &r.metrics;
    println!(
        "{tag:<48} {:<10} rms {:7.4} {:7.4} rms2 {:7.4} {:7.4} fin {:7.4} {:7.4} peak {:7.1} {:7.1} maxkR {:9.3} |th| {:9.3} ec_tail {:8.4}",
        if r.status.is_ok() { "ok".to_string() } else { format!("{}", r.status) },
        m.rms_error[0], m.rms_error[1], m.rms_error_second_half[0], m.rms_error_second_half[1], m.final_error[0], m.final_error[1],
        m.peak_torque[0], m.peak_torque[1], m.max_k_r, m.max_theta_norm, m.ec_norm_tail
    );
}

#[test]
#[ignore]
fn literal_parameters() {
    let plan = paper_plan(10.0);
    let ss = SimSettings::default();
    let r = run(&plan, &ControllerSettings::default(), &ss);
    println!(
        "start mismatch {} m, reference {:?}",
        r.start_mismatch, r.reference
    );
    line("literal default", &r);
    for layout in [RbfLayout::Diagonal, RbfLayout::Origin, RbfLayout::Halton] {
        for range in [0.5, 1.0, 3.0] {
            for width in [0.1, 0.5, 1.0, 2.0, 5.0, 20.0] {
                let cs = ControllerSettings {
                    rbf: RbfSettings {
                        layout,
                        center_range: range,
                        width,
                        ..Default::default()
                    },
                    ..Default::default()
                };
                line(
                    &format!("{layout:?} r={range} b={width}"),
                    &run(&plan, &cs, &ss),
                );
            }
        }
    }
    for tf in [5.0, 10.0, 20.0, 40.0] {
        let plan = paper_plan(tf);
        line(
            &format!("literal tf={tf}"),
            &run(&plan, &ControllerSettings::default(), &ss),
        );
        line(
            &format!("literal tf={tf} start_on_ref"),
            &run(
                &plan,
                &ControllerSettings::default(),
                &SimSettings {
                    start_on_reference: true,
                    ..ss.clone()
                },
            ),
        );
    }
}

#[test]
#[ignore]
fn recommended_search() {
    let plan = paper_plan(10.0);
    let ss = SimSettings::default();
    for zeta in [0.1, 0.5, 1.0, 2.0, 3.0, 5.0] {
        for ff in [Feedforward::None, Feedforward::Gravity] {
            for b in [1.0, 2.0, 5.0] {
                let cs = ControllerSettings {
                    zeta,
                    feedforward: ff,
                    rbf: RbfSettings {
                        width: b,
                        ..Default::default()
                    },
                    ..Default::default()
                };
                line(
                    &format!("zeta={zeta} ff={ff:?} b={b}"),
                    &run(&plan, &cs, &ss),
                );
                let cs = ControllerSettings { alpha: 0.0, ..cs };
                line(
                    &format!("  fixed zeta={zeta} ff={ff:?}"),
                    &run(&plan, &cs, &ss),
                );
            }
        }
    }
}
