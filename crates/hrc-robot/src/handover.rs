//! [`handover_poses`]: the start and goal of a 3-D hand-over for any arm, as `hrc init --robot`
//! writes them into a scenario (docs/ROBOTS.md, "A scenario for your robot"): a neutral,
//! well-conditioned start pose and a goal [`HANDOVER_REACH`] away that inverse kinematics reaches.

use nalgebra::{DVector, Matrix3};

use crate::algorithms::{crba, frame_jacobian, frame_position};
use crate::error::{Result, RobotError};
use crate::ik::{ik_position, IkSettings, IkStatus};
use crate::model::RobotModel;

/// Distance from the start to the goal of a hand-over (m).
pub const HANDOVER_REACH: f64 = 0.3;
/// Number of deterministic start candidates scored.
const CANDIDATES: usize = 400;
/// Lowest end-effector height above the base accepted for the start and the goal (m).
const MIN_HEIGHT: f64 = 0.1;

/// The start and goal of a hand-over for one robot model (its end effector, all its joints).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct HandoverPoses {
    /// The start pose, one value per joint (rad or m): the candidate near `q = 0` with the
    /// best-conditioned position Jacobian whose end effector is at least 0.1 m above the base.
    pub q0: Vec<f64>,
    /// The end-effector position at `q0` (m, world).
    pub x0: [f64; 3],
    /// The goal `x0 + HANDOVER_REACH · u` (m, world): of twelve directions `u`, the one whose IK
    /// from `q0` converges with the best-conditioned Jacobian, at least 0.1 m above the base.
    pub xf: [f64; 3],
    /// Smallest singular value of the 3×n position Jacobian at `q0` (m/rad).
    pub sigma_min_q0: f64,
    /// Per-joint gain scaling: `diag(M(q0))` normalised to 1 at the heaviest joint, at least 1e-4.
    pub joint_scale: Vec<f64>,
}

/// Smallest singular value of the 3×n position Jacobian of the end effector at `q` (m/rad).
pub fn position_sigma_min(model: &RobotModel, q: &[f64]) -> f64 {
    let mut d = model.create_data();
    let Ok(j) = frame_jacobian(model, &mut d, q, model.ee_frame()) else {
        return 0.0;
    };
    let jl = j.rows(0, 3);
    let a: Matrix3<f64> = Matrix3::from_fn(|r, c| jl.row(r).dot(&jl.row(c)));
    a.symmetric_eigenvalues().min().max(0.0).sqrt()
}

/// Centre and half-width of the search box of joint `i`: around 0 clamped into the limits, at
/// most ±1.2 rad (or ±half the range), kept 10 % inside the limits.
fn search_box(model: &RobotModel, i: usize) -> (f64, f64) {
    let (lo, hi) = (model.lower_limits()[i], model.upper_limits()[i]);
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.2);
    }
    let margin = 0.1 * (hi - lo);
    let (lo, hi) = (lo + margin, hi - margin);
    let c = 0.0_f64.clamp(lo, hi);
    (c, (c - lo).min(hi - c).max(0.25 * (hi - lo)).min(1.2))
}

/// The deterministic generator of the start candidates (a 64-bit LCG, uniform in [−1, 1)).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// The start: the best-conditioned of [`CANDIDATES`] candidates in growing boxes around `q = 0`.
fn start(model: &RobotModel) -> Vec<f64> {
    let n = model.dof();
    let mut rnd = Lcg(0x9e37_79b9_7f4a_7c15);
    let mut d = model.create_data();
    let mut best = (f64::NEG_INFINITY, vec![0.0; n]);
    for k in 0..CANDIDATES {
        let q: Vec<f64> = (0..n)
            .map(|i| {
                let (c, w) = search_box(model, i);
                let (lo, hi) = (model.lower_limits()[i], model.upper_limits()[i]);
                let x = c + w * rnd.next() * (k as f64 / CANDIDATES as f64).sqrt();
                x.clamp(lo.max(-1e9), hi.min(1e9))
            })
            .collect();
        let Ok(p) = frame_position(model, &mut d, &q, model.ee_frame()) else {
            continue;
        };
        if p.z < MIN_HEIGHT {
            continue;
        }
        let s = position_sigma_min(model, &q);
        if s > best.0 {
            best = (s, q);
        }
    }
    best.1
}

/// The goal: `x0 + HANDOVER_REACH · u` for the direction `u` whose IK solution from `q0`
/// converges and has the best-conditioned Jacobian (and stays above the base).
fn goal(model: &RobotModel, q0: &[f64], x0: &[f64; 3]) -> Result<[f64; 3]> {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let dirs = [
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [s, s, 0.0],
        [s, -s, 0.0],
        [-s, s, 0.0],
        [-s, -s, 0.0],
        [0.0, s, -s],
        [0.0, -s, -s],
        [0.0, 0.0, -1.0],
        [0.0, 0.0, 1.0],
    ];
    let mut d = model.create_data();
    let settings = IkSettings {
        max_iterations: 500,
        tolerance: 1e-8,
        ..IkSettings::default()
    };
    let mut best: Option<(f64, [f64; 3])> = None;
    for u in dirs {
        let xf = [
            x0[0] + HANDOVER_REACH * u[0],
            x0[1] + HANDOVER_REACH * u[1],
            x0[2] + HANDOVER_REACH * u[2],
        ];
        if xf[2] < MIN_HEIGHT {
            continue;
        }
        let Ok(sol) = ik_position(model, &mut d, model.ee_frame(), &xf, q0, &settings) else {
            continue;
        };
        if sol.status != IkStatus::Converged {
            continue;
        }
        let sm = position_sigma_min(model, sol.q.as_slice());
        if best.is_none_or(|b| sm > b.0) {
            best = Some((sm, xf));
        }
    }
    best.map(|b| b.1).ok_or(RobotError::NoHandoverGoal {
        reach: HANDOVER_REACH,
    })
}

/// The hand-over start and goal of `model` (its end effector; every joint of the model moves, so
/// pass the control chain of a tree). Deterministic: the same model gives the same poses.
/// Errors: [`RobotError::NoHandoverGoal`] when no direction is reachable.
pub fn handover_poses(model: &RobotModel) -> Result<HandoverPoses> {
    let n = model.dof();
    let q0 = start(model);
    let mut d = model.create_data();
    let p = frame_position(model, &mut d, &q0, model.ee_frame())?;
    let x0 = [p.x, p.y, p.z];
    let xf = goal(model, &q0, &x0)?;
    let m = crba(model, &mut d, &q0)?;
    let diag = DVector::from_iterator(n, (0..n).map(|i| m[(i, i)]));
    let top = diag.max();
    let joint_scale = diag.iter().map(|x| (x / top).max(1e-4)).collect();
    Ok(HandoverPoses {
        sigma_min_q0: position_sigma_min(model, &q0),
        q0,
        x0,
        xf,
        joint_scale,
    })
}
