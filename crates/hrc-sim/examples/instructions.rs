//! Fixed workloads for the instruction-count regression check (`scripts/instructions.sh`, which
//! runs this under `valgrind --tool=callgrind --toggle-collect='*measured_*'`): only the
//! instructions inside a `measured_*` function are counted, so setup (loading scenarios, recording
//! the states a tick replays) is not. Each workload is deterministic (fixed inputs, no clock, no
//! randomness, one thread) and runs a fixed number of iterations; the script divides by it.
//!
//! `cargo run --release -p hrc-sim --example instructions -- <workload>` prints the workload's
//! iteration count (and a checksum of its outputs, so that nothing is optimized away). Workloads:
//! `rnea` (Panda RNEA), `panda_tick` and `planar_tick` (one `OnlineController::step` on the
//! recorded states of a closed-loop run, adaptation off), `planar_bench_tick` (the loop of the
//! criterion bench `online/planner tick + controller (2 joints)`: `OnlinePlanner::tick` and the
//! neuro-PID's `step`, issue #29 item 3's figure), `panda_resweep_tick` (the heaviest tick
//! of a time-sliced re-plan, adaptation on), `paper_plan` (the paper scenario's plan),
//! `paper_plan_1khz` (the same plan sampled at 1 kHz, as `hrc plan` makes it), `csv_rows`
//! (1000 rows of a 7-joint `tracking.csv` and `human_force.csv`: the numbers' text),
//! `panda_online_10s` and `panda_offline_10s` (a 10 s online and offline Panda run: their ratio is
//! docs/ONLINE.md's "online / offline" figure).

use std::hint::black_box;

use hrc_rt::{Mode, OnlineController};

use hrc_scenario::Scenario;
use hrc_sim::{OnlineConfig, OnlineSim};

#[path = "../tests/panda_common/mod.rs"]
mod panda_common;

/// The measured states of a closed-loop run (velocities by central differences), `n` joints and
/// `n_e` force components.
struct Recorded {
    t: Vec<f64>,
    q: Vec<Vec<f64>>,
    dq: Vec<Vec<f64>>,
    f: Vec<Vec<f64>>,
}

fn record(cfg: &OnlineConfig) -> Recorded {
    let r = hrc_sim::run_mode(cfg, Mode::Online).expect("the recorded run");
    let (n, ne, dt) = (r.dof, r.task_dim, cfg.sim.dt);
    let q: Vec<Vec<f64>> = r.series.iter().map(|s| s.q[..n].to_vec()).collect();
    let dq = (0..q.len())
        .map(|k| {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(q.len() - 1));
            (0..n)
                .map(|i| (q[b][i] - q[a][i]) / ((b - a) as f64 * dt))
                .collect()
        })
        .collect();
    Recorded {
        t: r.series.iter().map(|s| s.t).collect(),
        q,
        dq,
        f: r.series.iter().map(|s| s.f_meas[..ne].to_vec()).collect(),
    }
}

/// `ticks` ticks of `ctl` on the recorded states (from the first, in order).
#[inline(never)]
fn measured_ticks(ctl: &mut OnlineController, rec: &Recorded, ticks: usize) -> f64 {
    let mut tau = vec![0.0; rec.q[0].len()];
    let mut sum = 0.0;
    for k in 0..ticks {
        black_box(ctl.step(rec.t[k], &rec.q[k], &rec.dq[k], &rec.f[k], &mut tau)).expect("a tick");
        sum += tau[0];
    }
    sum
}

fn ticks(cfg: OnlineConfig, ticks: usize) -> (usize, f64) {
    let rec = record(&cfg);
    assert!(rec.t.len() >= ticks, "{} recorded ticks", rec.t.len());
    let mut ctl = OnlineController::new(&cfg, Mode::Online).expect("the controller");
    (ticks, measured_ticks(&mut ctl, &rec, ticks))
}

/// The loop of the criterion bench `online/planner tick + controller (2 joints)`
/// (`benches/online.rs`), `rounds` times: 1 000 ticks of the planner on its own next state from
/// the plan's start, each followed by the neuro-PID's `step` on the joint reference the bench
/// builds. Returns the sum of the last torques.
#[inline(never)]
fn measured_bench_ticks(
    planner: &mut hrc_planner::OnlinePlanner<6, 2>,
    ctl: &mut (dyn hrc_control::Controller + Send),
    x0: nalgebra::SVector<f64, 6>,
    rounds: usize,
) -> f64 {
    let (q, dq) = ([0.6, 1.2], [0.0, 0.0]);
    let mut sum = 0.0;
    for _ in 0..rounds {
        let mut x = x0;
        let mut tau = [0.0; 2];
        for k in 0..1000 {
            let t = k as f64 * 1e-3;
            let tick = planner.tick(t, black_box(&x), 1e-3);
            let r = hrc_control::JointReference {
                q_d: &[0.6 + x[0] * 1e-3, 1.2],
                dq_d: &[tick.next[2], tick.next[3]],
                ddq_d: &[tick.u[0], tick.u[1]],
            };
            ctl.step(t, &q, &dq, &r, &mut tau)
                .expect("a controller step");
            x = tick.next;
        }
        sum += tau[0];
    }
    sum
}

/// [`measured_bench_ticks`] set up as the bench does (`handover_change`).
fn bench_ticks(rounds: usize) -> (usize, f64) {
    use hrc_rt::TaskSystem;
    let cfg = scenario_config("handover_change.toml", true);
    let sim = OnlineSim::new(&cfg, Mode::Online).expect("the online run");
    let sim = sim.planar().expect("a planar task").controller();
    let problem = hrc_planner::LtvProblem {
        system: sim.system().base_system().clone(),
        boundary: sim.initial_plan().boundary().clone(),
    };
    let mut planner =
        hrc_planner::OnlinePlanner::new(&problem, &cfg.planner).expect("the online planner");
    let model = cfg.robot.build().expect("the robot");
    let mut ctl =
        hrc_control::build_controller(&cfg.controller, &model, cfg.sim.dt).expect("the law");
    let x0 =
        nalgebra::SVector::<f64, 6>::from_column_slice(sim.initial_plan().boundary().x0.as_slice());
    let sum = measured_bench_ticks(&mut planner, ctl.as_mut(), x0, rounds);
    (1000 * rounds, sum)
}

/// Tick `k` of `ctl` on the recorded states.
#[inline(never)]
fn measured_one_tick(ctl: &mut OnlineController, rec: &Recorded, k: usize) -> f64 {
    let mut tau = vec![0.0; rec.q[0].len()];
    black_box(ctl.step(rec.t[k], &rec.q[k], &rec.dq[k], &rec.f[k], &mut tau)).expect("a tick");
    tau[0]
}

/// The heaviest tick of a time-sliced re-plan (issue #26): the recorded states of `cfg` (adaptation
/// on) replayed, untimed, up to the first tick that starts with a re-sweep in progress (a full slice
/// of the Riccati sweep, the costliest phase), then that one tick.
fn resweep_tick(cfg: OnlineConfig) -> (usize, f64) {
    let rec = record(&cfg);
    let mut ctl = OnlineController::new(&cfg, Mode::Online).expect("the controller");
    let mut tau = vec![0.0; rec.q[0].len()];
    let mut k = 0;
    while !ctl.replan_in_progress() {
        assert!(k + 1 < rec.t.len(), "no re-plan in the recorded run");
        ctl.step(rec.t[k], &rec.q[k], &rec.dq[k], &rec.f[k], &mut tau)
            .expect("a tick");
        k += 1;
    }
    (1, measured_one_tick(&mut ctl, &rec, k))
}

fn scenario_config(file: &str, adapt: bool) -> OnlineConfig {
    let path = format!("{}/../../scenarios/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let s = Scenario::from_toml_str(&text, file).expect("the scenario");
    let mut cfg = OnlineConfig::from_scenario(&s).expect("its online configuration");
    cfg.online.adapt = adapt;
    cfg
}

/// Panda states that vary deterministically: `[q, q̇, q̈]` of each call.
fn rnea_states(n: usize) -> Vec<[[f64; 7]; 3]> {
    (0..n)
        .map(|k| {
            let s = k as f64 * 1e-3;
            [
                std::array::from_fn(|i| 0.3 * (s + i as f64).sin()),
                std::array::from_fn(|i| 0.5 * (s - i as f64).cos()),
                std::array::from_fn(|i| (2.0 * s + i as f64).sin()),
            ]
        })
        .collect()
}

/// One Panda RNEA call per state.
#[inline(never)]
fn measured_rnea(model: &hrc_robot::RobotModel, states: &[[[f64; 7]; 3]]) -> f64 {
    let mut data = model.create_data();
    let mut sum = 0.0;
    for [q, dq, ddq] in states {
        let tau = hrc_robot::rnea(model, &mut data, black_box(q), dq, ddq).expect("rnea");
        sum += tau[0];
    }
    sum
}

/// `rows` rows of a 7-joint `tracking.csv` and its `human_force.csv` through [`hrc_sim::CsvSink`]
/// into memory (the numbers' text, `hrc_io::push_f64`, and the CSV writer), from states prepared
/// outside the measured function; returns the bytes written.
#[inline(never)]
fn measured_csv_rows(states: &[[[f64; 7]; 3]]) -> f64 {
    use hrc_sim::SampleSink;
    let mut sink = hrc_sim::CsvSink::new(Vec::new(), Vec::new(), 7, 3).expect("the sink");
    for (k, [q, dq, tau]) in states.iter().enumerate() {
        let f = [tau[0], tau[1], tau[2]];
        let s = hrc_sim::Sample {
            t: k as f64 * 1e-3,
            q,
            q_d: dq,
            dq,
            dq_d: q,
            e: tau,
            e_dot: dq,
            e_c: q,
            tau,
            k_r: 0.5 + q[0],
            theta_norm: 0.0,
            theta: &[],
            saturated: 0,
            fh: &f,
            fh_rate: &f,
        };
        sink.push(black_box(&s)).expect("into memory");
    }
    let (tracking, force) = sink.finish().expect("into memory");
    (tracking.len() + force.len()) as f64
}

#[inline(never)]
fn measured_plan(s: &Scenario) -> f64 {
    black_box(s.plan().expect("the paper plan"));
    1.0
}

/// The whole plan as `hrc plan` makes it: the solve and its samples at 1 kHz (the flop-floor
/// bench's plan, docs/BENCHMARKS.md); the checksum is the sum of every sample.
#[inline(never)]
fn measured_plan_1khz(s: &Scenario, times: &[f64]) -> f64 {
    let plan = s.plan().expect("the paper plan");
    black_box(plan.sample(black_box(times))).iter().sum()
}

#[inline(never)]
fn measured_online_run(cfg: &OnlineConfig) -> f64 {
    let mut s = OnlineSim::new(cfg, Mode::Online).expect("the online run");
    s.set_logging(false);
    let mut ticks = 1;
    while s.step() {
        ticks += 1;
    }
    ticks as f64
}

#[inline(never)]
fn measured_offline_run() -> f64 {
    panda_common::offline_panda10() as f64
}

fn main() {
    let workload = std::env::args().nth(1).unwrap_or_default();
    let (iterations, checksum) = match workload.as_str() {
        "rnea" => {
            let model = hrc_robot::load_robot("panda").expect("the Panda");
            (1000, measured_rnea(&model, &rnea_states(1000)))
        }
        "panda_tick" => ticks(scenario_config("panda_handover_change.toml", false), 4000),
        "planar_tick" => ticks(scenario_config("handover_change.toml", false), 4000),
        "planar_bench_tick" => bench_ticks(4),
        "panda_resweep_tick" => resweep_tick(scenario_config("panda_handover_change.toml", true)),
        "paper_plan" => (1, measured_plan(&Scenario::paper())),
        "paper_plan_1khz" => {
            let s = Scenario::paper();
            let times = hrc_planner::time_grid(s.boundary().t0, s.boundary().tf, 1e-3)
                .expect("the sample times");
            (1, measured_plan_1khz(&s, &times))
        }
        "csv_rows" => (1000, measured_csv_rows(&rnea_states(1000))),
        "panda_online_10s" => (
            1,
            measured_online_run(&panda_common::online_panda10_config()),
        ),
        "panda_offline_10s" => (1, measured_offline_run()),
        other => {
            eprintln!(
                "unknown workload `{other}`: expected rnea, panda_tick, planar_tick, planar_bench_tick, \
                 panda_resweep_tick, paper_plan, paper_plan_1khz, csv_rows, panda_online_10s or panda_offline_10s"
            );
            std::process::exit(2);
        }
    };
    println!("{workload} iterations {iterations} checksum {checksum:.6e}");
}
