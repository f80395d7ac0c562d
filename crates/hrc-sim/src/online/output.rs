//! CSV text of online runs (this crate returns data; the `hrc` facade writes files).

use super::sample::{OnlineResult, OnlineSample, OnlineSink};
use hrc_io::push_f64;
use std::io::Write as _;

/// The header of [`online_csv`] for the planar arm (`n_e = 2`, 2 joints); [`online_header`] in
/// general.
pub const ONLINE_HEADER: &str = "t,x1,x2,dx1,dx2,x_ref1,x_ref2,f_h1,f_h2,f_meas1,f_meas2,intent1,intent2,goal1,goal2,gest1,gest2,q1,q2,q_ref1,q_ref2,tau_raw1,tau_raw2,tau1,tau2,u1,u2,phase,feedback,limited,dq1,dq2,f_h_s2_1,f_h_s2_2,f_h_s3_1,f_h_s3_2,f_h_s4_1,f_h_s4_2";

const TASK_COLS: [&str; 8] = [
    "x", "dx", "x_ref", "f_h", "f_meas", "intent", "goal", "gest",
];
const JOINT_COLS: [&str; 4] = ["q", "q_ref", "tau_raw", "tau"];

/// The columns after `limited`: joint velocities and the force at the RK4 stages 2–4.
const REPLAY_COLS: [&str; 3] = ["f_h_s2_", "f_h_s3_", "f_h_s4_"];

/// The header of [`online_csv`] for task dimension `n_e` and `n` joints (1-based column suffixes).
pub fn online_header(n_e: usize, n: usize) -> String {
    let mut cols = vec!["t".to_string()];
    let group = |cols: &mut Vec<String>, name: &str, k: usize| {
        cols.extend((1..=k).map(|i| format!("{name}{i}")));
    };
    for c in TASK_COLS {
        group(&mut cols, c, n_e);
    }
    for c in JOINT_COLS {
        group(&mut cols, c, n);
    }
    group(&mut cols, "u", n_e);
    cols.extend(["phase", "feedback", "limited"].map(String::from));
    group(&mut cols, "dq", n);
    for c in REPLAY_COLS {
        group(&mut cols, c, n_e);
    }
    cols.join(",")
}

/// The time series of a run as CSV text (one row per tick; header [`online_header`]; units: s, m,
/// m/s, N, rad, N·m, m/s²; names as in docs/NOTATION.md, "Column names": `dx` is the end-effector
/// velocity, `q_ref` the joint reference `q_d`, `feedback`/`limited` are 0/1).
/// For an independent replay of the plant (fixtures/mujoco/replay_mujoco.py) the last columns hold
/// the joint velocities `dq` (rad/s, [`OnlineSample::dq`](crate::OnlineSample::dq)) and the human
/// force at the RK4 stages 2–4 of the step from `t` (`f_h_s2_*`, `f_h_s3_*` at `t + dt/2`, `f_h_s4_*`
/// at `t + dt`, N; stage 1 is `f_h`; NaN in the last row, which takes no step).
pub fn online_csv(r: &OnlineResult) -> String {
    let (ne, n) = (r.task_dim, r.dof);
    let mut s = Vec::with_capacity(r.series.len() * (150 * ne + 80 * n) + 400);
    write_online_csv_to(&mut s, r).expect("writing to memory");
    String::from_utf8(s).expect("CSV text is UTF-8")
}

/// [`online_csv`] written row by row to `w` (the same bytes, without the text in memory).
pub fn write_online_csv_to(w: &mut dyn std::io::Write, r: &OnlineResult) -> std::io::Result<()> {
    let mut sink = OnlineCsvSink::new(w, r.task_dim, r.dof)?;
    for p in &r.series {
        sink.push(p)?;
    }
    Ok(())
}

/// Streams [`online_csv`] to `W` as the samples arrive ([`OnlineSink`]): the header when made, then
/// one row per sample, the same bytes as [`write_online_csv_to`] of the stored series. Give it a
/// buffered writer (e.g. `hrc_io::StagedWriter`): a row is some 80 small writes.
pub struct OnlineCsvSink<W: std::io::Write> {
    w: W,
    n_e: usize,
    n: usize,
    /// The row being written, reused (one write of the whole row).
    line: Vec<u8>,
}

impl<W: std::io::Write> OnlineCsvSink<W> {
    /// Writes the header ([`online_header`]) for task dimension `n_e` and `n` joints (as
    /// [`crate::OnlineSim::task_dim`] and [`crate::OnlineSim::dof`] tell).
    pub fn new(mut w: W, n_e: usize, n: usize) -> std::io::Result<Self> {
        writeln!(w, "{}", online_header(n_e, n))?;
        Ok(Self {
            w,
            n_e,
            n,
            line: Vec::new(),
        })
    }

    /// The writer, with every row written to it (not flushed).
    pub fn into_inner(self) -> W {
        self.w
    }
}

impl<W: std::io::Write> OnlineSink for OnlineCsvSink<W> {
    fn push(&mut self, p: &OnlineSample) -> std::io::Result<()> {
        let (ne, n) = (self.n_e, self.n);
        let line = &mut self.line;
        line.clear();
        let field = |line: &mut Vec<u8>, x: f64| {
            line.push(b',');
            push_f64(line, x);
        };
        push_f64(line, p.t);
        for a in [
            p.x,
            p.xd,
            p.x_ref,
            p.f_true,
            p.f_meas,
            p.intent,
            p.goal,
            p.goal_estimate,
        ] {
            for &x in &a[..ne] {
                field(line, x);
            }
        }
        for a in [p.q, p.q_d, p.tau_raw, p.tau] {
            for &x in &a[..n] {
                field(line, x);
            }
        }
        for &x in &p.u[..ne] {
            field(line, x);
        }
        write!(
            line,
            ",{},{},{}",
            p.phase, p.feedback as u8, p.limited as u8
        )?;
        for &x in &p.dq[..n] {
            field(line, x);
        }
        for f in &p.f_stages {
            for &x in &f[..ne] {
                field(line, x);
            }
        }
        line.push(b'\n');
        self.w.write_all(line)
    }
}
