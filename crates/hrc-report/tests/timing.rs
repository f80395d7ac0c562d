//! Timed measurement of the whole report stage (10 s plan at 1 kHz); prints the numbers.
//! Run with `cargo test -p hrc-report --release --test timing -- --nocapture` for release numbers.

mod common;
use hrc_report::*;
use std::time::Instant;

#[test]
fn report_stage_for_10k_samples_is_fast() {
    let (p, tr, a) = common::big_inputs(10_001);
    let compare = vec![
        NamedTracking::new("neuro-PID", tr.clone()),
        NamedTracking::new("PD", common::scaled(&tr, 1.7)),
    ];
    // Warm-up (font registration, page faults).
    let _ = render(&fig1_xy(&p, &FigureOptions::default()).unwrap()).unwrap();

    let t0 = Instant::now();
    let o = FigureOptions::default();
    let specs = standard_figures(Some(&p), Some(&tr), &[], &o).unwrap();
    let figs: Vec<Figure> = specs.iter().map(|s| render(s).unwrap()).collect();
    let t_figs = t0.elapsed();
    let t1 = Instant::now();
    let gif = arm_gif(&a, &AnimationOptions::default()).unwrap();
    let t_gif = t1.elapsed();
    let t2 = Instant::now();
    let html = report_html(&ReportInput {
        figures: figs.clone(),
        animation_gif: Some(gif.clone()),
        ..common::meta()
    })
    .unwrap();
    let t_html = t2.elapsed();
    let t3 = Instant::now();
    let files = common::full_report(&p, &tr, &compare, &a);
    let t_full = t3.elapsed();
    let total: usize = files.iter().map(|f| f.bytes.len()).sum();
    println!(
        "report timing (10001 samples, {} figures): figures sequential {:.0} ms, gif {:.0} ms ({} kB), html {:.1} ms ({} kB); \
         build_report with compare figure (parallel) {:.0} ms, {} files, {} kB",
        figs.len(),
        t_figs.as_secs_f64() * 1e3,
        t_gif.as_secs_f64() * 1e3,
        gif.len() / 1024,
        t_html.as_secs_f64() * 1e3,
        html.len() / 1024,
        t_full.as_secs_f64() * 1e3,
        files.len(),
        total / 1024
    );
    assert!(
        gif.len() < 2 * 1024 * 1024,
        "GIF too large: {} bytes",
        gif.len()
    );
    // Generous bound for the shared 2-core machine in the test profile (opt-level 2).
    assert!(t_full.as_secs_f64() < 6.0, "report stage took {t_full:?}");
}
