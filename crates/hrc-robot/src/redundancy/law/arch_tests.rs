//! [`Law::eval`]'s two copies of the runtime target-feature dispatch give the same bits.

use super::*;
use crate::redundancy::settings::RedundancySettings;
use hrc_model::simd::dispatch_with;

/// The baseline copy (`dispatch_with(None, …)`) and the AVX2+FMA copy (when the CPU has it) of
/// the law give the same velocities and measurements bit for bit: the Panda's 3-D position task
/// (fixed-size path, kinematics fresh and current) and a 2-D task (the general path), with and
/// without the exact statistics, near and far from the reference, with the null-space term.
#[test]
fn both_copies_of_the_law_give_the_same_bits() {
    let Some(v3) = pulp::x86::V3::try_new() else {
        eprintln!("no AVX2+FMA on this CPU: only the baseline copy exists");
        return;
    };
    let model = crate::sample_models::panda().unwrap();
    let n = model.dof();
    let frame = model.ee_frame();
    let settings = RedundancySettings::default();
    assert!(settings.null_gain > 0.0, "the null-space term is exercised");
    let q_rest = DVector::from_column_slice(&[0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8]);
    let samples = TaskReferenceSamples::from_fn(0.0, 1.0, 0.01, |t| {
        let x = DVector::from_column_slice(&[0.4 + 0.1 * t, 0.1 * t.sin(), 0.5 - 0.05 * t]);
        let xd = DVector::from_column_slice(&[0.1, 0.1 * t.cos(), -0.05]);
        (x, xd, DVector::zeros(3))
    })
    .unwrap();
    let env = Env {
        model: &model,
        samples: &samples,
        piece: None,
    };
    let bits = |out: &DVector<f64>, ev: &Eval| {
        let mut b: Vec<u64> = out.iter().map(|v| v.to_bits()).collect();
        b.extend(
            [
                ev.task_error,
                ev.sigma_min,
                ev.null_task_velocity,
                ev.velocity_ratio,
                ev.scale,
            ]
            .map(f64::to_bits),
        );
        b.push(ev.damped as u64);
        b
    };
    let mut compared = 0;
    for n_e in [3, 2] {
        for (case, q) in [
            [0.1, -0.4, 0.2, -2.0, 0.3, 1.6, 0.7],
            [0.0, 0.0, 0.0, -0.07, 0.0, 0.0, 0.0],
            [1.2, 0.9, -1.1, -1.5, 2.1, 3.0, -2.0],
        ]
        .iter()
        .enumerate()
        {
            let q = DVector::from_column_slice(q);
            for stats in [true, false] {
                for (k, t) in [0.0, 0.37, 0.99].into_iter().enumerate() {
                    let run = |v3: Option<pulp::x86::V3>, current: bool| {
                        let mut law = Law::new(&model, &settings, frame, n_e, &q_rest);
                        let mut data = model.create_data();
                        if current {
                            crate::algorithms::fk_pass(&model, &mut data, q.as_slice());
                            law.kinematics_current = true;
                        }
                        let mut out = DVector::zeros(n);
                        let ev = dispatch_with(
                            v3,
                            EvalOp {
                                law: &mut law,
                                env,
                                data: &mut data,
                                t,
                                q: &q,
                                out: &mut out,
                                stats,
                            },
                        );
                        bits(&out, &ev)
                    };
                    let current = k == 1;
                    assert_eq!(
                        run(None, current),
                        run(Some(v3), current),
                        "n_e {n_e}, q case {case}, stats {stats}, t {t}"
                    );
                    compared += 1;
                }
            }
        }
    }
    assert_eq!(compared, 36);
}
