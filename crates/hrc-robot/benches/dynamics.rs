//! Criterion benches: Panda RNEA / CRBA / ABA / Coriolis / `J M⁻¹ Jᵀ`, planar2 closed form, and
//! the batch RNEA (`rnea_batch`, one thread) against a loop over the scalar `rnea`
//! (`rnea_batch_scalar`) on 10 000 Panda states.
#![allow(missing_docs)] // criterion_group! generates an undocumented fn

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use hrc_robot::*;
use nalgebra::Vector2;

fn benches(c: &mut Criterion) {
    let model = sample_models::panda().unwrap();
    let mut data = model.create_data();
    let q = [0.1, -0.4, 0.2, -2.0, 0.3, 1.6, 0.7];
    let dq = [0.3, -0.2, 0.1, 0.4, -0.5, 0.2, 0.1];
    let ddq = [1.0, -0.5, 0.3, 0.2, -0.1, 0.6, -0.4];
    c.bench_function("panda_rnea", |b| {
        b.iter(|| {
            rnea(
                &model,
                &mut data,
                black_box(&q),
                black_box(&dq),
                black_box(&ddq),
            )
            .unwrap()[0]
        })
    });
    c.bench_function("panda_crba", |b| {
        b.iter(|| crba(&model, &mut data, black_box(&q)).unwrap()[(0, 0)])
    });
    c.bench_function("panda_gravity", |b| {
        b.iter(|| gravity(&model, &mut data, black_box(&q)).unwrap()[0])
    });
    c.bench_function("panda_aba", |b| {
        b.iter(|| {
            aba(
                &model,
                &mut data,
                black_box(&q),
                black_box(&dq),
                black_box(&ddq),
            )
            .unwrap()[0]
        })
    });
    c.bench_function("panda_coriolis_matrix", |b| {
        b.iter(|| {
            coriolis_matrix(&model, &mut data, black_box(&q), black_box(&dq)).unwrap()[(0, 0)]
        })
    });
    let ee = model.ee_frame();
    c.bench_function("panda_frame_jacobian", |b| {
        b.iter(|| frame_jacobian(&model, &mut data, black_box(&q), ee).unwrap()[(0, 0)])
    });
    // `J M⁻¹ Jᵀ` of the end-effector position (the ISO/TS 15066 check's effective mass).
    let mut task = InverseTaskInertia::new(&model, ee, 3).unwrap();
    c.bench_function("panda_inverse_task_inertia", |b| {
        b.iter(|| {
            task.update(&model, &mut data, black_box(&q)).unwrap();
            task.matrix()[(0, 0)]
        })
    });
    // A 33-DOF random tree (41 links, fixed/prismatic/revolute; fixtures/robot/trees).
    let tree = RobotModel::from_urdf_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/robot/trees/urdf/tree100.urdf"
    ))
    .unwrap();
    let mut td = tree.create_data();
    let n = tree.dof();
    let tq: Vec<f64> = (0..n).map(|i| 0.3 * ((i as f64) * 0.7).sin()).collect();
    let tdq: Vec<f64> = (0..n).map(|i| 0.5 * ((i as f64) * 1.3).cos()).collect();
    c.bench_function("tree33_rnea", |b| {
        b.iter(|| {
            rnea(
                &tree,
                &mut td,
                black_box(&tq),
                black_box(&tdq),
                black_box(&tdq),
            )
            .unwrap()[0]
        })
    });
    c.bench_function("tree33_crba", |b| {
        b.iter(|| crba(&tree, &mut td, black_box(&tq)).unwrap()[(0, 0)])
    });
    c.bench_function("tree33_aba", |b| {
        b.iter(|| {
            aba(
                &tree,
                &mut td,
                black_box(&tq),
                black_box(&tdq),
                black_box(&tdq),
            )
            .unwrap()[0]
        })
    });
    let p2 = Planar2::new(Planar2Params::default()).unwrap();
    c.bench_function("planar2_closed_form_mcg", |b| {
        b.iter(|| {
            let q = black_box(Vector2::new(0.5, 1.0));
            let dq = black_box(Vector2::new(0.1, -0.2));
            (p2.mass_matrix(&q), p2.coriolis(&q, &dq), p2.gravity(&q))
        })
    });
}

/// 10 000 Panda states (deterministic, within ±π, ±2 rad/s, ±3 rad/s²): `rnea_batch` on one
/// thread against a loop over `rnea`.
fn batch(c: &mut Criterion) {
    let model = sample_models::panda().unwrap();
    let (rows, n) = (10_000, model.dof());
    let val = |k: usize, s: f64| s * ((k as f64) * 0.618_034).fract().mul_add(2.0, -1.0);
    let q: Vec<f64> = (0..rows * n).map(|k| val(k, 3.1)).collect();
    let dq: Vec<f64> = (0..rows * n).map(|k| val(k + 7, 2.0)).collect();
    let ddq: Vec<f64> = (0..rows * n).map(|k| val(k + 13, 3.0)).collect();
    let mut tau = vec![0.0; rows * n];
    let mut g = c.benchmark_group("panda_rnea_10000");
    g.bench_function("batch", |b| {
        b.iter(|| {
            let st = BatchStates {
                q: black_box(&q),
                dq: black_box(&dq),
                ddq: black_box(&ddq),
            };
            rnea_batch(&model, st, &mut tau).unwrap();
            tau[0]
        })
    });
    let mut data = model.create_data();
    g.bench_function("scalar_loop", |b| {
        b.iter(|| {
            for k in 0..rows {
                let r = k * n..(k + 1) * n;
                let t = rnea(
                    &model,
                    &mut data,
                    &q[r.clone()],
                    &dq[r.clone()],
                    &ddq[r.clone()],
                );
                tau[r].copy_from_slice(t.unwrap().as_slice());
            }
            tau[0]
        })
    });
    g.finish();
}

criterion_group!(dynamics, benches, batch);
criterion_main!(dynamics);
