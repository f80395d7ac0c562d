//! The paper's planar 2-link arm: parameters, closed-form dynamics and analytic IK.
//!
//! The arm moves in the world x–y plane; both joints rotate about +z. `q1` is measured from the
//! +x axis, `q2` relative to link 1. Gravity is `g` along −y. With `c1 = cos q1`,
//! `c12 = cos(q1 + q2)` (and `s…` for sines), the tip is
//! `x = L1 c1 + L2 c12`, `y = L1 s1 + L2 s12`, and
//!
//! ```text
//! M11 = m1 lc1² + I1 + m2 (L1² + lc2² + 2 L1 lc2 c2) + I2
//! M12 = M21 = m2 (lc2² + L1 lc2 c2) + I2,   M22 = m2 lc2² + I2
//! h = −m2 L1 lc2 s2,   C = [[h q̇2, h (q̇1 + q̇2)], [−h q̇1, 0]]
//! G1 = (m1 lc1 + m2 L1) g c1 + m2 lc2 g c12,   G2 = m2 lc2 g c12
//! ```
//!
//! This `C` is the Christoffel one, so `Ṁ − 2C` is skew-symmetric.

use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};

use crate::error::{Result, RobotError};
use crate::model::{Frame, FrameId, Joint, JointKind, JointLimits, RobotModel};
use crate::spatial::{Inertia, Se3};

/// Parameters of the planar 2-link arm (paper §Simulation Study). Checked by [`Planar2Params::validate`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Planar2Params {
    /// Mass of link 1 `m1` (kg). Default 5.
    pub m1: f64,
    /// Mass of link 2 `m2` (kg). Default 5.
    pub m2: f64,
    /// Length of link 1 `L1` (m). Default 1.
    pub l1: f64,
    /// Length of link 2 `L2` (m). Default 1.
    pub l2: f64,
    /// Distance from joint 1 to the COM of link 1 `lc1` (m). Default `L1/2` = 0.5.
    pub lc1: f64,
    /// Distance from joint 2 to the COM of link 2 `lc2` (m). Default `L2/2` = 0.5.
    pub lc2: f64,
    /// Inertia of link 1 about its COM, about z, `I1` (kg·m²). Default `L/12` = 1/12 *as printed in
    /// the paper* (dimensionally odd; a uniform rod would have `m L²/12` = 5/12).
    pub i1: f64,
    /// Inertia of link 2 about its COM, about z, `I2` (kg·m²). Default 1/12 (see `i1`).
    pub i2: f64,
    /// Gravity magnitude `g` (m/s²) along −y. Default 9.81.
    pub gravity: f64,
}

impl Default for Planar2Params {
    fn default() -> Self {
        Self {
            m1: 5.0,
            m2: 5.0,
            l1: 1.0,
            l2: 1.0,
            lc1: 0.5,
            lc2: 0.5,
            i1: 1.0 / 12.0,
            i2: 1.0 / 12.0,
            gravity: 9.81,
        }
    }
}

impl Planar2Params {
    /// Checks every field; the error names the field and its value.
    pub fn validate(&self) -> Result<()> {
        let pos = [
            ("m1", self.m1),
            ("m2", self.m2),
            ("l1", self.l1),
            ("l2", self.l2),
        ];
        for (name, value) in pos {
            if !(value.is_finite() && value > 0.0) {
                return Err(RobotError::InvalidParameter {
                    name,
                    value,
                    reason: "must be finite and > 0",
                });
            }
        }
        let nonneg = [
            ("lc1", self.lc1),
            ("lc2", self.lc2),
            ("i1", self.i1),
            ("i2", self.i2),
        ];
        for (name, value) in nonneg {
            if !(value.is_finite() && value >= 0.0) {
                return Err(RobotError::InvalidParameter {
                    name,
                    value,
                    reason: "must be finite and >= 0",
                });
            }
        }
        if !self.gravity.is_finite() {
            return Err(RobotError::InvalidParameter {
                name: "gravity",
                value: self.gravity,
                reason: "must be finite",
            });
        }
        Ok(())
    }

    /// Reach annulus `|L1 − L2| ≤ ‖x‖ ≤ L1 + L2` (m).
    pub fn reach(&self) -> Reach {
        Reach {
            min: (self.l1 - self.l2).abs(),
            max: self.l1 + self.l2,
        }
    }
}

/// The annulus of tip distances from the base that a planar 2-link arm reaches (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reach {
    /// Smallest reachable distance `|L1 − L2|` (m).
    pub min: f64,
    /// Largest reachable distance `L1 + L2` (m).
    pub max: f64,
}

/// Elbow branch of the analytic IK.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[derive(schemars::JsonSchema)]
pub enum ElbowBranch {
    /// `q2 ≤ 0`: the elbow lies to the left of the base→target ray (above it for targets on +x).
    #[default]
    Up,
    /// `q2 ≥ 0`: the elbow lies to the right of the base→target ray (below it for targets on +x).
    Down,
}

/// Builds the planar arm as a general [`RobotModel`] (frames `base`, `link1`, `link2`, `tip`;
/// joints `joint1`, `joint2` about +z; link `i` lies along its body x axis; infinite limits).
pub fn planar2_model(p: &Planar2Params) -> Result<RobotModel> {
    p.validate()?;
    let z = Vector3::z();
    let body = |m: f64, lc: f64, i: f64| {
        Inertia::new(
            m,
            Vector3::new(lc, 0.0, 0.0),
            Matrix3::from_diagonal(&Vector3::new(0.0, i, i)),
        )
    };
    let joints = vec![
        Joint {
            name: "joint1".into(),
            kind: JointKind::Revolute,
            axis: z,
            placement: Se3::identity(),
            inertia: body(p.m1, p.lc1, p.i1),
            parent: None,
        },
        Joint {
            name: "joint2".into(),
            kind: JointKind::Revolute,
            axis: z,
            placement: Se3::new(Matrix3::identity(), Vector3::new(p.l1, 0.0, 0.0)),
            inertia: body(p.m2, p.lc2, p.i2),
            parent: Some(0),
        },
    ];
    let frames = vec![
        Frame {
            name: "base".into(),
            body: None,
            placement: Se3::identity(),
        },
        Frame {
            name: "link1".into(),
            body: Some(0),
            placement: Se3::identity(),
        },
        Frame {
            name: "link2".into(),
            body: Some(1),
            placement: Se3::identity(),
        },
        Frame {
            name: "tip".into(),
            body: Some(1),
            placement: Se3::new(Matrix3::identity(), Vector3::new(p.l2, 0.0, 0.0)),
        },
    ];
    RobotModel::from_parts(
        "planar2",
        joints,
        frames,
        vec![JointLimits::UNLIMITED; 2],
        Vector3::new(0.0, -p.gravity, 0.0),
        FrameId(3),
    )
}

/// Closed-form kinematics and dynamics of the planar 2-link arm (fixed-size, allocation-free).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Planar2 {
    /// The (validated) parameters.
    pub params: Planar2Params,
}

/// `(sin q₁, cos q₁)` and `(sin(q₁ + q₂), cos(q₁ + q₂))`, the two in one pass of the kernel
/// (`crate::trig`: two lanes, one SSE2 register).
#[inline(always)]
fn angles(q: &Vector2<f64>) -> [(f64, f64); 2] {
    let (mut s, mut c) = ([0.0; 2], [0.0; 2]);
    crate::trig::sin_cos_lanes(&[q[0], q[0] + q[1]], &mut s, &mut c);
    [(s[0], c[0]), (s[1], c[1])]
}

impl Planar2 {
    /// Validates `params`.
    pub fn new(params: Planar2Params) -> Result<Self> {
        params.validate()?;
        Ok(Self { params })
    }

    /// Mass matrix `M(q)` (kg·m²), see the module doc.
    #[inline]
    pub fn mass_matrix(&self, q: &Vector2<f64>) -> Matrix2<f64> {
        let p = &self.params;
        let c2 = crate::trig::sin_cos(q[1]).1;
        let m22 = p.m2 * p.lc2 * p.lc2 + p.i2;
        let m12 = p.m2 * (p.lc2 * p.lc2 + p.l1 * p.lc2 * c2) + p.i2;
        let m11 = p.m1 * p.lc1 * p.lc1
            + p.i1
            + p.m2 * (p.l1 * p.l1 + p.lc2 * p.lc2 + 2.0 * p.l1 * p.lc2 * c2)
            + p.i2;
        Matrix2::new(m11, m12, m12, m22)
    }

    /// Christoffel Coriolis matrix `C(q, q̇)` (kg·m²/s), see the module doc.
    #[inline]
    pub fn coriolis(&self, q: &Vector2<f64>, dq: &Vector2<f64>) -> Matrix2<f64> {
        let p = &self.params;
        let h = -p.m2 * p.l1 * p.lc2 * crate::trig::sin_cos(q[1]).0;
        Matrix2::new(h * dq[1], h * (dq[0] + dq[1]), -h * dq[0], 0.0)
    }

    /// Gravity torques `G(q)` (N·m), see the module doc.
    #[inline]
    pub fn gravity(&self, q: &Vector2<f64>) -> Vector2<f64> {
        let p = &self.params;
        let [(_, c1), (_, c12)] = angles(q);
        let g2 = p.m2 * p.lc2 * p.gravity * c12;
        Vector2::new((p.m1 * p.lc1 + p.m2 * p.l1) * p.gravity * c1 + g2, g2)
    }

    /// Tip position `x(q) = (L1 c1 + L2 c12, L1 s1 + L2 s12)` (m).
    #[inline]
    pub fn forward_kinematics(&self, q: &Vector2<f64>) -> Vector2<f64> {
        let p = &self.params;
        let [(s1, c1), (s12, c12)] = angles(q);
        Vector2::new(p.l1 * c1 + p.l2 * c12, p.l1 * s1 + p.l2 * s12)
    }

    /// Tip Jacobian `J = ∂x/∂q = [[−L1 s1 − L2 s12, −L2 s12], [L1 c1 + L2 c12, L2 c12]]` (m/rad).
    #[inline]
    pub fn jacobian(&self, q: &Vector2<f64>) -> Matrix2<f64> {
        let p = &self.params;
        let [(s1, c1), (s12, c12)] = angles(q);
        Matrix2::new(
            -p.l1 * s1 - p.l2 * s12,
            -p.l2 * s12,
            p.l1 * c1 + p.l2 * c12,
            p.l2 * c12,
        )
    }

    /// Acceleration drift `J̇ q̇` (m/s²):
    /// `(−L1 c1 q̇1² − L2 c12 (q̇1+q̇2)², −L1 s1 q̇1² − L2 s12 (q̇1+q̇2)²)`.
    #[inline]
    pub fn jdot_qdot(&self, q: &Vector2<f64>, dq: &Vector2<f64>) -> Vector2<f64> {
        let p = &self.params;
        let [(s1, c1), (s12, c12)] = angles(q);
        let w1 = dq[0] * dq[0];
        let w12 = (dq[0] + dq[1]) * (dq[0] + dq[1]);
        Vector2::new(
            -p.l1 * c1 * w1 - p.l2 * c12 * w12,
            -p.l1 * s1 * w1 - p.l2 * s12 * w12,
        )
    }

    /// Analytic IK of the tip: `c2 = (x² + y² − L1² − L2²) / (2 L1 L2)`, `q2 = ∓acos c2` (Up: −),
    /// `q1 = atan2(y, x) − atan2(L2 s2, L1 + L2 c2)`. Targets outside `|L1 − L2| ≤ ‖x‖ ≤ L1 + L2`
    /// (with 1e-12 m slack) give [`RobotError::Unreachable`]; never NaN.
    pub fn inverse_kinematics(
        &self,
        target: &Vector2<f64>,
        branch: ElbowBranch,
    ) -> Result<Vector2<f64>> {
        crate::error::check_finite("target", target.as_slice())?;
        let p = &self.params;
        let r = target.norm();
        let Reach {
            min: rmin,
            max: rmax,
        } = p.reach();
        let slack = 1e-12;
        if r > rmax + slack || r < rmin - slack {
            return Err(RobotError::Unreachable {
                target: target.as_slice().to_vec(),
                distance: r,
                min_reach: rmin,
                max_reach: rmax,
            });
        }
        let c2 = ((r * r - p.l1 * p.l1 - p.l2 * p.l2) / (2.0 * p.l1 * p.l2)).clamp(-1.0, 1.0);
        let mut q2 = c2.acos();
        if branch == ElbowBranch::Up {
            q2 = -q2;
        }
        let (sin_q2, cos_q2) = crate::trig::sin_cos(q2);
        let q1 = target[1].atan2(target[0]) - (p.l2 * sin_q2).atan2(p.l1 + p.l2 * cos_q2);
        Ok(Vector2::new(q1, q2))
    }

    /// Analytic IK along a path of targets on one branch, unwrapped by multiples of 2π so that the
    /// joint trajectory is continuous (each solution is the 2π-equivalent nearest the previous one).
    pub fn ik_path(
        &self,
        targets: &[Vector2<f64>],
        branch: ElbowBranch,
    ) -> Result<Vec<Vector2<f64>>> {
        let mut out: Vec<Vector2<f64>> = Vec::with_capacity(targets.len());
        for t in targets {
            let mut q = self.inverse_kinematics(t, branch)?;
            if let Some(prev) = out.last() {
                for k in 0..2 {
                    let two_pi = std::f64::consts::TAU;
                    q[k] += ((prev[k] - q[k]) / two_pi).round() * two_pi;
                }
            }
            out.push(q);
        }
        Ok(out)
    }
}
