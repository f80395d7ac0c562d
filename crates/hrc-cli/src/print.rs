//! What the commands print: rounded numbers with units, and tables whose columns fit their cells.

use std::path::Path;

/// Rows of cells as left-aligned columns two spaces apart, the first row the header.
pub fn table(rows: &[Vec<String>]) -> Vec<String> {
    let cols = rows.iter().map(Vec::len).max().unwrap_or(0);
    let width: Vec<usize> = (0..cols)
        .map(|j| {
            rows.iter()
                .filter_map(|r| r.get(j))
                .map(|c| c.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    rows.iter()
        .map(|r| {
            let cells: Vec<String> = r
                .iter()
                .enumerate()
                .map(|(j, c)| format!("{c:<w$}", w = width[j]))
                .collect();
            cells.join("  ").trim_end().to_string()
        })
        .collect()
}

pub fn plan_line(name: &str, s: &hrc::PlanSummary, dir: &Path) -> String {
    format!(
        "planned {name} ({} samples, t = {} to {} s): cost {:.4}, endpoint errors {:.1e} / {:.1e}, {:.1} ms -> {}",
        s.samples,
        s.t0,
        s.tf,
        s.cost,
        s.endpoint_error_start,
        s.endpoint_error_goal,
        s.solve_time_s * 1e3,
        dir.display()
    )
}

pub fn plan_stats(s: &hrc::PlanSummary) -> String {
    let c = &s.stats;
    format!(
        "planner: {} forward, {} backward and {} costate steps ({} rejected), {} right-hand-side evaluations, largest condition number {:.2e}",
        c.forward_steps, c.backward_steps, c.costate_steps, c.rejected_steps, c.rhs_evals, c.max_condition
    )
}

pub fn reference_stats(r: &hrc::ReferenceStats) -> String {
    format!(
        "reference: {} IK, smallest singular value {:.3} m/rad, {} damped samples, largest IK residual {:.1e} m, {} joint-limit violations, smallest limit margin {:.3} rad",
        if r.analytic_ik { "closed-form" } else { "numeric" },
        r.min_singular_value,
        r.damped_samples,
        r.max_ik_residual,
        r.limit_violations,
        r.min_limit_margin
    )
}

/// The printed result of `hrc run`: a first line, then the key numbers, one per line.
pub fn run_lines(s: &hrc::RunSummary, wall_s: f64, dir: &Path) -> Vec<String> {
    let mut out = vec![format!(
        "ran {} ({wall_s:.2} s wall): {} -> {}",
        s.scenario,
        s.status,
        dir.display()
    )];
    let rows: Vec<Vec<String>> = hrc::key_numbers(s)
        .into_iter()
        .skip(1)
        .map(|k| vec![k.label, k.value])
        .collect();
    out.extend(table(&rows).into_iter().map(|l| format!("  {l}")));
    out
}

/// The printed result of the default demo: both configurations side by side.
pub fn demo_lines(d: &hrc::DemoReport, wall_s: f64, dir: &Path) -> Vec<String> {
    let mut out = vec![format!(
        "ran the paper's scenario twice on the same plan ({wall_s:.2} s wall) -> {}",
        dir.display()
    )];
    let t = d.side_by_side();
    let mut rows = vec![std::iter::once(String::new())
        .chain(t.columns.iter().cloned())
        .collect::<Vec<_>>()];
    rows.extend(
        t.rows
            .into_iter()
            .map(|r| std::iter::once(r.label).chain(r.values).collect()),
    );
    out.extend(table(&rows).into_iter().map(|l| format!("  {l}")));
    out
}

pub fn sweep_lines(s: &hrc::SweepReport, wall_s: f64) -> Vec<String> {
    let o = &s.options;
    let m = &s.summary;
    let mut out = vec![
        format!(
            "runs {}..{} of {} (seed {}, shard {}/{}) in {wall_s:.1} s",
            s.first_run, s.end_run, o.runs, o.seed, o.shard.index, o.shard.count
        ),
        format!(
            "success rate {:.1} % ({}/{}), median final distance {:.1} mm, worst {:.1} mm, max force {:.1} N, mean re-sweeps {:.2}",
            100.0 * m.success_rate,
            m.successes,
            m.runs,
            m.median_final_distance * 1e3,
            m.max_final_distance * 1e3,
            m.max_force,
            m.mean_replans
        ),
    ];
    for (mode, n) in &m.failure_modes {
        out.push(format!("  failure mode {mode}: {n}"));
    }
    out
}

/// Per-joint values joined for up to three joints; the largest over the joints beyond that.
fn joints(v: &[f64], decimals: usize) -> String {
    if v.len() <= 3 {
        let s: Vec<String> = v.iter().map(|x| format!("{x:.decimals$}")).collect();
        s.join(" / ")
    } else {
        let m = v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        format!("{m:.decimals$}")
    }
}

/// The `hrc compare` table, readable for any number of joints (per-joint values are in
/// `compare.csv`; beyond three joints a cell shows the largest over the joints).
pub fn compare_table(rows: &[hrc::CompareRow]) -> Vec<String> {
    let n = rows.first().map_or(0, |r| r.tracking.rms_error.len());
    let per = if n <= 3 {
        String::new()
    } else {
        ", max of joints".to_string()
    };
    let mut t = vec![vec![
        "controller".to_string(),
        "status".to_string(),
        format!("rms e (rad{per})"),
        format!("rms e 2nd half (rad{per})"),
        format!("final e (rad{per})"),
        "ee to goal (mm)".to_string(),
        format!("peak τ (N·m{per})"),
        "effort (N²·m²·s)".to_string(),
    ]];
    for row in rows {
        let r = &row.tracking;
        t.push(vec![
            r.controller.clone(),
            r.status.to_string(),
            joints(&r.rms_error, 4),
            joints(&r.rms_error_second_half, 4),
            joints(&r.final_error, 4),
            format!("{:.1}", row.final_ee_error_mm),
            joints(&r.peak_torque, 1),
            format!("{:.1}", r.effort),
        ]);
    }
    table(&t)
}
