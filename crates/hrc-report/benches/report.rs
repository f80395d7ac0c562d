//! Times the whole report stage for a 10 s plan at 1 kHz.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use hrc_report::NamedTracking;

#[path = "../tests/common/mod.rs"]
mod common;

fn bench(c: &mut Criterion) {
    let (plan, tr, arm) = common::big_inputs(10_001);
    let compare = vec![
        NamedTracking::new("neuro-PID", tr.clone()),
        NamedTracking::new("PD", common::scaled(&tr, 1.7)),
    ];
    let mut g = c.benchmark_group("report");
    g.sample_size(10);
    g.bench_function("six_figures_gif_html_10k", |b| {
        b.iter(|| common::full_report(&plan, &tr, &compare, &arm))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
