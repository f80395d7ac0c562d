//! The check of a robot's motion, sample by sample: contact point, direction of motion, the
//! robot's effective mass in that direction from its dynamics, and every selected region's
//! margins. [`SafetyCheck::check_sample`] allocates nothing.

use hrc_robot::{InverseTaskInertia, RobotData, RobotModel};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{setting, Result, SafetyError};
use crate::limits::{half_robot_mass, region_margins, MassModel, RegionMargins};
use crate::regions::{BodyRegion, BodyRegions};
use crate::report::{SafetyAccumulator, SafetyReport};
use crate::sample::{DirectionKind, SampleMargins};

/// Below this contact speed (m/s) a sample has no direction of motion (default of
/// [`SafetySettings::zero_speed_mps`]).
pub const DEFAULT_ZERO_SPEED_MPS: f64 = 1e-4;

/// What the check needs besides the robot and the region table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SafetySettings {
    /// The body regions to check (names of the region table), at least one.
    pub regions: Vec<String>,
    /// The contact frame (a frame name of the robot); `None` = the robot's end-effector frame.
    pub contact_frame: Option<String>,
    /// Payload at the contact point `m_L` (kg), ≥ 0.
    pub payload_kg: f64,
    /// Which mass drives the transient margins of the report.
    pub mass_model: MassModel,
    /// `M` of `M/2 + m_L` (kg); `None` = the mass of the robot's moving bodies.
    pub robot_mass_kg: Option<f64>,
    /// Speeds below this (m/s, > 0) count as rest: the direction is the worst case (the largest
    /// effective mass) and the transferred energy is zero.
    pub zero_speed_mps: f64,
}

impl Default for SafetySettings {
    /// Every built-in region, the end-effector frame, no payload, the dynamics mass model.
    fn default() -> Self {
        Self {
            regions: BodyRegions::builtin().names(),
            contact_frame: None,
            payload_kg: 0.0,
            mass_model: MassModel::Dynamics,
            robot_mass_kg: None,
            zero_speed_mps: DEFAULT_ZERO_SPEED_MPS,
        }
    }
}

impl SafetySettings {
    /// Checks the numbers and the region list (names are checked against a table by
    /// [`SafetyCheck::new`]). Keys are named as in a scenario's `[safety]` section.
    pub fn validate(&self) -> Result<()> {
        if !(self.payload_kg.is_finite() && self.payload_kg >= 0.0) {
            return Err(setting(
                "safety.payload_kg",
                self.payload_kg,
                "a finite mass >= 0 kg",
            ));
        }
        if let Some(m) = self.robot_mass_kg {
            if !(m.is_finite() && m > 0.0) {
                return Err(setting("safety.robot_mass_kg", m, "a finite mass > 0 kg"));
            }
        }
        if !(self.zero_speed_mps.is_finite() && self.zero_speed_mps > 0.0) {
            return Err(setting(
                "safety.zero_speed_mps",
                self.zero_speed_mps,
                "a finite speed > 0 m/s (e.g. 1e-4)",
            ));
        }
        if self.regions.is_empty() {
            return Err(setting(
                "safety.regions",
                "[]",
                "at least one body region name",
            ));
        }
        for (i, r) in self.regions.iter().enumerate() {
            if self.regions[..i].contains(r) {
                return Err(setting(
                    "safety.regions",
                    format!("\"{r}\""),
                    "each region once",
                ));
            }
        }
        Ok(())
    }

    pub(crate) fn select(&self, table: &BodyRegions) -> Result<Vec<BodyRegion>> {
        self.validate()?;
        self.regions
            .iter()
            .map(|r| Ok(table.regions[table.index_of(r, "safety.regions")?].clone()))
            .collect()
    }
}

/// Joint-space samples of a trajectory (planned or simulated), row-major: sample `k` is
/// `q[k·n .. (k+1)·n]`, `dq` likewise, `force[3k .. 3k+3]` (world, N).
#[derive(Debug, Clone, Copy)]
pub struct JointSamples<'a> {
    /// Sample times (s).
    pub t: &'a [f64],
    /// Joint positions, `n` per sample.
    pub q: &'a [f64],
    /// Joint velocities, `n` per sample.
    pub dq: &'a [f64],
    /// Interaction force at the contact point, 3 per sample; `None` = no quasi-static check.
    pub force: Option<&'a [f64]>,
}

/// The check for one robot, contact frame, payload and set of regions, with its scratch.
#[derive(Debug, Clone)]
pub struct SafetyCheck {
    model: RobotModel,
    frame_name: String,
    regions: Vec<BodyRegion>,
    settings: SafetySettings,
    robot_mass_kg: f64,
    standard_mass_kg: f64,
    table_file: String,
    data: RobotData,
    /// `J M⁻¹ Jᵀ` of the contact frame's position rows, with its buffers.
    inv_lambda: InverseTaskInertia,
    out: Vec<RegionMargins>,
}

/// `J M⁻¹ Jᵀ` (3×3, 1/kg) and the contact point's position and velocity.
struct Kinematics {
    position: Vector3<f64>,
    velocity: Vector3<f64>,
    inv_lambda: Matrix3<f64>,
}

impl SafetyCheck {
    /// A check of `model`'s contact frame against the selected regions of `table`.
    pub fn new(model: &RobotModel, settings: &SafetySettings, table: &BodyRegions) -> Result<Self> {
        let regions = settings.select(table)?;
        let frame = match &settings.contact_frame {
            Some(name) => model.frame_id(name).map_err(|_| {
                let names: Vec<&str> = model.frames().iter().map(|f| f.name.as_str()).collect();
                setting(
                    "safety.contact_frame",
                    format!("\"{name}\""),
                    &format!(
                        "a frame of robot {}: one of {}",
                        model.name(),
                        names.join(", ")
                    ),
                )
            })?,
            None => model.ee_frame(),
        };
        let robot_mass_kg = settings.robot_mass_kg.unwrap_or_else(|| model.total_mass());
        if !(robot_mass_kg.is_finite() && robot_mass_kg > 0.0) {
            return Err(setting(
                "safety.robot_mass_kg",
                robot_mass_kg,
                "a robot with moving mass > 0 (or set safety.robot_mass_kg)",
            ));
        }
        let zero = RegionMargins {
            dynamics: None,
            standard: crate::limits::transient(&regions[0], 0.0, 0.0),
            quasi_static: None,
        };
        Ok(Self {
            model: model.clone(),
            frame_name: model.frame(frame)?.name.clone(),
            out: vec![zero; regions.len()],
            regions,
            settings: settings.clone(),
            robot_mass_kg,
            standard_mass_kg: half_robot_mass(robot_mass_kg, settings.payload_kg),
            table_file: table.file.clone(),
            data: model.create_data(),
            inv_lambda: InverseTaskInertia::new(model, frame, 3)?,
        })
    }

    /// The selected regions, in order.
    pub fn regions(&self) -> &[BodyRegion] {
        &self.regions
    }

    /// The name of the contact frame.
    pub fn contact_frame(&self) -> &str {
        &self.frame_name
    }

    /// The standard's `M/2 + m_L` (kg).
    pub fn standard_mass_kg(&self) -> f64 {
        self.standard_mass_kg
    }

    /// `M` of `M/2 + m_L` (kg).
    pub fn robot_mass_kg(&self) -> f64 {
        self.robot_mass_kg
    }

    /// The settings the check was built with.
    pub fn settings(&self) -> &SafetySettings {
        &self.settings
    }

    fn kinematics(&mut self, q: &[f64], dq: Option<&[f64]>) -> Result<Kinematics> {
        let n = self.model.dof();
        self.inv_lambda.update(&self.model, &mut self.data, q)?;
        let mut v = Vector3::zeros();
        if let Some(dq) = dq {
            check_vector("dq", dq, n)?;
            let j = &self.data.jacobian;
            for (i, w) in dq.iter().enumerate() {
                for r in 0..3 {
                    v[r] += j[(r, i)] * *w;
                }
            }
        }
        Ok(Kinematics {
            position: self.inv_lambda.position(),
            velocity: v,
            inv_lambda: self
                .inv_lambda
                .matrix()
                .fixed_view::<3, 3>(0, 0)
                .into_owned(),
        })
    }

    /// The inverse effective mass `uᵀ A (I + m_L A)⁻¹ u` (1/kg) with `A = J M⁻¹ Jᵀ`: the payload
    /// `m_L` as a point mass at the contact point (`Λ → Λ + m_L I`, exact). `u` is a unit vector.
    fn inverse_mass(&self, a: &Matrix3<f64>, u: &Vector3<f64>) -> f64 {
        let m_l = self.settings.payload_kg;
        if m_l == 0.0 {
            return (u.transpose() * a * u)[0].max(0.0);
        }
        let c = Matrix3::identity() + a * m_l;
        let w = c.cholesky().map_or(*u, |ch| ch.solve(u));
        (a * u).dot(&w).max(0.0)
    }

    /// The effective mass `m_R` (kg, with the payload) of the contact point in direction `u`
    /// (normalised here) at `q`; `None` where it is unbounded. `u` must be finite and non-zero.
    pub fn effective_mass_kg(&mut self, q: &[f64], u: &[f64; 3]) -> Result<Option<f64>> {
        let uv = Vector3::from(*u);
        let norm = uv.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(SafetyError::Sample {
                argument: "u".into(),
                index: 0,
                message: format!("expected a finite non-zero direction, found {u:?}"),
            });
        }
        let k = self.kinematics(q, None)?;
        Ok(mass_of(self.inverse_mass(&k.inv_lambda, &(uv / norm))))
    }

    /// Checks one sample: joint positions `q`, velocities `dq` and the interaction force at the
    /// contact point `f_contact` (world, N; `None` = no quasi-static check). Allocates nothing.
    pub fn check_sample(
        &mut self,
        q: &[f64],
        dq: &[f64],
        f_contact: Option<&[f64; 3]>,
    ) -> Result<SampleMargins<'_>> {
        let force_n = match f_contact {
            Some(f) if f.iter().all(|x| x.is_finite()) => Some(Vector3::from(*f).norm()),
            Some(f) => {
                return Err(SafetyError::Sample {
                    argument: "f_contact".into(),
                    index: 0,
                    message: format!("expected finite components (N), found {f:?}"),
                })
            }
            None => None,
        };
        let k = self.kinematics(q, Some(dq))?;
        let speed = k.velocity.norm();
        let (u, kind) = if speed >= self.settings.zero_speed_mps {
            (k.velocity / speed, DirectionKind::Velocity)
        } else {
            (worst_direction(&k.inv_lambda), DirectionKind::WorstCase)
        };
        let inv = self.inverse_mass(&k.inv_lambda, &u);
        let speed_used = if kind == DirectionKind::Velocity {
            speed
        } else {
            0.0
        };
        for (o, r) in self.out.iter_mut().zip(&self.regions) {
            *o = region_margins(r, Some(inv), self.standard_mass_kg, speed_used, force_n);
        }
        Ok(SampleMargins {
            position: k.position.into(),
            velocity: k.velocity.into(),
            speed_mps: speed,
            direction: u.into(),
            direction_kind: kind,
            effective_mass_kg: mass_of(inv),
            standard_mass_kg: self.standard_mass_kg,
            contact_force_n: force_n,
            regions: &self.out,
        })
    }

    /// Checks every sample of `traj` and summarises the worst margins per region.
    pub fn check_trajectory(&mut self, traj: &JointSamples<'_>) -> Result<SafetyReport> {
        let n = self.model.dof();
        let len = traj.t.len();
        check_rows("q", traj.q, n, len)?;
        check_rows("dq", traj.dq, n, len)?;
        if let Some(f) = traj.force {
            check_rows("force", f, 3, len)?;
        }
        let mut acc = SafetyAccumulator::new(self.report_header());
        for k in 0..len {
            let t = traj.t[k];
            if !t.is_finite() {
                return Err(SafetyError::Sample {
                    argument: "t".into(),
                    index: k,
                    message: format!("expected a finite time (s), found {t}"),
                });
            }
            let f = traj.force.map(|f| [f[3 * k], f[3 * k + 1], f[3 * k + 2]]);
            let q = &traj.q[k * n..(k + 1) * n];
            let dq = &traj.dq[k * n..(k + 1) * n];
            let s = self
                .check_sample(q, dq, f.as_ref())
                .map_err(|e| at_sample(e, k))?;
            acc.push(t, &s);
        }
        Ok(acc.finish())
    }

    /// An empty report of this check (the accumulator's start).
    pub fn report_header(&self) -> SafetyReport {
        SafetyReport::empty(
            Some(self.frame_name.clone()),
            self.settings.mass_model,
            self.settings.payload_kg,
            self.robot_mass_kg,
            &self.regions,
            &self.table_file,
        )
    }
}

/// `1/inv` where it is a mass below 1e9 kg, else `None` (unbounded).
pub(crate) fn mass_of(inv: f64) -> Option<f64> {
    (inv > 1e-9).then(|| 1.0 / inv)
}

/// The unit eigenvector of the smallest eigenvalue of `A = J M⁻¹ Jᵀ` (the direction of the
/// largest effective mass), with its largest component made positive (a fixed sign).
fn worst_direction(a: &Matrix3<f64>) -> Vector3<f64> {
    let e = SymmetricEigen::new(*a);
    let i = e.eigenvalues.imin();
    let mut u: Vector3<f64> = e.eigenvectors.column(i).into();
    let big = u.iamax();
    if u[big] < 0.0 {
        u = -u;
    }
    u
}

/// `v` has length `n` and finite entries.
fn check_vector(argument: &str, v: &[f64], n: usize) -> Result<()> {
    let bad = |message: String| SafetyError::Sample {
        argument: argument.into(),
        index: 0,
        message,
    };
    if v.len() != n {
        return Err(bad(format!("expected {n} values, found {}", v.len())));
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(bad(format!(
            "entry {i} is {}; expected a finite number",
            v[i]
        )));
    }
    Ok(())
}

pub(crate) fn check_rows(argument: &str, data: &[f64], per: usize, len: usize) -> Result<()> {
    if data.len() != per * len {
        return Err(SafetyError::Sample {
            argument: argument.into(),
            index: 0,
            message: format!(
                "expected {per} values per sample for {len} samples ({}), found {}",
                per * len,
                data.len()
            ),
        });
    }
    Ok(())
}

/// A sample-level error with the trajectory's sample index.
fn at_sample(e: SafetyError, k: usize) -> SafetyError {
    match e {
        SafetyError::Sample {
            argument, message, ..
        } => SafetyError::Sample {
            argument,
            index: k,
            message,
        },
        SafetyError::Robot(r) => SafetyError::Sample {
            argument: "sample".into(),
            index: k,
            message: r.to_string(),
        },
        other => other,
    }
}
