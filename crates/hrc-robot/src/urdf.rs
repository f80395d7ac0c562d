//! URDF loading: bounded input, a DTD-free pre-scan, physical validation and an iterative
//! (non-recursive) depth-first build of the kinematic tree.
//!
//! Rules (each failure is a [`RobotError`] naming the link or joint):
//! - the file is a regular file of at most [`MAX_URDF_BYTES`]; XML nesting is at most
//!   [`MAX_XML_DEPTH`]; a `<!DOCTYPE` or `<!ENTITY` declaration is refused before parsing (so an
//!   external entity reads no file and an entity-expansion bomb costs nothing);
//! - link and joint names are unique; every joint's parent and child links exist; each link has at
//!   most one parent joint and exactly one link has none (else a kinematic loop is reported);
//! - the physical checks of [`crate::validate`]; a `<limit>` attribute `effort` or `velocity` that
//!   is missing (or no `<limit>` at all) is "no limit", an explicit 0 is refused naming the joint
//!   unless [`crate::UrdfOptions::zero_limits`] says otherwise (`urdf_limits.rs`);
//! - at most [`MAX_URDF_DOF`] moving joints.
//!
//! Joint order is Pinocchio's: depth first from the root link, the children of a link visited in
//! the order of their joint names (urdfdom keeps joints in a name-sorted map). Fixed joints merge
//! the child link's inertia into the parent body and keep the link as a frame. `<mimic>` joints are
//! loaded as independent joints, as Pinocchio's `buildModelFromUrdf` does by default; their names are
//! listed by [`RobotModel::mimic_joints`] so tools can report that the coupling is not enforced.

use std::collections::HashMap;
use std::io::Read;
use std::path::Path;

use nalgebra::{Matrix3, Vector3};

use crate::error::{Result, RobotError};
use crate::model::{Frame, FrameId, Joint, JointKind, JointLimits, RobotModel, DEFAULT_GRAVITY};
use crate::spatial::{Inertia, Se3};
use crate::urdf_limits::{given_limits, GivenLimits};
use crate::validate;
use crate::UrdfOptions;

/// Largest URDF file accepted (64 MiB).
pub const MAX_URDF_BYTES: u64 = 64 << 20;
/// Deepest XML element nesting accepted (URDF needs 4).
pub const MAX_XML_DEPTH: usize = 64;
/// Most moving joints accepted (the dense `n × n` buffers of [`crate::RobotData`] grow as `n²`).
pub const MAX_URDF_DOF: usize = 1000;

fn urdf_err(path: &str, message: impl Into<String>) -> RobotError {
    RobotError::Urdf {
        path: path.to_string(),
        message: message.into(),
    }
}

impl RobotModel {
    /// Loads a URDF file (at most [`MAX_URDF_BYTES`], a regular file). Fixed joints are merged
    /// into the parent body; every link becomes a frame. Limits: [`crate::MAX_URDF_BYTES`], [`crate::MAX_XML_DEPTH`], [`crate::MAX_URDF_DOF`].
    /// A missing `effort` or `velocity` limit is "none"; an explicit 0 is refused naming the
    /// joint ([`crate::UrdfOptions`] changes that).
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Self> {
        Self::from_urdf_file_with(path, &UrdfOptions::default())
    }

    /// [`RobotModel::from_urdf_file`] with options (how explicit zero limits are read).
    pub fn from_urdf_file_with(path: impl AsRef<Path>, opts: &UrdfOptions) -> Result<Self> {
        load_file(path.as_ref(), opts)
    }

    /// Loads a URDF from its XML text (error messages say `<string>` for the path).
    pub fn from_urdf_str(xml: &str) -> Result<Self> {
        Self::from_urdf_str_with(xml, &UrdfOptions::default())
    }

    /// [`RobotModel::from_urdf_str`] with options (how explicit zero limits are read).
    pub fn from_urdf_str_with(xml: &str, opts: &UrdfOptions) -> Result<Self> {
        load_str(xml, "<string>", opts)
    }
}

/// Reads and loads a URDF file (regular file, size-capped).
pub(crate) fn load_file(p: &Path, opts: &UrdfOptions) -> Result<RobotModel> {
    let name = p.display().to_string();
    let meta = std::fs::metadata(p).map_err(|e| urdf_err(&name, e.to_string()))?;
    if !meta.is_file() {
        return Err(urdf_err(&name, "not a regular file"));
    }
    if meta.len() > MAX_URDF_BYTES {
        return Err(urdf_err(
            &name,
            format!(
                "file is {} bytes, more than the {MAX_URDF_BYTES}-byte limit",
                meta.len()
            ),
        ));
    }
    let mut text = String::new();
    std::fs::File::open(p)
        .and_then(|f| f.take(MAX_URDF_BYTES + 1).read_to_string(&mut text))
        .map_err(|e| urdf_err(&name, e.to_string()))?;
    if text.len() as u64 > MAX_URDF_BYTES {
        return Err(urdf_err(
            &name,
            "file grew past the size limit while reading",
        ));
    }
    load_str(&text, &name, opts)
}

/// Pre-scans, parses, validates and builds.
pub(crate) fn load_str(xml: &str, path: &str, opts: &UrdfOptions) -> Result<RobotModel> {
    if xml.len() as u64 > MAX_URDF_BYTES {
        return Err(urdf_err(path, "text is larger than the 64 MiB limit"));
    }
    prescan(xml).map_err(|m| urdf_err(path, m))?;
    let robot = urdf_rs::read_from_string(xml).map_err(|e| urdf_err(path, e.to_string()))?;
    let given = given_limits(xml).map_err(|m| urdf_err(path, m))?;
    build(
        &robot,
        path,
        &Limits {
            given: &given,
            opts,
        },
    )
}

/// Which `<limit>` attributes each joint gives, and how an explicit zero is read.
struct Limits<'a> {
    given: &'a HashMap<String, GivenLimits>,
    opts: &'a UrdfOptions,
}

/// Refuses DTDs (no entity of any kind is ever defined, so none is expanded or fetched) and
/// nesting deeper than [`MAX_XML_DEPTH`]. One linear pass, no allocation.
fn prescan(xml: &str) -> std::result::Result<(), String> {
    let b = xml.as_bytes();
    let find = |from: usize, pat: &[u8]| -> Option<usize> {
        b[from..]
            .windows(pat.len())
            .position(|w| w == pat)
            .map(|k| from + k)
    };
    let (mut i, mut depth) = (0usize, 0usize);
    while i < b.len() {
        if b[i] != b'<' {
            i += 1;
            continue;
        }
        let rest = &b[i..];
        if rest.starts_with(b"<!--") {
            i = find(i + 4, b"-->").ok_or("unterminated comment")? + 3;
        } else if rest.starts_with(b"<![CDATA[") {
            i = find(i + 9, b"]]>").ok_or("unterminated CDATA section")? + 3;
        } else if rest.starts_with(b"<?") {
            i = find(i + 2, b"?>").ok_or("unterminated processing instruction")? + 2;
        } else if rest.starts_with(b"<!") {
            return Err(
                "a <!DOCTYPE>/<!ENTITY> declaration is not allowed in a URDF (entities are refused, \
                 so no external file is read)"
                    .into(),
            );
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            i = find(i, b">").ok_or("unterminated end tag")? + 1;
        } else {
            // A start tag: find its end outside quotes.
            let mut k = i + 1;
            let mut quote = 0u8;
            while k < b.len() {
                let c = b[k];
                if quote != 0 {
                    if c == quote {
                        quote = 0;
                    }
                } else if c == b'"' || c == b'\'' {
                    quote = c;
                } else if c == b'>' {
                    break;
                }
                k += 1;
            }
            if k >= b.len() {
                return Err("unterminated start tag".into());
            }
            if b[k - 1] != b'/' {
                depth += 1;
                if depth > MAX_XML_DEPTH {
                    return Err(format!("XML nesting deeper than {MAX_XML_DEPTH} elements"));
                }
            }
            i = k + 1;
        }
    }
    Ok(())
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

/// One pending step of the depth-first walk: enter `link` through joint `via` (`None` for the
/// root), hanging from `body` at `placement` (the parent link's placement in that body).
struct Pending {
    link: usize,
    via: Option<usize>,
    body: Option<usize>,
    placement: Se3,
}

/// The link-level topology: children (joint indices, name-sorted) and the root link.
struct Topology {
    children: Vec<Vec<usize>>,
    root: usize,
}

fn topology(
    robot: &urdf_rs::Robot,
    link_index: &HashMap<&str, usize>,
    path: &str,
) -> Result<Topology> {
    let nl = robot.links.len();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); nl];
    let mut parent_joint: Vec<Option<usize>> = vec![None; nl];
    let mut seen_joints: HashMap<&str, usize> = HashMap::new();
    for (ji, j) in robot.joints.iter().enumerate() {
        if seen_joints.insert(j.name.as_str(), ji).is_some() {
            return Err(urdf_err(path, format!("duplicate joint name `{}`", j.name)));
        }
        let lookup = |role: &str, name: &str| {
            link_index.get(name).copied().ok_or_else(|| {
                urdf_err(
                    path,
                    format!("joint `{}` names unknown {role} link `{name}`", j.name),
                )
            })
        };
        let p = lookup("parent", &j.parent.link)?;
        let c = lookup("child", &j.child.link)?;
        if let Some(other) = parent_joint[c] {
            return Err(RobotError::NotASerialChain {
                link: j.child.link.clone(),
                reason: format!(
                    "kinematic loop: link has two parent joints, `{}` and `{}`",
                    robot.joints[other].name, j.name
                ),
            });
        }
        parent_joint[c] = Some(ji);
        children[p].push(ji);
    }
    for c in &mut children {
        c.sort_by(|&a, &b| robot.joints[a].name.cmp(&robot.joints[b].name));
    }
    let roots: Vec<usize> = (0..nl).filter(|&i| parent_joint[i].is_none()).collect();
    match roots.len() {
        1 => Ok(Topology {
            children,
            root: roots[0],
        }),
        0 => Err(RobotError::NotASerialChain {
            link: robot
                .links
                .first()
                .map_or(robot.name.clone(), |l| l.name.clone()),
            reason: "kinematic loop: every link has a parent joint, so there is no root".into(),
        }),
        _ => Err(RobotError::NotASerialChain {
            link: robot.links[roots[1]].name.clone(),
            reason: format!(
                "expected one root link, found {} (`{}` and `{}` have no parent joint)",
                roots.len(),
                robot.links[roots[0]].name,
                robot.links[roots[1]].name
            ),
        }),
    }
}

/// Builds the model from parsed URDF with an explicit stack (no recursion on the tree depth).
fn build(robot: &urdf_rs::Robot, path: &str, lim: &Limits<'_>) -> Result<RobotModel> {
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err(urdf_err(path, format!("duplicate link name `{}`", l.name)));
        }
        validate::link(l)?;
    }
    for j in &robot.joints {
        validate::joint(j)?;
    }
    let topo = topology(robot, &link_index, path)?;
    let mut joints: Vec<Joint> = Vec::new();
    let mut limits: Vec<JointLimits> = Vec::new();
    let mut frames: Vec<Frame> = Vec::new();
    let mut frame_link: Vec<usize> = Vec::new();
    let mut mimic: Vec<String> = Vec::new();
    let mut stack = vec![Pending {
        link: topo.root,
        via: None,
        body: None,
        placement: Se3::identity(),
    }];
    use urdf_rs::JointType as T;
    while let Some(step) = stack.pop() {
        let (body, placement) = match step.via.map(|ji| &robot.joints[ji]) {
            None => (step.body, step.placement),
            Some(j) => {
                let origin = step
                    .placement
                    .compose(&Se3::from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0));
                let kind = match j.joint_type {
                    T::Fixed => None,
                    T::Revolute | T::Continuous => Some(JointKind::Revolute),
                    T::Prismatic => Some(JointKind::Prismatic),
                    ref other => {
                        return Err(RobotError::UnsupportedJoint {
                            joint: j.name.clone(),
                            kind: format!("{other:?}").to_lowercase(),
                        })
                    }
                };
                match kind {
                    None => (step.body, origin),
                    Some(kind) => {
                        if joints.len() >= MAX_URDF_DOF {
                            return Err(RobotError::Urdf {
                                path: path.to_string(),
                                message: format!(
                                    "more than {MAX_URDF_DOF} moving joints (at joint `{}`)",
                                    j.name
                                ),
                            });
                        }
                        if j.mimic.is_some() {
                            mimic.push(j.name.clone());
                        }
                        let axis = Vector3::from(j.axis.xyz.0);
                        let given = lim.given.get(&j.name).copied().unwrap_or_default();
                        limits.push(validate::limits(j, given, lim.opts.zero_limits)?);
                        joints.push(Joint {
                            name: j.name.clone(),
                            kind,
                            axis: axis / axis.norm(),
                            placement: origin,
                            inertia: Inertia::zero(),
                            parent: step.body,
                        });
                        (Some(joints.len() - 1), Se3::identity())
                    }
                }
            }
        };
        let l = &robot.links[step.link];
        frames.push(Frame {
            name: l.name.clone(),
            body,
            placement,
        });
        frame_link.push(step.link);
        if let Some(b) = body {
            let inert = urdf_inertia(l).transformed(&placement);
            joints[b].inertia = joints[b].inertia.add(&inert);
        }
        for &ji in topo.children[step.link].iter().rev() {
            stack.push(Pending {
                link: link_index[robot.joints[ji].child.link.as_str()],
                via: Some(ji),
                body,
                placement,
            });
        }
    }
    if joints.is_empty() {
        return Err(RobotError::NotASerialChain {
            link: robot.name.clone(),
            reason: "the URDF has no moving joint".into(),
        });
    }
    let ee = default_ee(&joints, &frames, &frame_link, &topo.children);
    let model = RobotModel::from_parts(
        robot.name.clone(),
        joints,
        frames,
        limits,
        Vector3::from(DEFAULT_GRAVITY),
        FrameId(ee),
    )?
    .with_mimic(mimic);
    validate::bodies(&model)?;
    Ok(model)
}

/// Default end effector: among the leaf links (links with no child joint), the one whose support
/// path has the most revolute joints, then the fewest prismatic joints, then the last declared
/// (`panda_hand_tcp` on the Panda with fingers, `tool0` on a UR arm). A model whose leaves are all
/// on the base falls back to the last frame.
fn default_ee(
    joints: &[Joint],
    frames: &[Frame],
    frame_link: &[usize],
    children: &[Vec<usize>],
) -> usize {
    let score = |f: usize| {
        let (mut rev, mut pri) = (0usize, 0usize);
        let mut b = frames[f].body;
        while let Some(i) = b {
            match joints[i].kind {
                JointKind::Revolute => rev += 1,
                JointKind::Prismatic => pri += 1,
            }
            b = joints[i].parent;
        }
        (rev, usize::MAX - pri, frame_link[f])
    };
    (0..frames.len())
        .filter(|&f| children[frame_link[f]].is_empty() && frames[f].body.is_some())
        .max_by_key(|&f| score(f))
        .unwrap_or(frames.len() - 1)
}
