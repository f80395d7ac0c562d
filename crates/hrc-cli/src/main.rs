//! `hrc`: task-specific physical human–robot collaboration from the command line.
//!
//! Exit codes: 0 success, 1 runtime failure (numerical failure, divergence, I/O), 2 bad input.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};
use hrc_planner::{time_grid, AnyPlan};
use hrc_scenario::{Scenario, PAPER_TOML};
use serde_json::json;

mod online_cmd;
mod pipeline;
mod sweep_cmd;
use hrc_io::Staged;

/// Task-specific physical human–robot collaboration: optimal interaction plans (iDRE) and their
/// tracking by a robot arm.
#[derive(Parser)]
#[command(name = "hrc", version, about, long_about = None, after_help = "Exit codes: 0 success, 1 runtime failure, 2 bad input.\nExample: hrc plan --out out/paper")]
struct Cli {
    /// No progress bar and no informational output.
    #[arg(long, short, global = true)]
    quiet: bool,
    /// More output on stderr (solver statistics, timings); repeat for more.
    #[arg(long, short, global = true, action = clap::ArgAction::Count)]
    verbose: u8,
    #[command(subcommand)]
    command: Command,
}

/// Output options shared by every subcommand.
#[derive(Clone, Copy)]
struct Ui {
    quiet: bool,
    verbose: u8,
}

impl Ui {
    /// A progress bar on stderr, hidden when stderr is not a terminal or with `--quiet`.
    fn progress(&self, len: u64, what: &str) -> indicatif::ProgressBar {
        use std::io::IsTerminal;
        if self.quiet || !std::io::stderr().is_terminal() {
            return indicatif::ProgressBar::hidden();
        }
        let bar = indicatif::ProgressBar::new(len);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{msg:>12} [{bar:30}] {pos}/{len} {elapsed_precise}",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(what.to_string());
        bar
    }
    /// Informational line on stdout (suppressed by `--quiet`).
    fn info(&self, msg: impl std::fmt::Display) {
        if !self.quiet {
            println!("{msg}");
        }
    }
    /// Log line on stderr with `-v`.
    fn log(&self, level: u8, msg: impl std::fmt::Display) {
        if self.verbose >= level && !self.quiet {
            eprintln!("{msg}");
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Plan the optimal interaction trajectory X*(t), u*(t) of a scenario (default: the paper's).
    #[command(
        after_help = "Example:\n  hrc plan                       # the built-in paper scenario, into out/paper/\n  hrc plan my.toml --out out/my --dt 0.01"
    )]
    Plan {
        /// Scenario file (TOML). Without it, the built-in paper scenario.
        scenario: Option<PathBuf>,
        /// Output folder (default: out/<scenario name>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Sample period of plan.csv, s.
        #[arg(long, default_value_t = 0.001, allow_negative_numbers = true)]
        dt: f64,
    },
    /// Algorithm 1 end to end: plan, reference, closed-loop tracking, figures and report.
    #[command(
        after_help = "Example:\n  hrc run                                  # the paper scenario, into out/paper/\n  hrc run scenarios/paper_recommended.toml --controller pid\n\nWrites plan.csv, tracking.csv, human_force.csv, summary.json, fig1_xy … fig6_ec (.png, .svg), arm.gif, report.html."
    )]
    Run {
        /// Scenario file (TOML). Without it, the built-in paper scenario.
        scenario: Option<PathBuf>,
        /// Output folder (default: out/<scenario name>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Controller, overriding the scenario's `[controller] kind`.
        #[arg(long, value_enum)]
        controller: Option<ControllerArg>,
        /// Sample period of plan.csv, s.
        #[arg(long, default_value_t = 0.001, allow_negative_numbers = true)]
        dt: f64,
        /// Skip the figures, the animation and report.html.
        #[arg(long)]
        no_report: bool,
        /// Online mode: re-optimize every tick from the measured human force (a simulated human with
        /// the scenario's `[human_agent]`, `[online]` and `[phases]`), compared with the offline replay.
        #[arg(long)]
        online: bool,
    },
    /// Randomized online runs in parallel (intent changes, sensor noise, payload, delays), and the
    /// checked merge of their shards (`hrc sweep merge`).
    Sweep(sweep_cmd::SweepArgs),
    /// Run the four controllers on the same plan and print their tracking metrics.
    #[command(
        after_help = "Example:\n  hrc compare\n  hrc compare scenarios/paper_recommended.toml --format json\n\nWrites compare.csv and compare_tracking.png/.svg."
    )]
    Compare {
        /// Scenario file (TOML). Without it, the built-in paper scenario.
        scenario: Option<PathBuf>,
        /// Output folder (default: out/<scenario name>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Output format of the table.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Write the paper scenario as a commented TOML file to start from.
    #[command(after_help = "Example:\n  hrc init my.toml && hrc check my.toml")]
    Init {
        /// Target file (default: scenario.toml). An existing file is not overwritten without --force.
        file: Option<PathBuf>,
        /// Overwrite an existing file.
        #[arg(long)]
        force: bool,
    },
    /// Validate a scenario file and report the first error with its file, line, column and key.
    #[command(after_help = "Example:\n  hrc check my.toml\n  hrc check my.toml --format json")]
    Check {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Print the rigid-body dynamics terms of a robot at one state as JSON.
    #[command(
        after_help = "Example:\n  hrc dynamics --robot planar2 --q 0.5,1.0 --qd 0,0 --qdd 0,0\n  hrc dynamics --robot panda --q 0,0,0,-1.5,0,1.5,0.7"
    )]
    Dynamics {
        /// planar2, panda, ur5, or a path to a URDF file.
        #[arg(long)]
        robot: String,
        /// Joint positions, rad (comma-separated).
        #[arg(
            long,
            value_delimiter = ',',
            allow_negative_numbers = true,
            required = true
        )]
        q: Vec<f64>,
        /// Joint velocities, rad/s (default zeros).
        #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
        qd: Option<Vec<f64>>,
        /// Joint accelerations, rad/s² (default zeros).
        #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
        qdd: Option<Vec<f64>>,
    },
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum ControllerArg {
    /// The paper's neuro-adaptive PID.
    NeuroPid,
    /// Fixed-gain PID with the same e_c structure.
    Pid,
    /// PD with gravity compensation.
    PdGravity,
    /// Computed-torque control.
    ComputedTorque,
}

impl ControllerArg {
    fn kind(self) -> hrc_control::ControllerKind {
        use hrc_control::ControllerKind as K;
        match self {
            ControllerArg::NeuroPid => K::NeuroPid,
            ControllerArg::Pid => K::FixedPid,
            ControllerArg::PdGravity => K::PdGravity,
            ControllerArg::ComputedTorque => K::ComputedTorque,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Format {
    Text,
    Json,
}

/// A failure with its exit code.
#[derive(Debug)]
enum Failure {
    /// Bad input: exit 2.
    Input(String),
    /// Runtime failure: exit 1.
    Runtime(String),
}

impl Failure {
    fn runtime(e: impl std::fmt::Display) -> Self {
        Failure::Runtime(e.to_string())
    }
    fn input(e: impl std::fmt::Display) -> Self {
        Failure::Input(e.to_string())
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let ui = Ui {
        quiet: cli.quiet,
        verbose: cli.verbose,
    };
    let result = match cli.command {
        Command::Plan { scenario, out, dt } => cmd_plan(ui, scenario.as_deref(), out, dt),
        Command::Run {
            scenario,
            out,
            online: true,
            no_report,
            ..
        } => cmd_run_online(ui, scenario.as_deref(), out, no_report),
        Command::Run {
            scenario,
            out,
            controller,
            dt,
            no_report,
            online: false,
        } => cmd_run(ui, scenario.as_deref(), out, controller, dt, no_report),
        Command::Sweep(args) => sweep_cmd::run(ui, args),
        Command::Compare {
            scenario,
            out,
            format,
        } => cmd_compare(ui, scenario.as_deref(), out, format),
        Command::Init { file, force } => cmd_init(ui, file, force),
        Command::Check { scenario, format } => cmd_check(&scenario, format),
        Command::Dynamics { robot, q, qd, qdd } => cmd_dynamics(&robot, q, qd, qdd),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(m)) => {
            eprintln!("error: {}", m.replace('\n', " "));
            ExitCode::from(2)
        }
        Err(Failure::Runtime(m)) => {
            eprintln!("error: {}", m.replace('\n', " "));
            ExitCode::from(1)
        }
    }
}

fn load(path: Option<&Path>) -> Result<Scenario, Failure> {
    match path {
        None => Ok(Scenario::paper()),
        Some(p) => Scenario::load(p).map_err(Failure::input),
    }
}

/// JSON number, or null for a non-finite value (never a silent NaN).
fn num(x: f64) -> serde_json::Value {
    if x.is_finite() {
        json!(x)
    } else {
        serde_json::Value::Null
    }
}

/// The CSV header of a plan for task dimension `n_e`.
fn plan_header(n_e: usize) -> String {
    let axes = ["x", "y", "z"];
    let mut cols = vec!["t".to_string()];
    cols.extend(axes[..n_e].iter().map(|a| a.to_string()));
    cols.extend(axes[..n_e].iter().map(|a| format!("v{a}")));
    cols.extend(axes[..n_e].iter().map(|a| format!("f{a}")));
    cols.extend(axes[..n_e].iter().map(|a| format!("u{a}")));
    cols.join(",")
}

/// Shortest round-trip decimal form of a finite number (`0` for zero, `1e-17` style for small ones).
fn fmt_num(buf: &mut ryu::Buffer, x: f64) -> &str {
    if x == 0.0 {
        "0"
    } else {
        let s = buf.format_finite(x);
        s.strip_suffix(".0").unwrap_or(s)
    }
}

/// plan.csv text: one row per sample time, `t, X (3n_e), u (n_e)`.
fn plan_csv(plan: &AnyPlan, times: &[f64], rows: &[f64]) -> String {
    let n_e = plan.task_dim();
    let w = 4 * n_e;
    let mut s = String::with_capacity(times.len() * (w + 1) * 22);
    s.push_str(&plan_header(n_e));
    s.push('\n');
    let mut buf = ryu::Buffer::new();
    for (k, t) in times.iter().enumerate() {
        s.push_str(fmt_num(&mut buf, *t));
        for v in &rows[k * w..(k + 1) * w] {
            s.push(',');
            s.push_str(fmt_num(&mut buf, *v));
        }
        s.push('\n');
    }
    s
}

fn cmd_plan(ui: Ui, scenario: Option<&Path>, out: Option<PathBuf>, dt: f64) -> Result<(), Failure> {
    let sc = load(scenario)?;
    let started = Instant::now();
    let (t0, tf) = (sc.boundary.t0, sc.boundary.tf);
    let times = time_grid(t0, tf, dt).map_err(Failure::input)?;
    let plan = sc.plan().map_err(Failure::input)?;
    let rows = plan.sample(&times);
    let elapsed = started.elapsed().as_secs_f64();
    let st = plan.stats();
    let finite = rows.iter().all(|v| v.is_finite());
    let status = if plan.status().is_ok() && !finite {
        "non-finite".to_string()
    } else {
        serde_json::to_value(plan.status())
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_default()
    };
    let ok = plan.status().is_ok() && finite;
    let summary = json!({
        "scenario": sc.name,
        "status": status,
        "cost": num(plan.cost()),
        "endpoint_error_start": num(st.endpoint_error_start),
        "endpoint_error_goal": num(st.endpoint_error_goal),
        "free_costate_max": num(st.free_costate_max),
        "solve_time_s": elapsed,
        "samples": times.len(),
        "dt": dt,
        "t0": t0,
        "tf": tf,
        "method": sc.planner.method,
        "stats": {
            "forward_steps": st.forward_steps,
            "backward_steps": st.backward_steps,
            "costate_steps": st.costate_steps,
            "rejected_steps": st.rejected_steps,
            "rhs_evals": st.rhs_evals,
            "max_condition": num(st.max_condition),
        },
    });
    let dir = out.unwrap_or_else(|| PathBuf::from("out").join(sc.slug()));
    let mut staged =
        Staged::new(&dir).map_err(|e| Failure::runtime(format!("{}: {e}", dir.display())))?;
    let io = |e: std::io::Error| Failure::runtime(format!("{}: {e}", dir.display()));
    if ok {
        staged
            .write("plan.csv", plan_csv(&plan, &times, &rows).as_bytes())
            .map_err(io)?;
    }
    staged.write_json("summary.json", &summary).map_err(io)?;
    staged.commit().map_err(io)?;
    if !ok {
        return Err(Failure::Runtime(format!(
            "planning did not converge (status {status}); summary in {}",
            dir.join("summary.json").display()
        )));
    }
    ui.log(1, format!("planner statistics: {st:?}"));
    ui.info(format!(
        "planned {} ({} samples, tf = {tf} s): cost {:.6}, endpoint errors {:.1e} / {:.1e}, {:.2} ms -> {}",
        sc.name,
        times.len(),
        plan.cost(),
        st.endpoint_error_start,
        st.endpoint_error_goal,
        elapsed * 1e3,
        dir.display()
    ));
    Ok(())
}

/// The plan part of `summary.json`.
fn plan_summary(plan: &AnyPlan, elapsed: f64) -> serde_json::Value {
    let st = plan.stats();
    json!({
        "status": serde_json::to_value(plan.status()).unwrap_or_default(),
        "cost": num(plan.cost()),
        "endpoint_error_start": num(st.endpoint_error_start),
        "endpoint_error_goal": num(st.endpoint_error_goal),
        "solve_time_s": elapsed,
        "backward_steps": st.backward_steps,
        "forward_steps": st.forward_steps,
        "costate_steps": st.costate_steps,
        "max_condition": num(st.max_condition),
    })
}

fn nums(v: &[f64]) -> serde_json::Value {
    serde_json::Value::Array(v.iter().map(|x| num(*x)).collect())
}

/// The tracking part of `summary.json`.
fn tracking_summary(r: &hrc_sim::SimResult) -> serde_json::Value {
    let m = &r.metrics;
    json!({
        "controller": m.controller,
        "status": r.status.to_string(),
        "rms_error": nums(&m.rms_error),
        "max_error": nums(&m.max_error),
        "final_error": nums(&m.final_error),
        "rms_error_second_half": nums(&m.rms_error_second_half),
        "max_error_second_half": nums(&m.max_error_second_half),
        "peak_torque": nums(&m.peak_torque),
        "effort": num(m.effort),
        "saturated_samples": m.saturated_samples,
        "max_k_r": num(m.max_k_r),
        "max_theta_norm": num(m.max_theta_norm),
        "ec_norm_tail": num(m.ec_norm_tail),
        "sim_time_s": m.sim_time_s,
    })
}

fn sim_failure(e: hrc_sim::SimError) -> Failure {
    if pipeline::is_input_error(&e) {
        Failure::input(e)
    } else {
        Failure::runtime(e)
    }
}

fn cmd_run(
    ui: Ui,
    scenario: Option<&Path>,
    out: Option<PathBuf>,
    controller: Option<ControllerArg>,
    dt: f64,
    no_report: bool,
) -> Result<(), Failure> {
    let started = Instant::now();
    let sc = load(scenario)?;
    let mut stages = pipeline::stages(&sc).map_err(Failure::Input)?;
    if let Some(c) = controller {
        stages.controller.kind = c.kind();
    }
    let times = time_grid(sc.boundary.t0, sc.boundary.tf, dt).map_err(Failure::input)?;
    let bar = ui.progress(3, "planning");
    let plan = sc.plan().map_err(Failure::input)?;
    let rows = plan.sample(&times);
    let plan_time = started.elapsed().as_secs_f64();
    let dir = out.unwrap_or_else(|| PathBuf::from("out").join(sc.slug()));
    let io = |e: std::io::Error| Failure::runtime(format!("{}: {e}", dir.display()));
    if !plan.status().is_ok() || !rows.iter().all(|v| v.is_finite()) {
        bar.finish_and_clear();
        let mut staged = Staged::new(&dir).map_err(io)?;
        let summary = json!({"scenario": sc.name, "status": "plan-failed", "plan": plan_summary(&plan, plan_time)});
        staged.write_json("summary.json", &summary).map_err(io)?;
        staged.commit().map_err(io)?;
        return Err(Failure::Runtime(format!(
            "planning failed (status {:?}); summary in {}",
            plan.status(),
            dir.display()
        )));
    }
    bar.inc(1);
    bar.set_message("simulating");
    let (model, result) =
        hrc_sim::run_algorithm1(&plan, &stages.robot, &stages.controller, &stages.sim)
            .map_err(sim_failure)?;
    ui.log(1, format!("reference: {:?}", result.reference));
    bar.inc(1);
    let ok = result.status.is_ok();
    // Where the end effector really ended, against the goal of the plan (world coordinates).
    let final_ee_error = {
        let s = &result.series;
        let n_e = plan.task_dim();
        let mut data = model.create_data();
        match s.t.len() {
            0 => f64::NAN,
            k => hrc_robot::frame_position(&model, &mut data, s.row(&s.q, k - 1), model.ee_frame())
                .map(|p| {
                    (0..n_e)
                        .map(|i| (p[i] - sc.boundary.xf[i] - sc.task_origin[i]).powi(2))
                        .sum::<f64>()
                        .sqrt()
                })
                .unwrap_or(f64::NAN),
        }
    };
    let mut summary = json!({
        "scenario": sc.name,
        "status": if ok { "ok".to_string() } else { result.status.to_string() },
        "plan": plan_summary(&plan, plan_time),
        "tracking": tracking_summary(&result),
        "start_mismatch_m": num(result.start_mismatch),
        "final_ee_error_m": num(final_ee_error),
        "reference": {
            "min_singular_value": num(result.reference.min_singular_value),
            "damped_samples": result.reference.damped_samples,
            "max_ik_residual_m": num(result.reference.max_ik_residual),
            "joint_limit_violations": result.reference.limit_violations,
            "min_joint_limit_margin_rad": num(result.reference.min_limit_margin),
            "redundancy_knot_every": result.reference.redundancy_knot_every,
        },
    });
    let mut staged = Staged::new(&dir).map_err(io)?;
    staged
        .write("plan.csv", plan_csv(&plan, &times, &rows).as_bytes())
        .map_err(io)?;
    let mut warnings = Vec::new();
    if result.start_mismatch > 1e-6 {
        warnings.push(format!(
            "the robot starts {:.3} m from the plan's start (sim.q0 is not IK of task.x0; the paper states both)",
            result.start_mismatch
        ));
    }
    if result.metrics.saturated_samples > 0 {
        warnings.push(format!(
            "torque saturated in {} samples",
            result.metrics.saturated_samples
        ));
    }
    if ok {
        let csv = hrc_sim::tracking_csv(&result).map_err(sim_failure)?;
        staged.write("tracking.csv", csv.as_bytes()).map_err(io)?;
        let f = hrc_sim::human_force_csv(&result).map_err(sim_failure)?;
        staged.write("human_force.csv", f.as_bytes()).map_err(io)?;
        if !no_report {
            bar.set_message("report");
            let ps = pipeline::plan_series(&plan, &times, &rows);
            let ts = pipeline::tracking_series(&result);
            let arm = match pipeline::arm_frames(&plan, &model, &result) {
                Some(Ok(a)) => Some(a),
                Some(Err(e)) => {
                    warnings.push(format!("no animation: {e}"));
                    None
                }
                None => {
                    warnings.push("no animation for a 1-D task".into());
                    None
                }
            };
            let meta = hrc_report::ReportInput {
                scenario_name: sc.name.clone(),
                scenario_toml: sc.source.clone(),
                metrics: hrc_report::metrics_from_json(&summary),
                status: "ok".into(),
                warnings: warnings.clone(),
                figures: Vec::new(),
                animation_gif: None,
            };
            let (_, files) = hrc_report::build_report(
                &hrc_report::ReportSources {
                    plan: Some(&ps),
                    tracking: Some(&ts),
                    compare: &[],
                    arm: arm.as_ref(),
                },
                meta,
                &hrc_report::FigureOptions::default(),
                &hrc_report::AnimationOptions {
                    title: format!("{}: arm following the plan", sc.name),
                    ..Default::default()
                },
            )
            .map_err(Failure::runtime)?;
            for (name, bytes) in &files {
                staged.write(name, bytes).map_err(io)?;
            }
        }
    }
    summary["warnings"] = json!(warnings);
    summary["total_time_s"] = json!(started.elapsed().as_secs_f64());
    staged.write_json("summary.json", &summary).map_err(io)?;
    staged.commit().map_err(io)?;
    bar.finish_and_clear();
    if !ok {
        return Err(Failure::Runtime(format!(
            "the closed loop diverged: {}; summary in {}",
            result.status,
            dir.display()
        )));
    }
    let m = &result.metrics;
    ui.info(format!(
        "ran {} with {} ({:.2} s wall): end effector {:.1} mm from the goal, rms error (2nd half) {:?} rad, final error {:?} rad, peak torque {:?} N·m -> {}",
        sc.name,
        m.controller,
        started.elapsed().as_secs_f64(),
        final_ee_error * 1e3,
        m.rms_error_second_half.iter().map(|x| format!("{x:.4}")).collect::<Vec<_>>(),
        m.final_error.iter().map(|x| format!("{x:.4}")).collect::<Vec<_>>(),
        m.peak_torque.iter().map(|x| format!("{x:.1}")).collect::<Vec<_>>(),
        dir.display()
    ));
    for w in &warnings {
        ui.log(0, format!("warning: {w}"));
    }
    Ok(())
}

fn online_failure(e: hrc_online::OnlineError) -> Failure {
    // Every OnlineError is about the input (settings, sizes, scenario) except a failed write.
    match e {
        hrc_online::OnlineError::Io { .. } => Failure::runtime(e),
        _ => Failure::input(e),
    }
}

fn online_summary(r: &hrc_online::OnlineResult) -> serde_json::Value {
    let m = &r.metrics;
    json!({
        "status": format!("{:?}", r.status),
        "final_distance_to_human_target_m": num(m.final_distance),
        "final_distance_to_original_goal_m": num(m.final_distance_to_original_goal),
        "max_force_N": num(m.max_force),
        "final_force_N": num(m.final_force),
        "energy_exchanged_J": num(m.energy),
        "replans": m.replans,
        "replan_times_s": nums(&m.replan_times),
        "max_replan_time_s": num(m.max_replan_time_s),
        "torque_rate_limited_ticks": m.limiter_ticks,
        "max_torque_step_Nm": num(m.max_torque_step),
        "open_loop_ticks": m.open_loop_ticks,
        "peak_torque_Nm": num(m.peak_torque),
    })
}

fn cmd_run_online(
    ui: Ui,
    scenario: Option<&Path>,
    out: Option<PathBuf>,
    no_report: bool,
) -> Result<(), Failure> {
    let started = Instant::now();
    let sc = load(scenario)?;
    let bar = ui.progress(2, "online");
    let online = hrc_online::run_online(&sc).map_err(online_failure)?;
    bar.inc(1);
    bar.set_message("offline");
    let offline = hrc_online::run_offline(&sc).map_err(online_failure)?;
    bar.finish_and_clear();
    let ok = matches!(online.status, hrc_online::OnlineStatus::Completed);
    let dir = out.unwrap_or_else(|| PathBuf::from("out").join(sc.slug()));
    let io = |e: std::io::Error| Failure::runtime(format!("{}: {e}", dir.display()));
    let mut summary = json!({
        "scenario": sc.name,
        "status": if ok { "ok".to_string() } else { format!("{:?}", online.status) },
        "online": online_summary(&online),
        "offline": online_summary(&offline),
    });
    let mut staged = Staged::new(&dir).map_err(io)?;
    if ok {
        staged
            .write("online.csv", hrc_online::online_csv(&online).as_bytes())
            .map_err(io)?;
        staged
            .write("offline.csv", hrc_online::online_csv(&offline).as_bytes())
            .map_err(io)?;
        if !no_report {
            let figs: Vec<hrc_report::Figure> = online_cmd::overlay_figures(&online, &offline)
                .iter()
                .map(hrc_report::render)
                .collect::<Result<_, _>>()
                .map_err(Failure::runtime)?;
            let meta = hrc_report::ReportInput {
                scenario_name: sc.name.clone(),
                scenario_toml: sc.source.clone(),
                metrics: hrc_report::metrics_from_json(&summary),
                status: "ok".into(),
                warnings: Vec::new(),
                figures: figs,
                animation_gif: None,
            };
            for (name, bytes) in hrc_report::report_files(&meta).map_err(Failure::runtime)? {
                staged.write(&name, &bytes).map_err(io)?;
            }
        }
    }
    summary["total_time_s"] = json!(started.elapsed().as_secs_f64());
    staged.write_json("summary.json", &summary).map_err(io)?;
    staged.commit().map_err(io)?;
    if !ok {
        return Err(Failure::Runtime(format!(
            "the online run did not complete: {:?}; summary in {}",
            online.status,
            dir.display()
        )));
    }
    ui.info(format!(
        "ran {} online ({:.2} s wall): {:.1} mm from the human's final target online, {:.1} mm offline; {} re-sweeps; energy exchanged {:.2} J online, {:.2} J offline -> {}",
        sc.name,
        started.elapsed().as_secs_f64(),
        online.metrics.final_distance * 1e3,
        offline.metrics.final_distance * 1e3,
        online.metrics.replans,
        online.metrics.energy,
        offline.metrics.energy,
        dir.display()
    ));
    Ok(())
}

fn cmd_compare(
    ui: Ui,
    scenario: Option<&Path>,
    out: Option<PathBuf>,
    format: Format,
) -> Result<(), Failure> {
    let sc = load(scenario)?;
    let stages = pipeline::stages(&sc).map_err(Failure::Input)?;
    let plan = sc.plan().map_err(Failure::input)?;
    if !plan.status().is_ok() {
        return Err(Failure::Runtime(format!(
            "planning failed (status {:?})",
            plan.status()
        )));
    }
    let kinds = hrc_control::ControllerKind::ALL;
    let bar = ui.progress(kinds.len() as u64, "controllers");
    let mut rows = Vec::new();
    let mut series = Vec::new();
    for kind in kinds {
        bar.set_message(kind.name());
        let c = hrc_control::ControllerSettings {
            kind,
            ..stages.controller.clone()
        };
        let (_, r) =
            hrc_sim::run_algorithm1(&plan, &stages.robot, &c, &stages.sim).map_err(sim_failure)?;
        if r.status.is_ok() {
            series.push((kind.name().to_string(), pipeline::tracking_series(&r)));
        }
        rows.push(r.metrics);
        bar.inc(1);
    }
    bar.finish_and_clear();
    let table = hrc_sim::CompareTable { rows };
    let dir = out.unwrap_or_else(|| PathBuf::from("out").join(sc.slug()));
    std::fs::create_dir_all(&dir).map_err(Failure::runtime)?;
    hrc_sim::write_compare_csv(&table, dir.join("compare.csv")).map_err(sim_failure)?;
    if !series.is_empty() {
        let opts = hrc_report::FigureOptions::default();
        let fig = hrc_report::compare_tracking(&series, &opts)
            .and_then(|s| hrc_report::render(&s))
            .map_err(Failure::runtime)?;
        hrc_report::write_report_files(
            &dir,
            &[
                ("compare_tracking.png".into(), fig.png.clone()),
                ("compare_tracking.svg".into(), fig.svg.into_bytes()),
            ],
        )
        .map_err(Failure::runtime)?;
    }
    match format {
        Format::Json => {
            let v: Vec<_> = table
                .rows
                .iter()
                .map(|m| {
                    json!({"controller": m.controller, "status": m.status, "rms_error": nums(&m.rms_error),
                           "rms_error_second_half": nums(&m.rms_error_second_half), "max_error": nums(&m.max_error),
                           "final_error": nums(&m.final_error), "peak_torque": nums(&m.peak_torque),
                           "effort": num(m.effort), "saturated_samples": m.saturated_samples, "sim_time_s": m.sim_time_s})
                })
                .collect();
            println!("{}", serde_json::Value::Array(v));
        }
        Format::Text => {
            let f = |v: &[f64], p: usize| {
                v.iter()
                    .map(|x| format!("{x:.p$}"))
                    .collect::<Vec<_>>()
                    .join("/")
            };
            println!(
                "{:<16} {:<10} {:>17} {:>17} {:>17} {:>15} {:>12}",
                "controller",
                "status",
                "rms e (rad)",
                "rms e 2nd half",
                "final e (rad)",
                "peak τ (N·m)",
                "effort"
            );
            for m in &table.rows {
                let status = if m.status == "completed" {
                    "ok"
                } else {
                    "diverged"
                };
                println!(
                    "{:<16} {:<10} {:>17} {:>17} {:>17} {:>15} {:>12.1}",
                    m.controller,
                    status,
                    f(&m.rms_error, 4),
                    f(&m.rms_error_second_half, 4),
                    f(&m.final_error, 4),
                    f(&m.peak_torque, 1),
                    m.effort
                );
            }
            ui.log(0, format!("wrote {}", dir.join("compare.csv").display()));
        }
    }
    Ok(())
}

fn cmd_init(ui: Ui, file: Option<PathBuf>, force: bool) -> Result<(), Failure> {
    let path = file.unwrap_or_else(|| PathBuf::from("scenario.toml"));
    if path.exists() && !force {
        return Err(Failure::Input(format!(
            "{}: exists; use --force to overwrite",
            path.display()
        )));
    }
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("scenario.toml");
    let mut staged = Staged::new(dir).map_err(Failure::runtime)?;
    staged
        .write(name, PAPER_TOML.as_bytes())
        .map_err(Failure::runtime)?;
    staged.commit().map_err(Failure::runtime)?;
    ui.info(format!(
        "wrote {} (the paper scenario); check it with `hrc check {}`",
        path.display(),
        path.display()
    ));
    Ok(())
}

/// Loads a scenario and checks every section a later stage reads (`[robot]`, `[controller]`, `[sim]`,
/// and the online sections when present), so that `hrc check` catches what `hrc run` would reject.
fn load_checked(path: &Path) -> Result<Scenario, String> {
    let sc = Scenario::load(path).map_err(|e| e.to_string())?;
    let stages = pipeline::stages(&sc)?;
    stages
        .robot
        .build()
        .map_err(|e| format!("{}: {e}", sc.file))?;
    if ["online", "human_agent", "phases"]
        .iter()
        .any(|n| sc.section(n).is_some())
    {
        let cfg = hrc_online::OnlineConfig::from_scenario(&sc)
            .map_err(|e| format!("{}: {e}", sc.file))?;
        cfg.validate().map_err(|e| format!("{}: {e}", sc.file))?;
    }
    Ok(sc)
}

fn cmd_check(path: &Path, format: Format) -> Result<(), Failure> {
    match load_checked(path) {
        Ok(sc) => {
            match format {
                Format::Json => println!(
                    "{}",
                    json!({"ok": true, "file": path.display().to_string(), "name": sc.name,
                           "task_dim": sc.model.task_dim(), "t0": sc.boundary.t0, "tf": sc.boundary.tf})
                ),
                Format::Text => println!(
                    "{}: ok ({}, n_e = {}, horizon {} to {} s)",
                    path.display(),
                    sc.name,
                    sc.model.task_dim(),
                    sc.boundary.t0,
                    sc.boundary.tf
                ),
            }
            Ok(())
        }
        Err(e) => {
            let located = Scenario::load(path).err();
            if format == Format::Json {
                let (line, column, key) = match &located {
                    Some(hrc_scenario::ScenarioError::Invalid {
                        line, column, key, ..
                    }) => (Some(*line), Some(*column), Some(key.clone())),
                    Some(hrc_scenario::ScenarioError::Syntax { line, column, .. }) => {
                        (Some(*line), Some(*column), None)
                    }
                    _ => (None, None, None),
                };
                println!(
                    "{}",
                    json!({"ok": false, "file": path.display().to_string(), "line": line, "column": column, "key": key, "error": e})
                );
            }
            Err(Failure::Input(e))
        }
    }
}

fn cmd_dynamics(
    robot: &str,
    q: Vec<f64>,
    qd: Option<Vec<f64>>,
    qdd: Option<Vec<f64>>,
) -> Result<(), Failure> {
    let model = hrc_robot::load_robot(robot).map_err(Failure::input)?;
    let n = model.dof();
    let qd = qd.unwrap_or_else(|| vec![0.0; n]);
    let qdd = qdd.unwrap_or_else(|| vec![0.0; n]);
    let report = hrc_robot::dynamics_report(&model, &q, &qd, &qdd).map_err(Failure::input)?;
    println!(
        "{}",
        serde_json::to_string(&report).map_err(Failure::runtime)?
    );
    Ok(())
}
