//! The immutable [`RobotModel`]: a kinematic tree of 1-DOF joints (Featherstone's parent-array
//! form), its bodies, frames and limits.

use nalgebra::{DVector, Matrix3, Vector3};

use crate::data::RobotData;
use crate::error::{Result, RobotError};
use crate::spatial::{skew, Inertia, Motion, Se3};

/// The kind of a moving (1-DOF) joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation by `q` (rad) about the unit axis `a`: motion subspace `S = (0, a)`.
    /// URDF `revolute` and `continuous` (the latter with infinite position limits).
    Revolute,
    /// Translation by `q` (m) along the unit axis `a`: motion subspace `S = (a, 0)`.
    Prismatic,
}

/// One moving joint `i` and the body it carries (body `i`, whose frame is the joint frame).
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// URDF joint name.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Unit axis `a` in the joint (= child body) frame.
    pub axis: Vector3<f64>,
    /// Placement of the joint frame in the parent body frame at `q = 0` (`ᵖᵃʳᵉⁿᵗM_joint`).
    pub placement: Se3,
    /// Spatial inertia of body `i` in its own frame, fixed-joint children already merged in.
    pub inertia: Inertia,
    /// The parent body (Pinocchio's `model.parents[i]`): `None` = the fixed base, `Some(p)` with
    /// `p < i` (joints are numbered depth first, so a parent always comes before its children).
    /// A serial chain has `parent = i − 1`.
    pub parent: Option<usize>,
}

impl Joint {
    /// Motion subspace `S_i` in the body frame (`[v; ω]`).
    #[inline]
    pub fn subspace(&self) -> Motion {
        match self.kind {
            JointKind::Revolute => Motion::new(Vector3::zeros(), self.axis),
            JointKind::Prismatic => Motion::new(self.axis, Vector3::zeros()),
        }
    }

    /// Joint transform `ᵖᵃʳᵉⁿᵗM_i(q) = placement · X_J(q)`.
    #[inline]
    pub fn transform(&self, q: f64) -> Se3 {
        match self.kind {
            JointKind::Revolute => {
                let r = rotation_about(&self.axis, q);
                Se3::new(self.placement.rot * r, self.placement.trans)
            }
            JointKind::Prismatic => Se3::new(
                self.placement.rot,
                self.placement.trans + self.placement.rot * (self.axis * q),
            ),
        }
    }
}

/// Precomputed per-joint constants of the hot kinematics and dynamics loops (built once in
/// [`RobotModel::from_parts`]).
///
/// A revolute joint's transform is `ᵖᵃʳᵉⁿᵗM_i(q) = (P R_a(q), p)` with Rodrigues'
/// `R_a(q) = 1 + sin q [a]× + (1 − cos q) [a]×²`, so `P R_a(q) = P + sin q · P[a]× + (1 − cos q) · P[a]×²`
/// costs 18 multiply-adds and one `sin_cos` once `P`, `P[a]×` and `P[a]×²` are stored.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct JointCache {
    pub kind: JointKind,
    pub axis: Vector3<f64>,
    /// `P`, `P [a]×`, `P [a]×²` (revolute) — or `P`, with `P a` in `trans_axis` (prismatic).
    pub rot0: Matrix3<f64>,
    pub rot1: Matrix3<f64>,
    pub rot2: Matrix3<f64>,
    pub trans: Vector3<f64>,
    pub trans_axis: Vector3<f64>,
    /// A revolute joint about exactly `+z` (every Panda joint): the transform needs only `P`'s
    /// first two columns and the motion subspace is `(0, e_z)`, so the hot loops skip the zero
    /// products (bit for bit the general formulas' numbers, see [`JointCache::transform`]).
    pub rev_z: bool,
}

impl JointCache {
    pub(crate) fn new(j: &Joint) -> Self {
        let ax = skew(&j.axis);
        let p = j.placement.rot;
        Self {
            kind: j.kind,
            axis: j.axis,
            rot0: p,
            rot1: p * ax,
            rot2: p * ax * ax,
            trans: j.placement.trans,
            trans_axis: p * j.axis,
            rev_z: j.kind == JointKind::Revolute && j.axis == Vector3::z(),
        }
    }

    /// Joint transform `ᵖᵃʳᵉⁿᵗM_i(q)`, equal to [`Joint::transform`] to rounding.
    #[inline(always)]
    pub(crate) fn transform(&self, q: f64) -> Se3 {
        self.transform_with(q, self.angle(q))
    }

    /// `(sin q, cos q)` for a revolute joint (hrc's own, `crate::trig`), what
    /// [`JointCache::transform_with`] needs (a prismatic joint needs none: `(0, 1)`).
    #[inline(always)]
    pub(crate) fn angle(&self, q: f64) -> (f64, f64) {
        match self.kind {
            JointKind::Revolute => crate::trig::sin_cos(q),
            JointKind::Prismatic => (0.0, 1.0),
        }
    }

    /// [`JointCache::transform`] with `(sin q, cos q)` = `sc` from [`JointCache::angle`].
    #[inline(always)]
    pub(crate) fn transform_with(&self, q: f64, sc: (f64, f64)) -> Se3 {
        let (s, c) = sc;
        match self.kind {
            JointKind::Revolute if self.rev_z => {
                // With a = e_z, `P[a]×` = [P₁, −P₀, 0] and `P[a]×²` = [−P₀, −P₁, 0] exactly (P's
                // columns), so `P + s P[a]× + t P[a]×²` is column by column the same sums as the
                // general branch, without the products by zero.
                let t = 1.0 - c;
                let p0 = self.rot0.column(0);
                let p1 = self.rot0.column(1);
                let c0 = (p0 + p1 * s) - p0 * t;
                let c1 = (p1 - p0 * s) - p1 * t;
                Se3::new(
                    Matrix3::from_columns(&[c0, c1, self.rot0.column(2).into_owned()]),
                    self.trans,
                )
            }
            JointKind::Revolute => {
                let t = 1.0 - c;
                Se3::new(self.rot0 + self.rot1 * s + self.rot2 * t, self.trans)
            }
            JointKind::Prismatic => Se3::new(self.rot0, self.trans + self.trans_axis * q),
        }
    }

    /// The subspace in world axes about the origin of the frame of `o = ᵒM_i` (the body's world
    /// placement, its translation taken relative to any fixed reference point): `ᵒS_i = ᵒX_i S_i`,
    /// i.e. `(p × R a, R a)` for a revolute joint and `(R a, 0)` for a prismatic one, without the
    /// zero products of the general [`Se3::act_motion`].
    #[inline(always)]
    pub(crate) fn world_subspace(&self, o: &Se3) -> Motion {
        if self.rev_z {
            let w = o.rot.column(2).into_owned();
            return Motion::new(o.trans.cross(&w), w);
        }
        let w = o.rot * self.axis;
        match self.kind {
            JointKind::Revolute => Motion::new(o.trans.cross(&w), w),
            JointKind::Prismatic => Motion::new(w, Vector3::zeros()),
        }
    }
}

/// Rodrigues' rotation about a unit axis.
#[inline]
fn rotation_about(a: &Vector3<f64>, q: f64) -> Matrix3<f64> {
    let (s, c) = crate::trig::sin_cos(q);
    let t = 1.0 - c;
    let (x, y, z) = (a.x, a.y, a.z);
    Matrix3::new(
        t * x * x + c,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        t * y * y + c,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        t * z * z + c,
    )
}

/// The limits of one moving joint (URDF `<limit>`), in the joint's units: rad, N·m and rad/s for a
/// revolute joint, m, N and m/s for a prismatic one. Checked by [`RobotModel::from_parts`]:
/// `lower ≤ upper` (both may be infinite: a continuous joint has `(−∞, +∞)`), `effort > 0`,
/// `velocity > 0` (`+∞` = no limit given), no NaN.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lower position limit `q_min`, rad or m.
    pub lower: f64,
    /// Upper position limit `q_max`, rad or m.
    pub upper: f64,
    /// Largest joint torque or force `|τ| ≤ τ_max`, N·m or N.
    pub effort: f64,
    /// Largest joint speed `|q̇| ≤ q̇_max`, rad/s or m/s.
    pub velocity: f64,
}

impl JointLimits {
    /// No limit at all: `(−∞, +∞)` position, infinite effort and velocity (the paper's planar arm).
    pub const UNLIMITED: Self = Self {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
        effort: f64::INFINITY,
        velocity: f64::INFINITY,
    };
}

/// A joint held at a fixed value (rad or m): [`RobotModel::lock_joints`] in `reduce`, and the
/// record of a reduced model's locks ([`RobotModel::locked_joints`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LockedJoint {
    /// Joint name.
    pub name: String,
    /// The value it is locked at (rad or m).
    pub value: f64,
}

/// Identifier of a frame of a [`RobotModel`] (index into [`RobotModel::frames`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct FrameId(pub usize);

/// A named frame rigidly attached to a body (one per URDF link, plus extra frames of built-in models).
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Frame name (URDF link name).
    pub name: String,
    /// The body it is attached to: `None` = the fixed base (world), `Some(i)` = body of joint `i`.
    pub body: Option<usize>,
    /// Placement in the body frame (`ᵇᵒᵈʸM_frame`).
    pub placement: Se3,
}

/// Immutable description of a robot: a kinematic tree of `n` 1-DOF joints (Pinocchio's `Model`).
///
/// Conventions: the world frame is the URDF root link frame; body `i` (0-based) is moved by joint
/// `i` and its frame is the joint frame; configuration `q ∈ ℝⁿ` (rad or m), velocity `q̇ ∈ ℝⁿ`.
/// Gravity `g` is an acceleration vector in world coordinates (default `(0, 0, −9.81)` m/s² for
/// URDF robots). All dynamics algorithms solve the paper's `robot_joint` equation
/// `M(q) q̈ + C(q, q̇) q̇ + G(q) = τ + Jᵀ f_h` with the work buffers of a [`RobotData`] from
/// [`RobotModel::create_data`].
#[derive(Debug, Clone, PartialEq)]
pub struct RobotModel {
    pub(crate) name: String,
    pub(crate) joints: Vec<Joint>,
    pub(crate) cache: Vec<JointCache>,
    /// `parents[i]` = parent body of body `i`, [`NO_PARENT`] for a child of the base.
    pub(crate) parents: Vec<usize>,
    /// `parents[i] == i − 1` for all `i` (dense `M`, `C`: no zero fill needed).
    pub(crate) chain: bool,
    pub(crate) frames: Vec<Frame>,
    pub(crate) gravity: Vector3<f64>,
    pub(crate) ee_frame: FrameId,
    pub(crate) lower: DVector<f64>,
    pub(crate) upper: DVector<f64>,
    pub(crate) effort: DVector<f64>,
    pub(crate) velocity: DVector<f64>,
    pub(crate) mimic: Vec<String>,
    pub(crate) locked: Vec<LockedJoint>,
}

/// Marks "the fixed base" in [`RobotModel`]'s parent array.
pub(crate) const NO_PARENT: usize = usize::MAX;

/// Default gravity for URDF robots: 9.81 m/s² along −z.
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

impl RobotModel {
    /// The same model with other joint limits (checked as by [`RobotModel::from_parts`]: one
    /// per joint, ordered bounds, positive effort and velocity limits).
    pub fn with_joint_limits(&self, limits: Vec<JointLimits>) -> Result<Self> {
        Self::from_parts(
            self.name(),
            self.joints.clone(),
            self.frames.clone(),
            limits,
            self.gravity,
            self.ee_frame,
        )
    }

    /// Builds a model from its parts (used by the URDF loader and the built-in models).
    ///
    /// `limits[i]` are the limits of joint `i` ([`JointLimits`]: rad or m, N·m or N, rad/s or m/s).
    pub fn from_parts(
        name: impl Into<String>,
        joints: Vec<Joint>,
        frames: Vec<Frame>,
        limits: Vec<JointLimits>,
        gravity: Vector3<f64>,
        ee_frame: FrameId,
    ) -> Result<Self> {
        let n = joints.len();
        if n == 0 {
            return Err(RobotError::NotASerialChain {
                link: name.into(),
                reason: "the model has no moving joint".into(),
            });
        }
        if limits.len() != n {
            return Err(RobotError::DimensionMismatch {
                what: "limits",
                expected: n,
                found: limits.len(),
            });
        }
        if ee_frame.0 >= frames.len() {
            return Err(RobotError::UnknownFrame {
                name: format!("#{}", ee_frame.0),
                count: frames.len(),
            });
        }
        for f in &frames {
            if let Some(b) = f.body {
                if b >= n {
                    return Err(RobotError::NotASerialChain {
                        link: f.name.clone(),
                        reason: format!("frame attached to body {b} but the model has {n} bodies"),
                    });
                }
            }
        }
        for (j, l) in joints.iter().zip(&limits) {
            let (lo, hi, effort, velocity) = (l.lower, l.upper, l.effort, l.velocity);
            // NaN is refused too (`partial_cmp` gives `None`).
            use std::cmp::Ordering::{Equal, Greater, Less};
            let positive = |x: f64| x.partial_cmp(&0.0) == Some(Greater);
            let reason = if !matches!(lo.partial_cmp(&hi), Some(Less | Equal)) {
                format!("lower limit {lo} must be <= upper limit {hi}")
            } else if !positive(effort) {
                format!("effort limit {effort} must be > 0")
            } else if !positive(velocity) {
                format!("velocity limit {velocity} must be > 0")
            } else {
                continue;
            };
            return Err(RobotError::InvalidJoint {
                joint: j.name.clone(),
                reason,
            });
        }
        for (i, j) in joints.iter().enumerate() {
            if let Some(p) = j.parent {
                if p >= i {
                    return Err(RobotError::NotASerialChain {
                        link: j.name.clone(),
                        reason: format!(
                            "parent body {p} must come before body {i} (depth-first numbering)"
                        ),
                    });
                }
            }
        }
        crate::error::check_finite("gravity", gravity.as_slice())?;
        Ok(Self {
            parents: joints
                .iter()
                .map(|j| j.parent.unwrap_or(NO_PARENT))
                .collect(),
            chain: joints
                .iter()
                .enumerate()
                .all(|(i, j)| j.parent == i.checked_sub(1)),
            name: name.into(),
            lower: DVector::from_iterator(n, limits.iter().map(|l| l.lower)),
            upper: DVector::from_iterator(n, limits.iter().map(|l| l.upper)),
            effort: DVector::from_iterator(n, limits.iter().map(|l| l.effort)),
            velocity: DVector::from_iterator(n, limits.iter().map(|l| l.velocity)),
            cache: joints.iter().map(JointCache::new).collect(),
            joints,
            frames,
            gravity,
            ee_frame,
            mimic: Vec::new(),
            locked: Vec::new(),
        })
    }

    /// A copy that lists `names` as `<mimic>` joints (loaded as independent joints).
    pub(crate) fn with_mimic(mut self, names: Vec<String>) -> Self {
        self.mimic = names;
        self
    }

    /// Joints that the URDF declares as `<mimic>` of another joint. They are independent joints
    /// here (Pinocchio's default); lock them (`locked_joints`) or control them as such.
    pub fn mimic_joints(&self) -> &[String] {
        &self.mimic
    }

    /// The joints of the source description that were locked to build this model (rad or m),
    /// by [`RobotModel::lock_joints`] or [`RobotModel::control_chain`]; empty for a full model.
    pub fn locked_joints(&self) -> &[LockedJoint] {
        &self.locked
    }

    /// A copy with another gravity vector `g` (m/s², world coordinates).
    pub fn with_gravity(mut self, g: Vector3<f64>) -> Result<Self> {
        crate::error::check_finite("gravity", g.as_slice())?;
        self.gravity = g;
        Ok(self)
    }

    /// A copy whose end-effector frame is `name`.
    pub fn with_ee_frame(mut self, name: &str) -> Result<Self> {
        self.ee_frame = self.frame_id(name)?;
        Ok(self)
    }

    /// Creates the work buffers for this model (the only allocation; algorithms then allocate nothing).
    pub fn create_data(&self) -> RobotData {
        RobotData::new(self.dof())
    }

    /// Robot name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Number of degrees of freedom `n` (= `nq` = `nv`).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }
    /// The moving joints in depth-first order (Pinocchio's joint order).
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    /// Joint names in the order of `q`.
    pub fn joint_names(&self) -> Vec<String> {
        self.joints.iter().map(|j| j.name.clone()).collect()
    }
    /// Index of the joint called `name` in `q`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }
    /// Parent body of body `i` (`None` = the base); Pinocchio's `model.parents`.
    pub fn parent(&self, i: usize) -> Option<usize> {
        self.joints.get(i).and_then(|j| j.parent)
    }
    /// `true` if every body's parent is the previous body (a serial chain).
    pub fn is_chain(&self) -> bool {
        self.chain
    }
    /// The joints that move `frame`, base first (its support path; empty for a base frame).
    pub fn support(&self, frame: FrameId) -> Result<Vec<usize>> {
        let mut path = Vec::new();
        let mut b = self.frame(frame)?.body;
        while let Some(i) = b {
            path.push(i);
            b = self.joints[i].parent;
        }
        path.reverse();
        Ok(path)
    }
    /// All frames.
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }
    /// Gravity acceleration `g` in world coordinates (m/s²).
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }
    /// The end-effector frame used by [`crate::dynamics_report`] (the tip for `planar2`; for URDFs
    /// the last-declared leaf link attached to the last moving body, e.g. `panda_hand_tcp`, `tool0`).
    pub fn ee_frame(&self) -> FrameId {
        self.ee_frame
    }
    /// Looks a frame up by name.
    pub fn frame_id(&self, name: &str) -> Result<FrameId> {
        self.frames
            .iter()
            .position(|f| f.name == name)
            .map(FrameId)
            .ok_or_else(|| RobotError::UnknownFrame {
                name: name.to_string(),
                count: self.frames.len(),
            })
    }
    /// The frame with id `id`, or `UnknownFrame`.
    pub fn frame(&self, id: FrameId) -> Result<&Frame> {
        self.frames
            .get(id.0)
            .ok_or_else(|| RobotError::UnknownFrame {
                name: format!("#{}", id.0),
                count: self.frames.len(),
            })
    }
    /// Lower position limits (rad or m; `−∞` for continuous joints).
    pub fn lower_limits(&self) -> &DVector<f64> {
        &self.lower
    }
    /// Upper position limits (rad or m; `+∞` for continuous joints).
    pub fn upper_limits(&self) -> &DVector<f64> {
        &self.upper
    }
    /// Effort limits (N·m or N).
    pub fn effort_limits(&self) -> &DVector<f64> {
        &self.effort
    }
    /// Velocity limits (rad/s or m/s).
    pub fn velocity_limits(&self) -> &DVector<f64> {
        &self.velocity
    }
    /// The limits of every joint, in joint order (what [`RobotModel::from_parts`] takes).
    pub fn joint_limits(&self) -> Vec<JointLimits> {
        (0..self.dof())
            .map(|i| JointLimits {
                lower: self.lower[i],
                upper: self.upper[i],
                effort: self.effort[i],
                velocity: self.velocity[i],
            })
            .collect()
    }
    /// Total mass of the moving bodies (kg).
    pub fn total_mass(&self) -> f64 {
        self.joints.iter().map(|j| j.inertia.mass).sum()
    }
}

#[cfg(test)]
mod cache_tests {
    use super::*;

    #[test]
    fn cached_joint_transform_equals_rodrigues() {
        for model in [
            crate::sample_models::panda().unwrap(),
            crate::sample_models::ur5().unwrap(),
        ] {
            for (j, c) in model.joints.iter().zip(&model.cache) {
                for q in [-2.9, -0.4, 0.0, 0.3, 1.7, 3.1] {
                    let (a, b) = (j.transform(q), c.transform(q));
                    assert!((a.rot - b.rot).amax() < 1e-15);
                    assert!((a.trans - b.trans).amax() < 1e-15);
                }
            }
        }
        // Prismatic joint along a skew axis.
        let axis = Vector3::new(1.0, 2.0, -2.0) / 3.0;
        let j = Joint {
            name: "p".into(),
            kind: JointKind::Prismatic,
            axis,
            placement: Se3::from_xyz_rpy([0.1, -0.2, 0.3], [0.4, -0.5, 0.6]),
            inertia: Inertia::zero(),
            parent: None,
        };
        let c = JointCache::new(&j);
        let (a, b) = (j.transform(0.37), c.transform(0.37));
        assert!((a.rot - b.rot).amax() < 1e-15 && (a.trans - b.trans).amax() < 1e-15);
    }

    #[test]
    fn joint_limits_round_trip_through_from_parts_and_bad_ones_name_the_joint() {
        let panda = crate::sample_models::panda().unwrap();
        let limits = panda.joint_limits();
        assert_eq!(limits.len(), 7);
        // panda_joint1 of the shipped URDF: ±2.8973 rad, 87 N·m, 2.175 rad/s.
        assert_eq!(
            limits[0],
            JointLimits {
                lower: -2.8973,
                upper: 2.8973,
                effort: 87.0,
                velocity: 2.175
            }
        );
        let rebuilt = panda.with_joint_limits(limits.clone()).unwrap();
        assert_eq!(rebuilt.joint_limits(), limits);
        for (bad, what) in [
            (
                JointLimits {
                    lower: 1.0,
                    upper: -1.0,
                    ..limits[3]
                },
                "lower limit 1",
            ),
            (
                JointLimits {
                    effort: 0.0,
                    ..limits[3]
                },
                "effort limit 0",
            ),
            (
                JointLimits {
                    velocity: f64::NAN,
                    ..limits[3]
                },
                "velocity limit NaN",
            ),
        ] {
            let mut l = limits.clone();
            l[3] = bad;
            let e = panda.with_joint_limits(l).unwrap_err().to_string();
            assert!(e.contains("panda_joint4") && e.contains(what), "{e}");
        }
    }
}
