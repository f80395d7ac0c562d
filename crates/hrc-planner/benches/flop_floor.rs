//! The paper plan against its flop floor (issue #29 item 4; docs/BENCHMARKS.md, "Planner against
//! its flop floor"): in interleaved rounds, the whole plan (solve and 1 kHz sampling, as
//! `benches/planner.rs`'s `paper_plan_1khz/Forward/tf=10`) and a kernel that runs the core at its
//! peak double-precision rate (12 independent chains of 4-wide fused multiply-adds, AVX2+FMA through
//! pulp's runtime detection; 2 flops each). The floor is the plan's flop count
//! (`tests/common/flops.rs`) at that peak rate. Prints the figures, and with `--json PATH` writes
//! them. `cargo bench -p hrc-planner --bench flop_floor [-- --rounds 15]`.
#![allow(missing_docs)]

use std::hint::black_box;
use std::time::Instant;

use hrc_planner::{plan_interaction, time_grid, RiccatiSettings};

#[path = "../tests/common/mod.rs"]
mod common;
#[path = "../tests/common/flops.rs"]
mod flops;

/// `iters` rounds of 12 independent fused multiply-adds on full vectors; returns (flops, a sum
/// that keeps them live).
struct Peak {
    iters: usize,
}

impl pulp::WithSimd for Peak {
    type Output = (f64, f64);
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> (f64, f64) {
        let lanes = (std::mem::size_of::<S::f64s>() / 8) as f64;
        let a = simd.splat_f64s(black_box(1.0 - 1e-12));
        let b = simd.splat_f64s(black_box(1e-12));
        let mut acc = [simd.splat_f64s(0.5); 12];
        for _ in 0..self.iters {
            for x in acc.iter_mut() {
                *x = simd.mul_add_f64s(*x, a, b);
            }
        }
        let sum = acc.iter().map(|&x| simd.reduce_sum_f64s(x)).sum();
        (self.iters as f64 * 12.0 * lanes * 2.0, sum)
    }
}

fn peak_rate(iters: usize) -> f64 {
    let t = Instant::now();
    let (flops, sum) = pulp::Arch::new().dispatch(Peak { iters });
    let s = t.elapsed().as_secs_f64();
    black_box(sum);
    flops / s
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut rounds = 15usize;
    let mut json = None;
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "--rounds" => {
                rounds = args
                    .get(i + 1)
                    .and_then(|v| v.parse().ok())
                    .filter(|&r| r >= 1)
                    .unwrap_or_else(|| {
                        eprintln!("flop_floor: --rounds: expected an integer of at least 1");
                        std::process::exit(2)
                    });
                i += 1;
            }
            "--json" => {
                // `cargo bench` appends `--bench`: a flag is not a path.
                json = Some(
                    args.get(i + 1)
                        .filter(|v| !v.starts_with("--"))
                        .cloned()
                        .unwrap_or_else(|| {
                            eprintln!("flop_floor: --json: expected a file path");
                            std::process::exit(2)
                        }),
                );
                i += 1;
            }
            _ => {} // cargo bench passes --bench
        }
        i += 1;
    }
    let model = common::paper_model();
    let bd = common::paper_boundary(10.0);
    let settings = RiccatiSettings::default();
    let times = time_grid(0.0, 10.0, 1e-3).unwrap();
    let plan = plan_interaction(&model, &bd, &settings).unwrap();
    let st = plan.stats();
    let count = flops::count(
        st.forward_steps as u64,
        st.costate_steps as u64,
        st.rejected_steps as u64,
        times.len() as u64,
    );
    let (mut plan_s, mut rate) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        // The best of 20 plans, then the best of 5 peak runs of about 2 ms each.
        let best = (0..20)
            .map(|_| {
                let t = Instant::now();
                let p = plan_interaction(&model, black_box(&bd), &settings).unwrap();
                black_box(p.sample(&times));
                t.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min);
        plan_s.push(best);
        rate.push((0..5).map(|_| peak_rate(4000)).fold(0.0, f64::max));
    }
    let flops_mid = 0.5 * (count.solve_min + count.solve_max) as f64 + count.sampling as f64;
    let ratios: Vec<f64> = plan_s
        .iter()
        .zip(&rate)
        .map(|(t, r)| t / (flops_mid / r))
        .collect();
    let plan_min = plan_s.iter().copied().fold(f64::INFINITY, f64::min);
    let rate_max = rate.iter().copied().fold(0.0, f64::max);
    let ratio_min = ratios.iter().copied().fold(f64::INFINITY, f64::min);
    let (plan_med, rate_med, ratio_med) = (
        median(&mut plan_s.clone()),
        median(&mut rate.clone()),
        median(&mut ratios.clone()),
    );
    println!(
        "paper plan (solve {:.3}-{:.3} M flops, sampling {:.3} M flops): min {:.1} us, median {:.1} us",
        count.solve_min as f64 / 1e6,
        count.solve_max as f64 / 1e6,
        count.sampling as f64 / 1e6,
        plan_min * 1e6,
        plan_med * 1e6
    );
    println!(
        "peak rate: max {:.2} GFLOP/s, median {:.2} GFLOP/s; floor {:.1} us at the median rate",
        rate_max / 1e9,
        rate_med / 1e9,
        flops_mid / rate_med * 1e6
    );
    println!("plan / floor, per round: min {ratio_min:.2}, median {ratio_med:.2}");
    if let Some(path) = json {
        let text = format!(
            "{{\n  \"rounds\": {rounds},\n  \"solve_flops_min\": {},\n  \"solve_flops_max\": {},\n  \"sampling_flops\": {},\n  \"plan_us_min\": {:.2},\n  \"plan_us_median\": {:.2},\n  \"peak_gflops_max\": {:.3},\n  \"peak_gflops_median\": {:.3},\n  \"ratio_min\": {ratio_min:.3},\n  \"ratio_median\": {ratio_med:.3}\n}}\n",
            count.solve_min,
            count.solve_max,
            count.sampling,
            plan_min * 1e6,
            plan_med * 1e6,
            rate_max / 1e9,
            rate_med / 1e9
        );
        if let Err(e) = std::fs::write(&path, text) {
            eprintln!("flop_floor: --json {path}: {e}");
            std::process::exit(2);
        }
    }
}
