//! The re-plan modes of issue #26 (`online.replan_mode`, docs/ONLINE.md §3.2): the time-sliced
//! re-plan (the default) takes effect a known, pinned number of ticks after the decision, allocates
//! nothing in any tick, and gives byte-identical results on any thread count; the whole re-sweep in
//! the deciding tick (`in_tick`) and the background worker (`background`) still work.

use std::path::PathBuf;

use hrc_rt::{Mode, ReplanMode};
use hrc_scenario::Scenario;
use hrc_sim::{OnlineConfig, OnlineSim};

mod online_common;
use online_common::replan_config as config;

/// What a tick-by-tick run saw: per re-plan, the decision tick and the tick where its goal took
/// effect; and the allocations of every tick after the first.
struct Trace {
    replans: Vec<(usize, usize)>,
    allocating: Vec<usize>,
    max_latency: usize,
}

fn trace(cfg: &OnlineConfig) -> Trace {
    let mut sim = OnlineSim::new(cfg, Mode::Online).unwrap();
    sim.set_logging(false);
    let state = |sim: &OnlineSim| match (sim.planar(), sim.spatial()) {
        (Some(p), _) => (
            p.controller().replan_in_progress(),
            p.controller().replan_stats().replans,
        ),
        (_, Some(s)) => (
            s.controller().replan_in_progress(),
            s.controller().replan_stats().replans,
        ),
        _ => unreachable!(),
    };
    let (mut replans, mut allocating, mut open) = (Vec::new(), Vec::new(), None);
    let mut k = 0;
    while !sim.is_finished() {
        let (busy0, n0) = state(&sim);
        let info = allocation_counter::measure(|| {
            sim.step();
        });
        if k > 0 && info.count_total > 0 {
            allocating.push(k);
        }
        let (busy1, n1) = state(&sim);
        if !busy0 && (busy1 || n1 > n0) {
            open = Some(k);
        }
        if n1 > n0 {
            replans.push((open.take().expect("a decision before the swap"), k));
        }
        k += 1;
    }
    let max_latency = match (sim.planar(), sim.spatial()) {
        (Some(p), _) => p.controller().replan_stats().max_latency_ticks,
        (_, Some(s)) => s.controller().replan_stats().max_latency_ticks,
        _ => unreachable!(),
    };
    Trace {
        replans,
        allocating,
        max_latency,
    }
}

/// Ticks from each re-plan's decision to the tick where it takes effect, time-sliced with the
/// default slice (docs/ONLINE.md §3.2; measured): fewer later in the run, where the re-sweep covers
/// less horizon.
const PANDA_LATENCIES: [usize; 7] = [60, 58, 55, 57, 54, 53, 42];
const PLANAR_LATENCIES: [usize; 4] = [20, 20, 19, 15];

/// The time-sliced re-plan on the Panda: each takes effect a fixed number of ticks after the
/// decision (pinned: the work of the re-sweep over the slice, docs/ONLINE.md §3.2), no tick
/// allocates, and the stats report the same latency.
#[test]
fn time_sliced_replans_take_effect_a_pinned_number_of_ticks_later_and_allocate_nothing() {
    let pinned: [(&str, &[usize]); 2] = [
        ("panda_handover_change", &PANDA_LATENCIES),
        ("handover_change", &PLANAR_LATENCIES),
    ];
    for (name, want) in pinned {
        let t = trace(&config(name, ReplanMode::TimeSliced));
        let lat: Vec<usize> = t.replans.iter().map(|(a, b)| b - a).collect();
        println!(
            "{name}: re-plans (decision, swap) {:?}, latencies {lat:?}",
            t.replans
        );
        assert!(
            t.allocating.is_empty(),
            "{name}: ticks {:?} allocate",
            t.allocating
        );
        assert_eq!(t.max_latency, *lat.iter().max().unwrap(), "{name}");
        assert_eq!(lat, want, "{name}");
    }
    // In the deciding tick with `in_tick`.
    let t = trace(&config("panda_handover_change", ReplanMode::InTick));
    assert!(t.replans.iter().all(|(a, b)| a == b), "{:?}", t.replans);
    assert_eq!(t.max_latency, 0);
    assert!(
        t.allocating.is_empty(),
        "in_tick: ticks {:?} allocate",
        t.allocating
    );
}

/// The background worker in simulation: re-plans happen, the run succeeds, and no tick allocates
/// (the tick only looks at the lock-free queue). Its swap tick depends on the machine's timing, so
/// nothing about it is pinned.
#[test]
fn background_replans_work_and_the_ticks_allocate_nothing() {
    let cfg = config("panda_handover_change", ReplanMode::Background);
    let t = trace(&cfg);
    println!("background: re-plans {:?}", t.replans);
    assert!(t.replans.len() >= 3, "{:?}", t.replans);
    assert!(t.allocating.is_empty(), "ticks {:?} allocate", t.allocating);
    let r = hrc_sim::run_mode(&cfg, Mode::Online).unwrap();
    assert!(r.status.is_ok(), "{:?}", r.status);
    assert!(
        r.metrics.final_distance < 0.02,
        "{}",
        r.metrics.final_distance
    );
}

#[test]
fn a_zero_slice_is_an_error_naming_the_key() {
    let mut cfg = config("handover_change", ReplanMode::TimeSliced);
    cfg.online.resweep_slice_steps = Some(0);
    let e = cfg.online.validate().unwrap_err().to_string();
    assert!(
        e.contains("online.resweep_slice_steps") && e.contains(">= 1"),
        "{e}"
    );
    let src = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/handover_change.toml"),
    )
    .unwrap()
    .replace("[online]", "[online]\nreplan_mode = \"sometimes\"");
    let e = match Scenario::from_toml_str(&src, "handover_change.toml") {
        Err(e) => e.to_string(),
        Ok(s) => OnlineConfig::from_scenario(&s)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default(),
    };
    assert!(e.contains("replan_mode"), "{e}");
}

/// `online.background_poll_period` other than 0 or [1e-5, 0.1] s (a shorter period would spin the
/// worker), or not finite, is an error naming the key and the range; 0 (the tick wakes the worker)
/// and the default are accepted.
#[test]
fn a_background_poll_period_out_of_range_is_an_error_naming_the_key() {
    let mut cfg = config("panda_handover_change", ReplanMode::Background);
    assert_eq!(cfg.online.background_poll_period, 5e-4, "the default");
    for bad in [-1e-3, 1e-7, 0.5, f64::NAN, f64::INFINITY] {
        cfg.online.background_poll_period = bad;
        let e = cfg.online.validate().unwrap_err().to_string();
        assert!(
            e.contains("online.background_poll_period") && e.contains("[1e-5, 0.1] s"),
            "{bad}: {e}"
        );
    }
    for good in [0.0, 1e-5, 1e-4, 0.1] {
        cfg.online.background_poll_period = good;
        cfg.online.validate().unwrap();
    }
}
