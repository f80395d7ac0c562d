//! The inputs of the report stage (`hrc-report` knows only plain columns): the plan, a closed loop
//! and the arm animation's frames.

use hrc_planner::AnyPlan;
use hrc_report::{ArmFrame, ArmFrames, ArmTrace, PlanSeries, Point, TrackingSeries};
use hrc_robot::RobotModel;
use hrc_sim::SimResult;

use crate::plan::PlanReport;

/// Most samples of a plan drawn in the figures: a plan with more (a horizon over 200 s at the
/// default 1 kHz) is drawn from evenly spread samples, its first and last included, so that figure
/// data stays bounded; the figures decimate further for drawing.
pub const MAX_PLAN_FIGURE_SAMPLES: usize = 200_001;

/// The plan's samples as report input (every sample up to [`MAX_PLAN_FIGURE_SAMPLES`], evenly
/// spread ones beyond).
pub fn plan_series(p: &PlanReport) -> PlanSeries {
    let plan = &p.plan;
    let n = plan.task_dim();
    let picks: Vec<usize> = p.grid.picks(MAX_PLAN_FIGURE_SAMPLES).collect();
    let mut cols = vec![Vec::with_capacity(picks.len()); 4 * n];
    let mut t = Vec::with_capacity(picks.len());
    let mut cur = hrc_planner::Cursor::default();
    let mut row = vec![0.0; 4 * n];
    for &k in &picks {
        let tk = p.grid.time(k);
        plan.sample_row(tk, &mut cur, &mut row);
        t.push(tk);
        for (c, v) in cols.iter_mut().zip(&row) {
            c.push(*v);
        }
    }
    let hrc_planner::Horizon { t0, tf } = plan.horizon();
    let x0 = plan.eval(t0).x;
    let xf = plan.eval(tf).x;
    let u = cols.split_off(3 * n);
    let f = cols.split_off(2 * n);
    let v = cols.split_off(n);
    PlanSeries {
        t,
        n_e: n,
        x: cols,
        v,
        f,
        u,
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
    let t0 = plan.horizon().t0;
    if let (Some(p), 2) = (hrc_robot::planar2_params_of(model), n_e) {
        let path: Vec<Point> =
            ts.t.iter()
                .map(|&t| {
                    let x = plan.eval(t0 + t).x;
                    Point::new(x[0], x[1])
                })
                .collect();
        let force: Vec<Point> =
            ts.t.iter()
                .map(|&t| {
                    let x = plan.eval(t0 + t).x;
                    Point::new(x[4], x[5])
                })
                .collect();
        return Some(ArmFrames::from_planar(
            &ts.t,
            &ts.q,
            &[p.l1, p.l2],
            Point::new(0.0, 0.0),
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
                let x = plan.eval(t0 + t).x;
                (
                    x.as_slice()[..n_e].to_vec(),
                    x.as_slice()[2 * n_e..3 * n_e].to_vec(),
                )
            })
            .collect();
    let at = |x: &[f64]| [0, 1, 2].map(|k| x.get(k).copied().unwrap_or(0.0));
    let plane = hrc_report::Plane::widest(&samples.iter().map(|(x, _)| at(x)).collect::<Vec<_>>());
    let hrc_report::PlaneAxes {
        horizontal: a,
        vertical: b,
    } = plane.axes();
    let s = &r.series;
    let mut data = model.create_data();
    let mut joints = Vec::with_capacity(s.len());
    for k in 0..s.len() {
        let q = s.row(&s.q, k);
        if hrc_robot::forward_kinematics(model, &mut data, q).is_err() {
            return None;
        }
        let mut chain = vec![Point::new(0.0, 0.0)];
        chain.extend(
            data.o_m_i
                .iter()
                .map(|m| Point::new(m.trans[a], m.trans[b])),
        );
        if let Ok(p) = hrc_robot::frame_position(model, &mut data, q, model.ee_frame()) {
            chain.push(Point::new(p[a], p[b]));
        }
        joints.push(chain);
    }
    Some(Ok(ArmFrames {
        t: ts.t.clone(),
        joints,
        desired_path: samples
            .iter()
            .map(|(x, _)| Point::new(x[a], x[b]))
            .collect(),
        tip_force: samples
            .iter()
            .map(|(_, f)| Point::new(f[a], f[b]))
            .collect(),
        plane,
    }))
}

/// The arm's motion for the report's 3-D viewer: at most `MAX_VIEWER_FRAMES` logged samples, each
/// with the base, every joint origin and the end-effector frame (origin and orientation) from
/// forward kinematics of the logged `q`, and the human force `f_h` the run applied there; the
/// planned path (2000 samples of `x_imp`) and its goal. Planar when every point has z = 0.
pub fn arm_trace(plan: &AnyPlan, model: &RobotModel, r: &SimResult) -> Result<ArmTrace, String> {
    let (s, n_e) = (&r.series, plan.task_dim());
    let hrc_planner::Horizon { t0, tf } = plan.horizon();
    let at = |x: &[f64]| [0, 1, 2].map(|k| if k < n_e { x[k] } else { 0.0 });
    let mut data = model.create_data();
    let mut frames = Vec::new();
    for k in hrc_report::frame_picks(s.len(), hrc_report::MAX_VIEWER_FRAMES) {
        let force = s.fh.get(k * n_e..(k + 1) * n_e).map_or([0.0; 3], at);
        frames.push(arm_frame(model, &mut data, s.row(&s.q, k), s.t[k], force)?);
    }
    let path: Vec<[f64; 3]> = (0..2000)
        .map(|i| at(plan.eval(t0 + (tf - t0) * i as f64 / 1999.0).x.as_slice()))
        .collect();
    let planar = frames
        .iter()
        .flat_map(|f| f.joints.iter())
        .chain(&path)
        .all(|p| p[2].abs() < 1e-9);
    Ok(ArmTrace {
        frames,
        path,
        goal: at(plan.eval(tf).x.as_slice()),
        planar,
    })
}

/// One viewer frame at time `t` \[s\]: the base, every joint origin and the end-effector frame
/// (origin and orientation) from forward kinematics of `q` \[rad\], and the human force `force`
/// \[N\] at the end effector.
pub(crate) fn arm_frame(
    model: &RobotModel,
    data: &mut hrc_robot::RobotData,
    q: &[f64],
    t: f64,
    force: [f64; 3],
) -> Result<ArmFrame, String> {
    let ee = hrc_robot::frame_placement(model, data, q, model.ee_frame())
        .map_err(|e| format!("forward kinematics at t = {t} s: {e}"))?;
    let mut joints = vec![[0.0; 3]];
    joints.extend(
        data.o_m_i
            .iter()
            .map(|m| [m.trans[0], m.trans[1], m.trans[2]]),
    );
    joints.push([ee.trans[0], ee.trans[1], ee.trans[2]]);
    Ok(ArmFrame {
        t,
        joints,
        ee_rotation: [0, 1, 2].map(|i| [0, 1, 2].map(|j| ee.rot[(i, j)])),
        force,
    })
}
