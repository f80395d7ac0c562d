//! The immutable [`RobotModel`]: a serial chain of 1-DOF joints, its bodies, frames and limits.

use std::collections::HashMap;
use std::path::Path;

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
        }
    }

    /// Joint transform `ᵖᵃʳᵉⁿᵗM_i(q)`, equal to [`Joint::transform`] to rounding.
    #[inline(always)]
    pub(crate) fn transform(&self, q: f64) -> Se3 {
        match self.kind {
            JointKind::Revolute => {
                let (s, c) = q.sin_cos();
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
    let (s, c) = q.sin_cos();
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

/// Immutable description of a serial robot with `n` 1-DOF joints (Pinocchio's `Model`).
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
    pub(crate) frames: Vec<Frame>,
    pub(crate) gravity: Vector3<f64>,
    pub(crate) ee_frame: FrameId,
    pub(crate) lower: DVector<f64>,
    pub(crate) upper: DVector<f64>,
    pub(crate) effort: DVector<f64>,
    pub(crate) velocity: DVector<f64>,
}

/// Default gravity for URDF robots: 9.81 m/s² along −z.
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

impl RobotModel {
    /// Builds a model from its parts (used by the URDF loader and the built-in models).
    ///
    /// `limits[i] = (lower, upper, effort, velocity)` for joint `i`, in rad or m, N·m or N, rad/s or m/s.
    pub fn from_parts(
        name: impl Into<String>,
        joints: Vec<Joint>,
        frames: Vec<Frame>,
        limits: Vec<(f64, f64, f64, f64)>,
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
        crate::error::check_finite("gravity", gravity.as_slice())?;
        Ok(Self {
            name: name.into(),
            lower: DVector::from_iterator(n, limits.iter().map(|l| l.0)),
            upper: DVector::from_iterator(n, limits.iter().map(|l| l.1)),
            effort: DVector::from_iterator(n, limits.iter().map(|l| l.2)),
            velocity: DVector::from_iterator(n, limits.iter().map(|l| l.3)),
            cache: joints.iter().map(JointCache::new).collect(),
            joints,
            frames,
            gravity,
            ee_frame,
        })
    }

    /// Loads a URDF file. Fixed joints are merged into the parent body; every link becomes a frame.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Self> {
        let p = path.as_ref();
        let text = std::fs::read_to_string(p).map_err(|e| RobotError::Urdf {
            path: p.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_urdf_str_named(&text, &p.display().to_string())
    }

    /// Loads a URDF from its XML text (error messages say `<string>` for the path).
    pub fn from_urdf_str(xml: &str) -> Result<Self> {
        Self::from_urdf_str_named(xml, "<string>")
    }

    fn from_urdf_str_named(xml: &str, path: &str) -> Result<Self> {
        let robot = urdf_rs::read_from_string(xml).map_err(|e| RobotError::Urdf {
            path: path.to_string(),
            message: e.to_string(),
        })?;
        build_from_urdf(&robot, path)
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
    /// The moving joints, base to tip.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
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
    /// Total mass of the moving bodies (kg).
    pub fn total_mass(&self) -> f64 {
        self.joints.iter().map(|j| j.inertia.mass).sum()
    }
}

fn urdf_inertia(l: &urdf_rs::Link) -> Inertia {
    let i = &l.inertial;
    let x = Se3::from_xyz_rpy(i.origin.xyz.0, i.origin.rpy.0);
    let t = &i.inertia;
    let ic = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    Inertia::new(i.mass.value, Vector3::zeros(), ic).transformed(&x)
}

fn build_from_urdf(robot: &urdf_rs::Robot, path: &str) -> Result<RobotModel> {
    let link_index: HashMap<&str, usize> = robot
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| (l.name.as_str(), i))
        .collect();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    let mut has_parent = vec![false; robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        let p = *link_index
            .get(j.parent.link.as_str())
            .ok_or_else(|| RobotError::Urdf {
                path: path.to_string(),
                message: format!(
                    "joint `{}` names unknown parent link `{}`",
                    j.name, j.parent.link
                ),
            })?;
        let c = *link_index
            .get(j.child.link.as_str())
            .ok_or_else(|| RobotError::Urdf {
                path: path.to_string(),
                message: format!(
                    "joint `{}` names unknown child link `{}`",
                    j.name, j.child.link
                ),
            })?;
        if has_parent[c] {
            return Err(RobotError::NotASerialChain {
                link: j.child.link.clone(),
                reason: "link has two parent joints".into(),
            });
        }
        has_parent[c] = true;
        children[p].push(ji);
    }
    let roots: Vec<usize> = (0..robot.links.len()).filter(|&i| !has_parent[i]).collect();
    if roots.len() != 1 {
        return Err(RobotError::NotASerialChain {
            link: robot.name.clone(),
            reason: format!("expected one root link, found {}", roots.len()),
        });
    }

    struct Builder<'a> {
        robot: &'a urdf_rs::Robot,
        link_index: &'a HashMap<&'a str, usize>,
        children: &'a [Vec<usize>],
        joints: Vec<Joint>,
        limits: Vec<(f64, f64, f64, f64)>,
        frames: Vec<Frame>,
        frame_link: Vec<usize>,
        leaf: Vec<bool>,
        has_moving_child: Vec<bool>,
    }
    impl Builder<'_> {
        fn visit(&mut self, link: usize, body: Option<usize>, placement: Se3) -> Result<()> {
            let l = &self.robot.links[link];
            self.frames.push(Frame {
                name: l.name.clone(),
                body,
                placement,
            });
            self.frame_link.push(link);
            self.leaf.push(self.children[link].is_empty());
            if let Some(b) = body {
                let inert = urdf_inertia(l).transformed(&placement);
                self.joints[b].inertia = self.joints[b].inertia.add(&inert);
            }
            for &ji in &self.children[link] {
                let j = &self.robot.joints[ji];
                let child = self.link_index[j.child.link.as_str()];
                let origin = placement.compose(&Se3::from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0));
                use urdf_rs::JointType as T;
                let kind = match j.joint_type {
                    T::Fixed => {
                        self.visit(child, body, origin)?;
                        continue;
                    }
                    T::Revolute | T::Continuous => JointKind::Revolute,
                    T::Prismatic => JointKind::Prismatic,
                    ref other => {
                        return Err(RobotError::UnsupportedJoint {
                            joint: j.name.clone(),
                            kind: format!("{other:?}").to_lowercase(),
                        })
                    }
                };
                let slot = body.map_or(0, |b| b + 1);
                if self.has_moving_child[slot] {
                    return Err(RobotError::NotASerialChain {
                        link: l.name.clone(),
                        reason: format!(
                            "a second moving joint `{}` branches off the same body",
                            j.name
                        ),
                    });
                }
                self.has_moving_child[slot] = true;
                let axis = Vector3::from(j.axis.xyz.0);
                let norm = axis.norm();
                if !(norm.is_finite() && norm > 1e-12) {
                    return Err(RobotError::InvalidParameter {
                        name: "joint axis norm",
                        value: norm,
                        reason: "the joint axis must be a non-zero finite vector",
                    });
                }
                let (lo, hi) = if j.joint_type == T::Continuous {
                    (f64::NEG_INFINITY, f64::INFINITY)
                } else {
                    (j.limit.lower, j.limit.upper)
                };
                let idx = self.joints.len();
                self.joints.push(Joint {
                    name: j.name.clone(),
                    kind,
                    axis: axis / norm,
                    placement: origin,
                    inertia: Inertia::zero(),
                });
                self.limits.push((lo, hi, j.limit.effort, j.limit.velocity));
                self.has_moving_child.push(false);
                self.visit(child, Some(idx), Se3::identity())?;
            }
            Ok(())
        }
    }
    let mut b = Builder {
        robot,
        link_index: &link_index,
        children: &children,
        joints: Vec::new(),
        limits: Vec::new(),
        frames: Vec::new(),
        frame_link: Vec::new(),
        leaf: Vec::new(),
        has_moving_child: vec![false],
    };
    b.visit(roots[0], None, Se3::identity())?;
    let n = b.joints.len();
    if n == 0 {
        return Err(RobotError::NotASerialChain {
            link: robot.name.clone(),
            reason: "the URDF has no moving joint".into(),
        });
    }
    // End effector: last-declared leaf link on the last body (else any frame of the last body).
    let last = Some(n - 1);
    let ee = (0..b.frames.len())
        .filter(|&f| b.frames[f].body == last && b.leaf[f])
        .max_by_key(|&f| b.frame_link[f])
        .or_else(|| {
            (0..b.frames.len())
                .rev()
                .find(|&f| b.frames[f].body == last)
        })
        .unwrap_or(b.frames.len() - 1);
    RobotModel::from_parts(
        robot.name.clone(),
        b.joints,
        b.frames,
        b.limits,
        Vector3::from(DEFAULT_GRAVITY),
        FrameId(ee),
    )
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
        };
        let c = JointCache::new(&j);
        let (a, b) = (j.transform(0.37), c.transform(0.37));
        assert!((a.rot - b.rot).amax() < 1e-15 && (a.trans - b.trans).amax() < 1e-15);
    }
}
