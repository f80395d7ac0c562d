//! `hrc.Robot`: a kinematic tree (`hrc_robot::RobotModel`: a serial arm, or a URDF tree with
//! branches) with its rigid-body algorithms, each on one state `(n,)` or on a batch `(N, n)`
//! evaluated in Rust with the GIL released (`robot_eval.rs`), optionally into the caller's `out=`.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Mutex;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use numpy::PyArrayDyn;

use hrc_robot::{LockedJoint, Planar2Params, Reduction, RobotData, RobotModel};

use crate::arrays::{batch_rows, f64_array, to_numpy};
use crate::arrays::{borrowed_batch, copy_matrix};
use crate::errors::{runtime_error, value_error};

/// A robot (a serial arm or a kinematic tree): kinematics and dynamics, SI units (rad, m, N·m, N,
/// kg).
///
/// Every method takes one state (arrays of shape `(n,)`) or a batch (shape `(N, n)`, all
/// arguments with the same `N`), and returns one result or a stacked `(N, …)` array. The hot calls
/// take `out=`: a writeable C-contiguous float64 array of the result's shape, written in place and
/// returned (no new array).
#[pyclass(module = "hrc", frozen)]
pub struct Robot {
    pub model: RobotModel,
    pub(crate) data: Mutex<RobotData>,
}

impl Robot {
    /// Wraps a model.
    pub fn new(model: RobotModel) -> Self {
        let data = Mutex::new(model.create_data());
        Robot { model, data }
    }
}

/// The model of `from_urdf`: XML text (starting with `<`) or a file path, kept whole unless
/// `ee_frame` or `locked_joints` asks for the control chain (`RobotModel::reduce`, as the CLI's
/// `--ee`/`--lock`).
fn load_urdf(
    source: &Bound<'_, PyAny>,
    ee_frame: Option<&str>,
    locked_joints: Option<BTreeMap<String, f64>>,
) -> PyResult<RobotModel> {
    let text: Option<String> = source.extract().ok();
    let m = match text.as_deref().map(str::trim_start) {
        Some(xml) if xml.starts_with('<') => {
            RobotModel::from_urdf_str(xml).map_err(|e| value_error("urdf", e))?
        }
        _ => {
            let path: PathBuf = source.extract().map_err(|_| {
                pyo3::exceptions::PyTypeError::new_err(format!(
                    "path_or_xml: expected a path or URDF XML text, got {}",
                    source.get_type()
                ))
            })?;
            let p = path.display().to_string();
            if !path.exists() {
                return Err(pyo3::exceptions::PyFileNotFoundError::new_err(format!(
                    "path_or_xml: {p}: no such file"
                )));
            }
            RobotModel::from_urdf_file(&path).map_err(|e| value_error(&p, e))?
        }
    };
    let locks: Option<Vec<LockedJoint>> = locked_joints.map(|locks| {
        locks
            .into_iter()
            .map(|(name, value)| LockedJoint { name, value })
            .collect()
    });
    if let Some(l) = locks.iter().flatten().find(|l| !l.value.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "locked_joints: {} = {}; expected a finite joint value",
            l.name, l.value
        )));
    }
    let reduction = Reduction {
        ee_frame: ee_frame.map(str::to_string),
        locked_joints: locks,
    };
    m.reduce(&reduction).map(|r| r.model).map_err(|e| {
        let arg = match e {
            hrc_robot::RobotError::UnknownFrame { .. } => "ee_frame",
            _ => "locked_joints",
        };
        value_error(arg, e)
    })
}

#[pymethods]
impl Robot {
    /// Franka Emika Panda (7 DOF, vendored URDF, gravity (0, 0, −9.81) m/s², end effector
    /// `panda_hand_tcp`).
    #[staticmethod]
    fn panda() -> PyResult<Self> {
        Ok(Robot::new(
            hrc_robot::sample_models::panda().map_err(|e| runtime_error("panda", e))?,
        ))
    }

    /// Universal Robots UR5 (6 DOF, vendored URDF, end effector `tool0`).
    #[staticmethod]
    fn ur5() -> PyResult<Self> {
        Ok(Robot::new(
            hrc_robot::sample_models::ur5().map_err(|e| runtime_error("ur5", e))?,
        ))
    }

    /// The paper's planar 2-link arm: masses m1, m2 (kg), lengths l1, l2 (m), joint-to-COM
    /// distances lc1, lc2 (m, default l/2), COM inertias i1, i2 (kg·m²), gravity along −y (m/s²).
    /// End effector frame `tip`.
    #[staticmethod]
    #[pyo3(signature = (m1=5.0, m2=5.0, l1=1.0, l2=1.0, lc1=None, lc2=None, i1=None, i2=None, gravity=9.81))]
    fn planar2(
        m1: f64,
        m2: f64,
        l1: f64,
        l2: f64,
        lc1: Option<f64>,
        lc2: Option<f64>,
        i1: Option<f64>,
        i2: Option<f64>,
        gravity: f64,
    ) -> PyResult<Self> {
        let d = Planar2Params::default();
        let p = Planar2Params {
            m1,
            m2,
            l1,
            l2,
            lc1: lc1.unwrap_or(l1 / 2.0),
            lc2: lc2.unwrap_or(l2 / 2.0),
            i1: i1.unwrap_or(d.i1),
            i2: i2.unwrap_or(d.i2),
            gravity,
        };
        Ok(Robot::new(
            hrc_robot::sample_models::planar2(p).map_err(|e| value_error("planar2", e))?,
        ))
    }

    /// Loads a robot from a URDF: `path_or_xml` is a file path, or the XML text itself when it is a
    /// str starting with `<`. By default the kinematic tree (branches, fixed, revolute, continuous
    /// and prismatic joints) is kept whole — the model of `hrc dynamics` and of C's `hrc_robot_new`.
    /// `ee_frame` (the end-effector frame; default: the leaf link with the most revolute joints on
    /// its path) or `locked_joints` (`{joint: value}`, rad or m) reduces the model to the control
    /// chain of the end effector, as the CLI's `--ee`/`--lock`: the listed joints are fixed at
    /// their values (Pinocchio's `buildReducedModel`) and every other moving joint off the
    /// root→`ee_frame` path at 0 (clamped into its limits); `{}` reduces with no explicit values.
    #[staticmethod]
    #[pyo3(signature = (path_or_xml, ee_frame=None, locked_joints=None))]
    fn from_urdf(
        path_or_xml: &Bound<'_, PyAny>,
        ee_frame: Option<&str>,
        locked_joints: Option<BTreeMap<String, f64>>,
    ) -> PyResult<Self> {
        Ok(Robot::new(load_urdf(path_or_xml, ee_frame, locked_joints)?))
    }

    /// Names of all frames (one per URDF link, plus the extra frames of the built-in models), in
    /// frame order; any of them can be passed as `frame=`.
    #[getter]
    fn frames(&self) -> Vec<String> {
        self.model.frames().iter().map(|f| f.name.clone()).collect()
    }

    /// Number of joints n.
    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }

    /// Model name.
    #[getter]
    fn name(&self) -> String {
        self.model.name().to_string()
    }

    /// Joint names, in joint order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joints().iter().map(|j| j.name.clone()).collect()
    }

    /// Lower joint position limits, shape (n,) (rad or m).
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let v = self.model.lower_limits();
        to_numpy(py, v.as_slice().to_vec(), &[v.len()])
    }

    /// Upper joint position limits, shape (n,) (rad or m).
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let v = self.model.upper_limits();
        to_numpy(py, v.as_slice().to_vec(), &[v.len()])
    }

    /// Name of the end-effector frame.
    #[getter]
    fn ee_frame(&self) -> PyResult<String> {
        Ok(self
            .model
            .frame(self.model.ee_frame())
            .map_err(|e| value_error("ee_frame", e))?
            .name
            .clone())
    }

    /// Inverse dynamics (RNEA): τ = M(q) q̈ + C(q, q̇) q̇ + G(q), N·m (or N). q (rad), dq (rad/s),
    /// ddq (rad/s²), each (n,) or (N, n); returns (n,) or (N, n) (into `out` when given).
    #[pyo3(signature = (q, dq, ddq, out=None))]
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        dq: &Bound<'py, PyAny>,
        ddq: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model.dof();
        if let Some(ro) = borrowed_batch([q, dq, ddq], n) {
            // as_slice() succeeded in borrowed_batch; the empty fallback is never taken.
            let [q, dq, ddq] = ro.each_ref().map(|a| a.as_slice().unwrap_or(&[]));
            let rows = q.len() / n.max(1);
            return self.rnea_rows(py, [("q", q), ("dq", dq), ("ddq", ddq)], rows, true, out);
        }
        let (q, dq, ddq) = (
            f64_array(q, "q")?,
            f64_array(dq, "dq")?,
            f64_array(ddq, "ddq")?,
        );
        if let Some(rows) = batch_rows(&[&q, &dq, &ddq], n)? {
            let args = [("q", &q.data[..]), ("dq", &dq.data), ("ddq", &ddq.data)];
            return self.rnea_rows(py, args, rows, false, out);
        }
        self.eval(
            py,
            "rnea",
            [&q, &dq, &ddq],
            &[n],
            out,
            |m, d, _, [q, dq, ddq], o| {
                o.copy_from_slice(hrc_robot::rnea(m, d, q, dq, ddq)?.as_slice());
                Ok(())
            },
        )
    }

    /// Joint-space mass matrix M(q) (CRBA), (n, n) or (N, n, n), kg·m² (or kg).
    #[pyo3(signature = (q, out=None))]
    fn crba<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model.dof();
        self.eval_q(py, "crba", q, &[n, n], out, |m, d, q, o| {
            copy_matrix(hrc_robot::crba(m, d, q)?, o);
            Ok(())
        })
    }

    /// The mass matrix M(q): `crba` under its other name.
    #[pyo3(signature = (q, out=None))]
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.crba(py, q, out)
    }

    /// Nonlinear effects h(q, q̇) = C(q, q̇) q̇ + G(q) (N·m or N; RNEA with q̈ = 0), (n,) or (N, n).
    #[pyo3(signature = (q, dq, out=None))]
    fn nonlinear_effects<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        dq: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (q, dq) = (f64_array(q, "q")?, f64_array(dq, "dq")?);
        let n = self.model.dof();
        let what = "nonlinear_effects";
        self.eval(py, what, [&q, &dq], &[n], out, |m, d, _, [q, dq], o| {
            o.copy_from_slice(hrc_robot::nonlinear_effects(m, d, q, dq)?.as_slice());
            Ok(())
        })
    }

    /// The acceleration drift J̇(q, q̇) q̇ of a frame (default: the end effector), shape (6,) or
    /// (N, 6), world axes: rows 0–2 the classical acceleration of the frame origin (m/s²), rows
    /// 3–5 the angular acceleration (rad/s²), with q̈ = 0 and no gravity, so that
    /// [p̈; ω̇] = J q̈ + J̇ q̇ with `jacobian`'s J.
    #[pyo3(signature = (q, dq, frame=None, out=None))]
    fn frame_jdot_qdot<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        dq: &Bound<'py, PyAny>,
        frame: Option<&str>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let fid = self.frame(frame)?;
        let (q, dq) = (f64_array(q, "q")?, f64_array(dq, "dq")?);
        let what = "frame_jdot_qdot";
        self.eval(
            py,
            what,
            [&q, &dq],
            &[6],
            out,
            move |m, d, _, [q, dq], o| {
                let a = hrc_robot::frame_jdot_qdot(m, d, q, dq, fid)?;
                o[..3].copy_from_slice(a.lin.as_slice());
                o[3..].copy_from_slice(a.ang.as_slice());
                Ok(())
            },
        )
    }

    /// Forward dynamics (ABA): q̈ = M⁻¹ (τ + J_eeᵀ f_ee − C q̇ − G), rad/s². tau (N·m) as q;
    /// `f_ee` (optional, N then N·m) is a world-axes force at the end-effector origin of length
    /// m ∈ 1..=6 (linear rows first), shape (m,) or (N, m).
    #[pyo3(signature = (q, dq, tau, f_ee=None, out=None))]
    fn aba<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        dq: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        f_ee: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (q, dq, tau) = (
            f64_array(q, "q")?,
            f64_array(dq, "dq")?,
            f64_array(tau, "tau")?,
        );
        let n = self.model.dof();
        let Some(f) = f_ee else {
            return self.eval(
                py,
                "aba",
                [&q, &dq, &tau],
                &[n],
                out,
                |m, d, _, [q, dq, tau], o| {
                    o.copy_from_slice(hrc_robot::aba(m, d, q, dq, tau)?.as_slice());
                    Ok(())
                },
            );
        };
        let f = f64_array(f, "f_ee")?;
        let w = f.width();
        let ok = (1..=6).contains(&w) && f.shape.len() <= 2 && f.rows() == q.rows();
        if !ok {
            return Err(PyValueError::new_err(format!(
                "f_ee: shape {:?}, expected (m,) or (N, m) with m in 1..=6 and the N of q (q has shape {:?})",
                f.shape, q.shape
            )));
        }
        let frame = self.model.ee_frame();
        self.eval(
            py,
            "aba",
            [&q, &dq, &tau],
            &[n],
            out,
            |m, d, k, [q, dq, tau], o| {
                let ddq =
                    hrc_robot::forward_dynamics_with_force(m, d, q, dq, tau, frame, f.row(k))?;
                o.copy_from_slice(ddq.as_slice());
                Ok(())
            },
        )
    }

    /// Generalized gravity G(q) (N·m or N), (n,) or (N, n).
    #[pyo3(signature = (q, out=None))]
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model.dof();
        self.eval_q(py, "gravity", q, &[n], out, |m, d, q, o| {
            o.copy_from_slice(hrc_robot::gravity(m, d, q)?.as_slice());
            Ok(())
        })
    }

    /// Coriolis/centrifugal matrix C(q, q̇) (n, n) (N·m·s/rad), with Ṁ − 2C skew-symmetric.
    #[pyo3(signature = (q, dq, out=None))]
    fn coriolis<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        dq: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (q, dq) = (f64_array(q, "q")?, f64_array(dq, "dq")?);
        let n = self.model.dof();
        self.eval(
            py,
            "coriolis",
            [&q, &dq],
            &[n, n],
            out,
            |m, d, _, [q, dq], o| {
                copy_matrix(hrc_robot::coriolis_matrix(m, d, q, dq)?, o);
                Ok(())
            },
        )
    }

    /// Frame Jacobian (6, n), world-aligned at the frame origin: rows 0–2 linear (m/s per rad/s),
    /// rows 3–5 angular. `frame` defaults to the end effector.
    #[pyo3(signature = (q, frame=None, out=None))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&str>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let fid = self.frame(frame)?;
        let n = self.model.dof();
        self.eval_q(py, "jacobian", q, &[6, n], out, move |m, d, q, o| {
            copy_matrix(hrc_robot::frame_jacobian(m, d, q, fid)?, o);
            Ok(())
        })
    }

    /// World placement of a frame as a homogeneous 4×4 matrix (rotation, translation in m).
    #[pyo3(signature = (q, frame=None, out=None))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&str>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let fid = self.frame(frame)?;
        self.eval_q(py, "fk", q, &[4, 4], out, move |m, d, q, o| {
            let p = hrc_robot::frame_placement(m, d, q, fid)?;
            o.fill(0.0);
            for i in 0..3 {
                for j in 0..3 {
                    o[i * 4 + j] = p.rot[(i, j)];
                }
                o[i * 4 + 3] = p.trans[i];
            }
            o[15] = 1.0;
            Ok(())
        })
    }

    /// Damped-least-squares IK of the end-effector position: q with fk(q)[:n_e, 3] = x, from q0.
    /// x (m) has n_e ∈ 1..=3 components; q0 (rad) shape (n,). Raises `hrc.HrcError` when it does not
    /// converge to `tolerance` (m) in `max_iterations`.
    #[pyo3(signature = (x, q0, tolerance=1e-10, max_iterations=200))]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        q0: &Bound<'py, PyAny>,
        tolerance: f64,
        max_iterations: usize,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model.dof();
        let x = crate::arrays::f64_array(x, "x")?;
        if x.shape.len() != 1 || !(1..=3).contains(&x.shape[0]) {
            return Err(PyValueError::new_err(format!(
                "x: shape {:?}, expected (n_e,) with n_e in 1..=3",
                x.shape
            )));
        }
        let q0 = crate::arrays::vector(q0, "q0", n)?;
        let settings = hrc_robot::IkSettings {
            tolerance,
            max_iterations,
            ..Default::default()
        };
        let mut data = self.data.lock().unwrap_or_else(|p| p.into_inner());
        let sol = hrc_robot::ik_position(
            &self.model,
            &mut data,
            self.model.ee_frame(),
            &x.data,
            &q0,
            &settings,
        )
        .map_err(|e| value_error("ik", e))?;
        let q = sol
            .ensure_converged(tolerance)
            .map_err(|e| runtime_error("ik", e))?;
        to_numpy(py, q.as_slice().to_vec(), &[n])
    }

    /// The kinematic tree as a dict, the same as `hrc robot info --format json`: name, dof,
    /// total_mass (kg), gravity (m/s²), joints (name, type, parent, axis, limits when finite,
    /// body_mass, frames, mimic), base_frames, ee_frame, ee_chain, mimic_joints.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let info = hrc_robot::robot_info(&self.model).map_err(|e| value_error("info", e))?;
        crate::plan::json_to_py(py, &info)
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(name={:?}, dof={})",
            self.model.name(),
            self.model.dof()
        )
    }
}
