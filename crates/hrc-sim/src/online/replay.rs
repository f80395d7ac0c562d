//! Log replay (`hrc replay`, issue #26): the controller side alone on a recorded log — time, joint
//! positions and velocities and the measured force per tick — with the commanded torques and the
//! telemetry out (`replay.csv`). Format: docs/SENSORS.md, "Log replay".
//!
//! The log is any CSV with a header that has the columns `t`, `q1..qn`, `dq1..dqn` and
//! `f_meas1..f_meas{n_e}` (the names of `online.csv`, docs/NOTATION.md; other columns are ignored,
//! in any order). Each row is one tick, given to [`OnlineController::step_tick`] as it is: the
//! `[online.sensor]` chain then reads `f_meas` in its frame and sign.

use std::io::Write as _;

use hrc_io::push_f64;

use super::config::OnlineConfig;
use crate::{DivergenceReason, RunStatus};
use hrc_rt::Mode;
use hrc_rt::OnlineController;
use hrc_rt::OnlineError;
use hrc_rt::MAX_DOF;

/// A log that cannot be replayed: a missing column, a value that is not a finite number, or a bad
/// configuration. `line` is 1-based (the header is line 1), `column` 1-based (the CSV field).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// The log's text.
    #[error("{line}:{column}: {message}")]
    Log {
        /// Line, 1-based.
        line: u64,
        /// Field, 1-based (0: the whole line).
        column: usize,
        /// What is wrong and what was expected.
        message: String,
    },
    /// The scenario's online configuration.
    #[error(transparent)]
    Online(#[from] OnlineError),
}

/// One recorded tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogRow {
    /// Time, s.
    pub t: f64,
    /// Joint positions, rad or m (first `n`).
    pub q: [f64; MAX_DOF],
    /// Joint velocities (first `n`).
    pub dq: [f64; MAX_DOF],
    /// Measured force (first `n_e`), N, in `[online.sensor]`'s frame and sign.
    pub f_meas: [f64; 3],
}

/// A parsed log: its rows, for `n` joints and task dimension `n_e`.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayLog {
    /// Joints.
    pub dof: usize,
    /// Task dimension.
    pub task_dim: usize,
    /// The ticks in file order.
    pub rows: Vec<LogRow>,
}

/// What [`replay_text`] returns.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayResult {
    /// `replay.csv`: header [`replay_header`], one row per stepped tick.
    pub csv: String,
    /// Rows stepped.
    pub ticks: usize,
    /// How it ended: [`RunStatus::Completed`] (every row stepped), or
    /// [`RunStatus::Diverged`] with [`DivergenceReason::Controller`] at the time of the row the
    /// controller rejected (its message; the rows before it are written).
    pub status: RunStatus,
}

/// The header of `replay.csv` for task dimension `n_e` and `n` joints.
pub fn replay_header(n_e: usize, n: usize) -> String {
    let mut cols = vec!["t".to_string()];
    let mut group = |name: &str, k: usize| cols.extend((1..=k).map(|i| format!("{name}{i}")));
    for c in ["tau", "tau_raw"] {
        group(c, n);
    }
    for c in ["x", "dx", "x_ref", "u", "goal", "gest"] {
        group(c, n_e);
    }
    for c in ["q_ref", "dq_ref"] {
        group(c, n);
    }
    cols.extend(["phase", "feedback", "limited", "hold"].map(String::from));
    cols.join(",")
}

/// Parses a log (module documentation) for `n` joints and task dimension `n_e`.
pub fn parse_replay_log(text: &str, n: usize, n_e: usize) -> Result<ReplayLog, ReplayError> {
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header = rd
        .headers()
        .map_err(|e| ReplayError::Log {
            line: 1,
            column: 0,
            message: format!("unreadable header: {e}"),
        })?
        .clone();
    let find = |name: String| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| ReplayError::Log {
                line: 1,
                column: 0,
                message: format!(
                    "no column `{name}`: expected t, q1..q{n}, dq1..dq{n} and f_meas1..f_meas{n_e} \
                     (the online.csv names)"
                ),
            })
    };
    let t_col = find("t".into())?;
    let cols = |stem: &str, k: usize| -> Result<Vec<usize>, ReplayError> {
        (1..=k).map(|i| find(format!("{stem}{i}"))).collect()
    };
    let (q_cols, dq_cols, f_cols) = (cols("q", n)?, cols("dq", n)?, cols("f_meas", n_e)?);
    let mut rows = Vec::new();
    for rec in rd.records() {
        let rec = rec.map_err(|e| ReplayError::Log {
            line: e.position().map_or(0, |p| p.line()),
            column: 0,
            message: e.to_string(),
        })?;
        let line = rec.position().map_or(0, |p| p.line());
        let get = |c: usize| -> Result<f64, ReplayError> {
            let s = rec.get(c).unwrap_or("");
            match s.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(ReplayError::Log {
                    line,
                    column: c + 1,
                    message: format!("`{}` = `{s}`: expected a finite number", &header[c]),
                }),
            }
        };
        let mut r = LogRow {
            t: get(t_col)?,
            q: [0.0; MAX_DOF],
            dq: [0.0; MAX_DOF],
            f_meas: [0.0; 3],
        };
        for (i, c) in q_cols.iter().enumerate() {
            r.q[i] = get(*c)?;
        }
        for (i, c) in dq_cols.iter().enumerate() {
            r.dq[i] = get(*c)?;
        }
        for (i, c) in f_cols.iter().enumerate() {
            r.f_meas[i] = get(*c)?;
        }
        rows.push(r);
    }
    Ok(ReplayLog {
        dof: n,
        task_dim: n_e,
        rows,
    })
}

/// Replays the log text `log` on the online controller of `cfg` (online mode, created once):
/// each row is one [`OnlineController::step_tick`].
pub fn replay_text(cfg: &OnlineConfig, log: &str) -> Result<ReplayResult, ReplayError> {
    let mut ctl = OnlineController::new(cfg, Mode::Online)?;
    let (n, ne) = (ctl.dof(), ctl.task_dim());
    if n > MAX_DOF {
        return Err(OnlineError::DimensionMismatch {
            what: "robot joints".into(),
            expected: MAX_DOF,
            found: n,
        }
        .into());
    }
    let parsed = parse_replay_log(log, n, ne)?;
    Ok(replay_log(&mut ctl, &parsed))
}

/// [`replay_text`] of a parsed log on a controller (stepped from its current state).
pub fn replay_log(ctl: &mut OnlineController, log: &ReplayLog) -> ReplayResult {
    let (n, ne) = (ctl.dof(), ctl.task_dim());
    let mut csv = replay_header(ne, n).into_bytes();
    csv.push(b'\n');
    let mut tau = [0.0; MAX_DOF];
    let mut status = RunStatus::Completed;
    let mut ticks = 0;
    let field = |csv: &mut Vec<u8>, v: f64| {
        csv.push(b',');
        push_f64(csv, v);
    };
    for r in &log.rows {
        let tick = match ctl.step_tick(r.t, &r.q[..n], &r.dq[..n], &r.f_meas[..ne], &mut tau[..n]) {
            Ok(tick) => tick,
            Err(e) => {
                status = RunStatus::Diverged {
                    t: r.t,
                    reason: DivergenceReason::Controller {
                        message: e.to_string(),
                    },
                };
                break;
            }
        };
        ticks += 1;
        push_f64(&mut csv, r.t);
        for a in [&tick.tau, &tick.tau_raw] {
            for &v in &a[..n] {
                field(&mut csv, v);
            }
        }
        for a in [
            &tick.x,
            &tick.xd,
            &tick.x_ref,
            &tick.u,
            &tick.goal,
            &tick.goal_estimate,
        ] {
            for &v in &a.as_slice()[..ne] {
                field(&mut csv, v);
            }
        }
        for a in [&tick.q_d, &tick.dq_d] {
            for &v in &a[..n] {
                field(&mut csv, v);
            }
        }
        let _ = writeln!(
            csv,
            ",{},{},{},{}",
            ctl.config().phase_at(r.t),
            tick.feedback as u8,
            tick.limited as u8,
            tick.hold as u8
        );
    }
    // Only ASCII (digits, signs, points, commas, the header's names) was written.
    let csv = String::from_utf8(csv)
        .unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned());
    ReplayResult { csv, ticks, status }
}
