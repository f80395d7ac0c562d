//! Issue #16's timings (release builds; in their own test binary and one at a time, so that no
//! other test competes for the cores while they time): a 10 s online Panda run against the offline
//! run, one online Panda tick, one Panda re-sweep.

mod panda_common;

use panda_common::{online_panda10_config, run_ratio};

/// The timing tests of this binary run one at a time (the harness runs tests in parallel).
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn alone() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner())
}

/// Issue #16: "A 10 s online Panda run ≤ 2× the offline Panda run, measured in the same bench".
/// By instruction count (callgrind, one run of each, process included) 1126 M / 647 M = 1.74
/// (docs/BENCHMARKS.md, "Online Panda tick"); by wall time the medians of 7 alternating rounds read
/// 1.77–2.07 at load 10 on the shared 2-core machine, and the best of 3 attempts 1.86–1.94 at load
/// 1.8–3: load inflates the online run more than the offline one, so the least-loaded of 3
/// attempts is taken (as [`best_median`] does for one timing). Asserts the 2 (a margin of
/// only 3–7 % by wall time). Timing: release builds only.
#[test]
#[cfg_attr(debug_assertions, ignore = "timing: release builds only")]
fn a_10_s_online_panda_run_costs_at_most_twice_the_offline_run() {
    let _alone = alone();
    let cfg = online_panda10_config();
    let ratio = (0..3)
        .map(|_| run_ratio(&cfg, 7))
        .fold(f64::INFINITY, f64::min);
    eprintln!("online / offline = {ratio:.3}");
    assert!(ratio <= 2.0, "online / offline = {ratio:.3}");
}

/// Median wall time of `f` over `n` calls, the best of `tries` attempts (s): timing under a shared
/// machine's load can only make a median slower, so the best attempt is the machine's own speed.
fn best_median(tries: usize, n: usize, mut f: impl FnMut(usize)) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..tries {
        let mut t: Vec<f64> = (0..n)
            .map(|k| {
                let started = std::time::Instant::now();
                f(k);
                started.elapsed().as_secs_f64()
            })
            .collect();
        t.sort_by(f64::total_cmp);
        best = best.min(t[n / 2]);
    }
    best
}

/// Issue #16: "One online Panda tick (observer, planner, redundancy, controller, limiter, without
/// the plant) ≤ 10 µs median". Measured 6.44 µs (criterion, `benches/panda.rs`, quiet machine,
/// docs/BENCHMARKS.md); asserts the 10 µs on the median of the ~6 000 recorded ticks of
/// `panda_handover_change` (adaptation off: no re-sweep, as the bench), best of 3 passes.
#[test]
#[cfg_attr(debug_assertions, ignore = "timing: release builds only")]
fn an_online_panda_tick_takes_at_most_10_us_median() {
    let _alone = alone();
    let cfg = panda_common::panda_change_config(false);
    let rec = panda_common::Recorded::of(&cfg);
    let mut ctl = hrc_online::OnlineController::new(&cfg, hrc_online::Mode::Online).unwrap();
    let mut tau = [0.0; 7];
    let median = best_median(3, rec.len(), |k| {
        if k == 0 {
            ctl.reset().unwrap();
        }
        let s = rec.at(k);
        std::hint::black_box(ctl.step(s.t, s.q, s.qd, s.f, &mut tau).unwrap());
    });
    eprintln!("online Panda tick median {:.2} µs", median * 1e6);
    assert!(median <= 10e-6, "{:.2} µs", median * 1e6);
}

/// Issue #16: "A re-sweep ≤ 2 ms". Measured 1.17 ms (Panda, `n_e = 3`, 4 s left) and 0.99 ms
/// (planar) with criterion (`benches/online.rs`, `resweep_in_place`, quiet machine); asserts the
/// issue's 2 ms on the median of 15 Panda re-sweeps into the controller's reserved plan, best of 3.
#[test]
#[cfg_attr(debug_assertions, ignore = "timing: release builds only")]
fn a_panda_resweep_takes_at_most_2_ms_median() {
    let _alone = alone();
    let cfg = panda_common::panda_change_config(true);
    let mut ctl = hrc_online::OnlineController::new(&cfg, hrc_online::Mode::Online).unwrap();
    let hrc_online::OnlineController::Spatial(p) = &mut ctl else {
        panic!("the Panda controller is spatial");
    };
    let planner = p.planner_mut();
    let mut x = planner.plan().eval(4.0, &mut Default::default()).x;
    x[0] += 0.05;
    let xf = nalgebra::SVector::<f64, 9>::zeros();
    let median = best_median(3, 15, |_| {
        let st = planner.resweep_to(4.0, &x, &xf).unwrap();
        assert!(st.is_ok(), "{st:?}");
    });
    eprintln!("Panda re-sweep median {:.3} ms", median * 1e3);
    assert!(median <= 2e-3, "{:.3} ms", median * 1e3);
}
