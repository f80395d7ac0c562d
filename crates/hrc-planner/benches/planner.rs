//! Planner benches: the whole plan (solve + 1 kHz sampling) of the paper scenario, the horizon scaling,
//! and the three methods side by side.
#![allow(missing_docs)]

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use hrc_planner::{plan_interaction, time_grid, Method, RiccatiSettings};

#[path = "../tests/common/mod.rs"]
mod common;
use common::{paper_boundary, paper_model};

fn whole_plan(c: &mut Criterion) {
    let model = paper_model();
    let mut g = c.benchmark_group("paper_plan_1khz");
    for method in [Method::TwoSweep, Method::Forward, Method::Backward] {
        for tf in [10.0, 100.0, 1000.0] {
            if tf > 10.0 && method != Method::Forward {
                continue;
            }
            let bd = paper_boundary(tf);
            let s = RiccatiSettings {
                method,
                ..Default::default()
            };
            let times = time_grid(0.0, tf, 1e-3).unwrap();
            g.bench_function(format!("{method:?}/tf={tf}"), |b| {
                b.iter(|| {
                    let p = plan_interaction(&model, black_box(&bd), &s).unwrap();
                    black_box(p.sample(&times))
                })
            });
        }
    }
    g.finish();
    let mut g = c.benchmark_group("paper_solve_only");
    for tf in [10.0, 100.0, 1000.0] {
        let bd = paper_boundary(tf);
        let s = RiccatiSettings::default();
        g.bench_function(format!("Forward/tf={tf}"), |b| {
            b.iter(|| black_box(plan_interaction(&model, black_box(&bd), &s).unwrap().cost()))
        });
    }
    g.finish();
}

fn online(c: &mut Criterion) {
    use hrc_planner::{LtvProblem, OnlinePlanner};
    use nalgebra::SVector;
    let sys = std::sync::Arc::new(paper_model().system::<6, 2>().unwrap());
    let bd = paper_boundary(10.0);
    let mut op = OnlinePlanner::new(
        &LtvProblem {
            system: sys,
            boundary: bd.clone(),
        },
        &RiccatiSettings::default(),
    )
    .unwrap();
    let x = SVector::<f64, 6>::from_column_slice(&[-0.3, 0.8, 0.1, -0.2, 0.05, 0.0]);
    let mut k = 0usize;
    c.bench_function("online/tick", |b| {
        b.iter(|| {
            k = (k + 1) % 9000;
            black_box(op.tick(k as f64 * 1e-3, black_box(&x), 1e-3))
        })
    });
    c.bench_function("online/resweep_from_t4", |b| {
        b.iter(|| black_box(op.resweep(4.0, &x, &bd, None).unwrap()))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).warm_up_time(std::time::Duration::from_secs(1)).measurement_time(std::time::Duration::from_secs(3));
    targets = whole_plan, online
}
criterion_main!(benches);
