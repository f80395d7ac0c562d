//! CSV text of online runs and sweeps; files are written through `hrc_io` (atomic, staged).

use std::path::Path;

use crate::error::OnlineError;
use crate::shard::{SweepMeta, SWEEP_HEADER};
use crate::sim::OnlineResult;
use crate::sweep::SweepRow;

fn io(path: &Path, e: impl ToString) -> OnlineError {
    OnlineError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

fn atomic(path: &Path, body: &[u8]) -> Result<(), OnlineError> {
    hrc_io::write_file_atomic(path, body).map_err(|e| io(path, e))
}

/// The header of [`online_csv`].
pub const ONLINE_HEADER: &str = "t,x1,x2,xd1,xd2,xref1,xref2,f1,f2,fmeas1,fmeas2,intent1,intent2,goal1,goal2,gest1,gest2,q1,q2,qd_ref1,qd_ref2,tau_raw1,tau_raw2,tau1,tau2,u1,u2,phase,feedback,limited";

/// The time series of a run as CSV text (one row per tick; units: s, m, m/s, N, rad, N·m, m/s²;
/// `qd_ref` is the joint reference `q_d`, `feedback`/`limited` are 0/1).
pub fn online_csv(r: &OnlineResult) -> String {
    let mut s = String::with_capacity(r.series.len() * 300 + 400);
    s.push_str(ONLINE_HEADER);
    s.push('\n');
    for p in &r.series {
        let mut v: Vec<f64> = vec![p.t];
        for a in [
            p.x,
            p.xd,
            p.x_ref,
            p.f_true,
            p.f_meas,
            p.intent,
            p.goal,
            p.goal_estimate,
            p.q,
            p.q_d,
            p.tau_raw,
            p.tau,
            p.u,
        ] {
            v.extend_from_slice(&a);
        }
        let row: Vec<String> = v.iter().map(|x| format!("{x}")).collect();
        s.push_str(&row.join(","));
        s.push_str(&format!(
            ",{},{},{}\n",
            p.phase, p.feedback as u8, p.limited as u8
        ));
    }
    s
}

/// Writes [`online_csv`] to `path` atomically.
pub fn write_online_csv(path: &Path, r: &OnlineResult) -> Result<(), OnlineError> {
    atomic(path, online_csv(r).as_bytes())
}

/// The text of a sweep CSV: the metadata line ([`SweepMeta::line`]), [`SWEEP_HEADER`] and one row per
/// run (see [`SweepRow`] for the columns). No rows (an empty shard) gives the two header lines only.
pub fn sweep_csv(meta: &SweepMeta, rows: &[SweepRow]) -> Result<String, OnlineError> {
    let fail = |e: String| OnlineError::Io {
        path: "sweep CSV".into(),
        message: e,
    };
    let mut text = meta.line().into_bytes();
    text.reserve(rows.len() * 200 + SWEEP_HEADER.len() + 1);
    text.extend_from_slice(SWEEP_HEADER.as_bytes());
    text.push(b'\n');
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(text);
    for r in rows {
        w.serialize(r).map_err(|e| fail(e.to_string()))?;
    }
    let text = w.into_inner().map_err(|e| fail(e.to_string()))?;
    String::from_utf8(text).map_err(|e| fail(e.to_string()))
}

/// Writes [`sweep_csv`] to `path` atomically.
pub fn write_sweep_csv(
    path: &Path,
    meta: &SweepMeta,
    rows: &[SweepRow],
) -> Result<(), OnlineError> {
    atomic(path, sweep_csv(meta, rows)?.as_bytes())
}
