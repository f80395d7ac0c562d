//! `hrc.plan` and `hrc.Plan`: the iDRE plan of a scenario ([`hrc::plan`]), sampled every `dt`.

use nalgebra::SVector;
use numpy::PyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use hrc_planner::AnyPlan;

use crate::arrays::{column_block, scalar, scalar_or, to_numpy, vector};
use crate::errors::{facade_error, runtime_error};
use crate::scenario::Scenario;

/// A solved and sampled plan. Positions in world coordinates (m), velocities m/s, human force N,
/// input u in the model's units (N for the impedance input).
///
/// The sampled rows are evaluated once, on the first access to `x`, `v`, `f`, `u` or `columns()`,
/// and kept: `p.x[k]` in a loop costs a copy of the block, not a new evaluation of every sample
/// (0.67 ms for the paper's 10 001 samples).
#[pyclass(module = "hrc", frozen)]
pub struct Plan {
    report: hrc::PlanReport,
    rows: std::sync::OnceLock<Vec<f64>>,
}

/// `serde_json::Value` → Python object, through the json module (non-finite numbers are `None`).
pub fn json_to_py<'py>(py: Python<'py>, v: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v).map_err(|e| runtime_error("summary", e))?;
    py.import("json")?.call_method1("loads", (text,))
}

impl Plan {
    pub fn new(report: hrc::PlanReport) -> Plan {
        Plan {
            report,
            rows: std::sync::OnceLock::new(),
        }
    }
    /// The sampled rows `[x, ẋ, f_h, u]` (row-major, width 4 n_e), evaluated on first use.
    fn rows(&self) -> &[f64] {
        self.rows.get_or_init(|| self.report.rows())
    }
    fn block<'py>(&self, py: Python<'py>, b: usize) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.report.task_dim();
        let rows = self.report.samples();
        to_numpy(py, column_block(self.rows(), 4 * n, b * n, n), &[rows, n])
    }
}

#[pymethods]
impl Plan {
    /// Sample times t, shape (N,), s.
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        to_numpy(py, self.report.times(), &[self.report.samples()])
    }
    /// Impedance position x (world frame), shape (N, n_e), m.
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.block(py, 0)
    }
    /// Velocity ẋ, shape (N, n_e), m/s.
    #[getter]
    fn v<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.block(py, 1)
    }
    /// Human force f_h, shape (N, n_e), N.
    #[getter]
    fn f<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.block(py, 2)
    }
    /// Optimal input u*, shape (N, n_e).
    #[getter]
    fn u<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.block(py, 3)
    }
    /// Task-space dimension n_e.
    #[getter]
    fn n_e(&self) -> usize {
        self.report.task_dim()
    }
    /// Optimal cost E (dimensionless; None when not finite).
    #[getter]
    fn cost(&self) -> Option<f64> {
        Some(self.report.summary.cost).filter(|c| c.is_finite())
    }
    /// The planner's status word: `converged`, `max-steps-reached`, … (`ok` plans are `converged`).
    #[getter]
    fn status(&self) -> String {
        self.report.summary.status.clone()
    }
    /// The planner's counters (forward_steps, backward_steps, costate_steps, rejected_steps,
    /// rhs_evals, max_condition).
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.report.summary.stats)
    }
    /// The plan part of `summary.json` (as `hrc plan` writes it).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.report.summary)
    }
    /// In-process wall time of the solve and the sampling, s.
    #[getter]
    fn solve_time_s(&self) -> f64 {
        self.report.summary.solve_time_s
    }
    /// The interaction state X(t) = [x (world, m), ẋ (m/s), f_h (N)], shape (3 n_e,), at time t (s,
    /// clamped to the horizon).
    fn eval<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let t = scalar(t, "t")?;
        let x = self.report.plan.eval(t).x;
        to_numpy(py, x.as_slice().to_vec(), &[x.len()])
    }
    /// The optimal feedback law u(t, X) = −R⁻¹ Bᵀ P_b⁻¹ (X − V_b) of the backward sweep at time t (s)
    /// and state X (world positions, shape (3 n_e,)). Raises `hrc.HrcError` when the plan has no
    /// backward sweep or P_b(t) is too ill-conditioned (near tf).
    fn feedback<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let t = scalar(t, "t")?;
        let p = &self.report.plan;
        let n = p.task_dim();
        let mut xs = vector(x, "X", 3 * n)?;
        for (xi, o) in xs.iter_mut().zip(p.origin()) {
            *xi -= o;
        }
        let mut hint = 0;
        // The feedback law of the fixed-size plan, for N = 3 n_e states.
        macro_rules! law {
            ($plan:expr, $n:literal) => {
                $plan
                    .feedback(
                        t,
                        &SVector::<f64, $n>::from_column_slice(&xs),
                        &mut hint,
                        f64::INFINITY,
                    )
                    .map(|u| u.as_slice().to_vec())
            };
        }
        let u: Option<Vec<f64>> = match p {
            AnyPlan::OneAxis(p) => law!(p, 3),
            AnyPlan::Planar(p) => law!(p, 6),
            AnyPlan::Spatial(p) => law!(p, 9),
        };
        let u = u.ok_or_else(|| {
            runtime_error(
                "feedback",
                format!("no feedback law at t = {t} s (no backward sweep, or P_b singular near tf); use the plan's u"),
            )
        })?;
        to_numpy(py, u, &[n])
    }
    /// The columns of `plan.csv` (header `hrc::plan_header`: `t`, `x…`, `vx…`, `fx…`, `ux…`) as
    /// float64 arrays.
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let n = self.report.task_dim();
        let names = hrc::plan_header(n);
        let mut names = names.split(',');
        let mut cols = vec![hrc::Column {
            name: names.next().unwrap_or("t").to_string(),
            values: self.report.times(),
        }];
        let rows = self.rows();
        for (j, name) in names.enumerate() {
            cols.push(hrc::Column {
                name: name.to_string(),
                values: column_block(rows, 4 * n, j, 1),
            });
        }
        columns_dict(py, &cols)
    }
    /// `columns()` as a pandas DataFrame (needs pandas).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = py.import("pandas")?;
        pd.call_method1("DataFrame", (self.columns(py)?,))
    }
    fn __len__(&self) -> usize {
        self.report.samples()
    }
    fn __repr__(&self) -> String {
        format!(
            "Plan(status={:?}, n_e={}, samples={}, cost={})",
            self.report.summary.status,
            self.report.task_dim(),
            self.report.samples(),
            self.report.summary.cost
        )
    }
}

/// Plans a scenario (iDRE, paper Section III) and samples it every `dt` seconds from t0 to tf.
/// A plan that does not converge is returned with its `status`; bad input raises ValueError.
#[pyfunction]
#[pyo3(signature = (sc, dt = None))]
pub fn plan(
    py: Python<'_>,
    sc: PyRef<'_, Scenario>,
    dt: Option<&Bound<'_, PyAny>>,
) -> PyResult<Plan> {
    let dt = scalar_or(dt, "dt", 1e-3)?;
    let inner = sc.inner.clone();
    let report = py
        .detach(|| hrc::plan(&inner, &hrc::PlanOptions { dt }))
        .map_err(|e| facade_error(py, "plan", e))?;
    Ok(Plan::new(report))
}

/// A dict of named columns as numpy arrays.
pub fn columns_dict<'py>(py: Python<'py>, cols: &[hrc::Column]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for c in cols {
        d.set_item(&c.name, numpy::PyArray1::from_slice(py, &c.values))?;
    }
    Ok(d)
}

/// The memory budget of this process: `{"bytes": int, "winner": {...}, "limits": [{...}],
/// "describe": str}`, each limit `{"kind", "source", "limit_bytes", "budget_bytes"}` (the smallest
/// of the cgroup limit, `RLIMIT_AS`, `RLIMIT_DATA`, half the physical memory, or the
/// `HRC_MEMORY_BUDGET` override; `hrc::memory_budget`).
#[pyfunction]
pub fn memory_budget(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    let b =
        hrc::memory_budget().map_err(|e| crate::errors::facade_error(py, "memory_budget", e))?;
    let mut v = serde_json::to_value(&b).map_err(|e| runtime_error("memory_budget", e))?;
    v["describe"] = serde_json::Value::String(b.describe());
    json_to_py(py, &v)
}

/// The JSON Schema (draft 2020-12) of the scenario format as a dict, as `hrc schema` prints it
/// (`hrc::scenario_schema`; docs/SCENARIO.md "Every key").
#[pyfunction]
pub fn scenario_schema(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    json_to_py(py, &hrc::scenario_schema())
}

/// The 3-D hand-over scenario of `hrc init --robot ROBOT` for `robot` (a built-in name or a URDF
/// path, `hrc::robot_scenario`): `{"robot", "ee_frame", "joint_names", "locked_joints": [{"name",
/// "value"}], "poses": {"q0", "x0", "xf", "sigma_min_q0", "joint_scale"}, "toml"}`; `toml` is the
/// text `hrc init --robot` writes, byte for byte.
#[pyfunction]
pub fn robot_scenario<'py>(py: Python<'py>, robot: &str) -> PyResult<Bound<'py, PyAny>> {
    let s = py
        .detach(|| hrc::robot_scenario(robot))
        .map_err(|e| facade_error(py, "robot", e))?;
    json_to_py(py, &s)
}
