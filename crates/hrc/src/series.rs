//! The inputs of the report stage (`hrc-report` knows only plain columns): the plan, a closed loop
//! and the arm animation's frames.

use hrc_planner::AnyPlan;
use hrc_report::{ArmFrames, PlanSeries, TrackingSeries};
use hrc_robot::RobotModel;
use hrc_sim::SimResult;

/// The plan sampled at `times` as report input.
pub fn plan_series(plan: &AnyPlan, times: &[f64], rows: &[f64]) -> PlanSeries {
    let n = plan.task_dim();
    let w = 4 * n;
    let col = |j: usize| {
        (0..times.len())
            .map(|k| rows[k * w + j])
            .collect::<Vec<f64>>()
    };
    let (t0, tf) = plan.horizon();
    let (x0, _) = plan.eval(t0);
    let (xf, _) = plan.eval(tf);
    PlanSeries {
        t: times.to_vec(),
        n_e: n,
        x: (0..n).map(col).collect(),
        v: (n..2 * n).map(col).collect(),
        f: (2 * n..3 * n).map(col).collect(),
        u: (3 * n..4 * n).map(col).collect(),
        start: x0.as_slice()[..n].to_vec(),
        goal: xf.as_slice()[..n].to_vec(),
    }
}

/// A closed-loop run as report input.
pub fn tracking_series(r: &SimResult) -> TrackingSeries {
    let s = &r.series;
    let n = s.n;
    let per_joint = |v: &Vec<f64>| {
        (0..n)
            .map(|j| (0..s.len()).map(|k| v[k * n + j]).collect())
            .collect()
    };
    TrackingSeries {
        t: s.t.clone(),
        q: per_joint(&s.q),
        q_d: per_joint(&s.q_d),
        e: per_joint(&s.e),
        e_c: per_joint(&s.e_c),
        tau: per_joint(&s.tau),
        k_r: s.k_r.clone(),
    }
}

/// Frames of the arm animation: the arm's links from the logged joint angles, the planned path, and
/// the planned human force at the tip. The planar arm is drawn in its plane; a spatial arm is drawn
/// projected onto the plane of the two task axes along which the planned path moves most (for the
/// Panda hand-over: the y–z plane, a front view). `None` when the task space is 1-D.
pub fn arm_frames(
    plan: &AnyPlan,
    model: &RobotModel,
    r: &SimResult,
) -> Option<Result<ArmFrames, hrc_report::ReportError>> {
    let n_e = plan.task_dim();
    let ts = tracking_series(r);
    let (t0, _) = plan.horizon();
    if let (Some(p), 2) = (hrc_sim::planar2_params_of(model), n_e) {
        let path: Vec<(f64, f64)> =
            ts.t.iter()
                .map(|&t| {
                    let (x, _) = plan.eval(t0 + t);
                    (x[0], x[1])
                })
                .collect();
        let force: Vec<(f64, f64)> =
            ts.t.iter()
                .map(|&t| {
                    let (x, _) = plan.eval(t0 + t);
                    (x[4], x[5])
                })
                .collect();
        return Some(ArmFrames::from_planar(
            &ts.t,
            &ts.q,
            &[p.l1, p.l2],
            (0.0, 0.0),
            path,
            force,
        ));
    }
    if n_e < 2 {
        return None;
    }
    // The two task axes with the largest range of the planned path.
    let samples: Vec<(Vec<f64>, Vec<f64>)> =
        ts.t.iter()
            .map(|&t| {
                let (x, _) = plan.eval(t0 + t);
                (
                    x.as_slice()[..n_e].to_vec(),
                    x.as_slice()[2 * n_e..3 * n_e].to_vec(),
                )
            })
            .collect();
    let range = |i: usize| {
        let (lo, hi) = samples
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (x, _)| {
                (a.min(x[i]), b.max(x[i]))
            });
        hi - lo
    };
    let mut axes: Vec<usize> = (0..n_e).collect();
    axes.sort_by(|&a, &b| range(b).total_cmp(&range(a)));
    let (a, b) = (axes[0].min(axes[1]), axes[0].max(axes[1]));
    let s = &r.series;
    let mut data = model.create_data();
    let mut joints = Vec::with_capacity(s.len());
    for k in 0..s.len() {
        let q = s.row(&s.q, k);
        if hrc_robot::forward_kinematics(model, &mut data, q).is_err() {
            return None;
        }
        let mut chain = vec![(0.0, 0.0)];
        chain.extend(data.o_m_i.iter().map(|m| (m.trans[a], m.trans[b])));
        if let Ok(p) = hrc_robot::frame_position(model, &mut data, q, model.ee_frame()) {
            chain.push((p[a], p[b]));
        }
        joints.push(chain);
    }
    Some(Ok(ArmFrames {
        t: ts.t.clone(),
        joints,
        desired_path: samples.iter().map(|(x, _)| (x[a], x[b])).collect(),
        tip_force: samples.iter().map(|(_, f)| (f[a], f[b])).collect(),
    }))
}
