//! `hrc`: task-specific physical human–robot collaboration from the command line.
//!
//! Exit codes: 0 success, 1 runtime failure (numerical failure, divergence, I/O), 2 bad input.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};
use hrc_planner::{plan_interaction, time_grid, AnyPlan};
use hrc_scenario::{Scenario, PAPER_TOML};
use serde_json::json;

mod output;
use output::Staged;

/// Task-specific physical human–robot collaboration: optimal interaction plans (iDRE) and their
/// tracking by a robot arm.
#[derive(Parser)]
#[command(name = "hrc", version, about, long_about = None, after_help = "Exit codes: 0 success, 1 runtime failure, 2 bad input.\nExample: hrc plan --out out/paper")]
struct Cli {
    #[command(subcommand)]
    command: Command,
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
    let result = match cli.command {
        Command::Plan { scenario, out, dt } => cmd_plan(scenario.as_deref(), out, dt),
        Command::Init { file, force } => cmd_init(file, force),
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

fn cmd_plan(scenario: Option<&Path>, out: Option<PathBuf>, dt: f64) -> Result<(), Failure> {
    let sc = load(scenario)?;
    let started = Instant::now();
    let (t0, tf) = (sc.boundary.t0, sc.boundary.tf);
    let times = time_grid(t0, tf, dt).map_err(Failure::input)?;
    let plan = plan_interaction(&sc.model, &sc.boundary, &sc.planner).map_err(Failure::input)?;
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
    staged
        .write(
            "summary.json",
            serde_json::to_string_pretty(&summary)
                .unwrap_or_default()
                .as_bytes(),
        )
        .map_err(io)?;
    staged.commit().map_err(io)?;
    if !ok {
        return Err(Failure::Runtime(format!(
            "planning did not converge (status {status}); summary in {}",
            dir.join("summary.json").display()
        )));
    }
    println!(
        "planned {} ({} samples, tf = {tf} s): cost {:.6}, endpoint errors {:.1e} / {:.1e}, {:.2} ms -> {}",
        sc.name,
        times.len(),
        plan.cost(),
        st.endpoint_error_start,
        st.endpoint_error_goal,
        elapsed * 1e3,
        dir.display()
    );
    Ok(())
}

fn cmd_init(file: Option<PathBuf>, force: bool) -> Result<(), Failure> {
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
    println!(
        "wrote {} (the paper scenario); check it with `hrc check {}`",
        path.display(),
        path.display()
    );
    Ok(())
}

fn cmd_check(path: &Path, format: Format) -> Result<(), Failure> {
    match Scenario::load(path) {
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
            if format == Format::Json {
                let (line, column, key) = match &e {
                    hrc_scenario::ScenarioError::Invalid {
                        line, column, key, ..
                    } => (Some(*line), Some(*column), Some(key.clone())),
                    hrc_scenario::ScenarioError::Syntax { line, column, .. } => {
                        (Some(*line), Some(*column), None)
                    }
                    _ => (None, None, None),
                };
                println!(
                    "{}",
                    json!({"ok": false, "file": path.display().to_string(), "line": line, "column": column, "key": key, "error": e.to_string()})
                );
            }
            Err(Failure::input(e))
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
