//! `hrc.run`, `hrc.compare`, `hrc.sweep` and `hrc.Run`: the facade's entry points ([`hrc::run`],
//! [`hrc::compare`], [`hrc::sweep`], [`hrc::write_run`]) with the GIL released while they compute.

use std::path::PathBuf;

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use hrc::ControllerKind;

use crate::arrays::scalar_or;
use crate::errors::{facade_error, runtime_error};
use crate::plan::{columns_dict, json_to_py, Plan};
use crate::scenario::Scenario;

/// Parses a controller name as the scenario file and the CLI do (serde: `neuro_pid`, `fixed_pid`,
/// `pd_gravity`, `computed_torque` and their aliases).
pub fn controller_kind(name: &str) -> PyResult<ControllerKind> {
    serde_json::from_value(serde_json::Value::String(name.to_string())).map_err(|_| {
        let valid: Vec<&str> = ControllerKind::ALL.iter().map(|k| k.name()).collect();
        PyValueError::new_err(format!(
            "controller: unknown controller {name:?}; expected one of {}",
            valid.join(", ")
        ))
    })
}

/// A run of `hrc.run`: the plan, the closed loop's series and `summary.json`.
#[pyclass(module = "hrc", frozen)]
pub struct Run {
    report: hrc::RunReport,
    /// `plan`, made on first access and then the same object (its rows evaluated once).
    plan: std::sync::OnceLock<Option<Py<Plan>>>,
    tables: Tables,
}

/// The columns of `tracking`, `human_force`, `online` and `offline`, each made on its first access
/// and kept: `r.tracking["q1"][k]` in a loop costs a copy of the arrays, not the columns made anew
/// from the series at every access (6.5 ms for the paper run's `tracking`; `online` is the CSV's
/// text parsed back). Each access still returns new arrays.
#[derive(Default)]
struct Tables {
    tracking: std::sync::OnceLock<Vec<hrc::Column>>,
    human_force: std::sync::OnceLock<Vec<hrc::Column>>,
    online: std::sync::OnceLock<Vec<hrc::Column>>,
    offline: std::sync::OnceLock<Vec<hrc::Column>>,
}

/// The dict of the table kept in `cell`, made by `make` on first access.
fn table<'py>(
    py: Python<'py>,
    cell: &std::sync::OnceLock<Vec<hrc::Column>>,
    make: impl FnOnce() -> PyResult<Vec<hrc::Column>>,
) -> PyResult<Bound<'py, PyDict>> {
    if let Some(cols) = cell.get() {
        return columns_dict(py, cols);
    }
    let made = make()?;
    columns_dict(py, cell.get_or_init(|| made))
}

#[pymethods]
impl Run {
    /// `ok`, `plan_failed` or `diverged`.
    #[getter]
    fn status(&self) -> String {
        self.report.status().as_str().to_string()
    }
    /// The same dict as `summary.json` (non-finite numbers are None).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.report)
    }
    /// The sampled plan (None for an online run).
    /// The ISO/TS 15066 check of the run (`safety` of summary.json), or None without a
    /// `[safety]` section.
    #[getter]
    fn safety<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.report
            .summary
            .safety
            .as_ref()
            .map(|s| json_to_py(py, s))
            .transpose()
    }

    #[getter]
    fn plan(&self, py: Python<'_>) -> PyResult<Option<Py<Plan>>> {
        if let Some(p) = self.plan.get() {
            return Ok(p.as_ref().map(|p| p.clone_ref(py)));
        }
        let made = match self.report.plan.clone() {
            Some(report) => Some(Py::new(py, Plan::new(report))?),
            None => None,
        };
        let kept = self.plan.get_or_init(|| made);
        Ok(kept.as_ref().map(|p| p.clone_ref(py)))
    }
    /// The columns of `tracking.csv` as float64 arrays: `t` (s), per joint `q1…` (rad), `q_ref1…`
    /// (reference, rad), `dq1…` (rad/s), `dq_ref1…` (rad/s), `e1…` (rad), `ec1…` (rad/s), `tau1…`
    /// (N·m), `kR` (names and units: docs/NOTATION.md, "Column names").
    /// Empty when the loop did not run (offline mode only).
    #[getter]
    fn tracking<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        match &self.report.closed_loop {
            Some(c) => table(py, &self.tables.tracking, || {
                Ok(hrc::tracking_columns(&c.result))
            }),
            None => Ok(PyDict::new(py)),
        }
    }
    /// The columns of `human_force.csv`: `t` (s), `f_h1…` (N), `df_h1…` (N/s).
    #[getter]
    fn human_force<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        match &self.report.closed_loop {
            Some(c) => table(py, &self.tables.human_force, || {
                Ok(hrc::human_force_columns(&c.result))
            }),
            None => Ok(PyDict::new(py)),
        }
    }
    /// The columns of `online.csv` of an online run (`hrc.run(sc, online=True)`) as float64 arrays,
    /// named as the CSV header (`hrc_sim::online_header`: `t`, the measured, reference and goal
    /// task vectors, the force as applied and as measured, joint positions, joint reference, torques,
    /// planner input, `phase`, `feedback`, `limited` (0/1), joint velocities, ...; units s, m, m/s,
    /// N, rad, rad/s, N·m). Empty for an offline run.
    #[getter]
    fn online<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        match &self.report.online {
            Some(o) => table(py, &self.tables.online, || online_columns(&o.online)),
            None => Ok(PyDict::new(py)),
        }
    }
    /// The columns of `offline.csv`: the replay of the initial plan without re-planning (same
    /// columns as `online`). Empty for an offline run.
    #[getter]
    fn offline<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        match &self.report.online {
            Some(o) => table(py, &self.tables.offline, || online_columns(&o.offline)),
            None => Ok(PyDict::new(py)),
        }
    }
    /// A table as a pandas DataFrame (needs pandas): `table` is "tracking", "human_force",
    /// "online" or "offline"; by default `online` for an online run, else `tracking`.
    #[pyo3(signature = (table = None))]
    fn to_pandas<'py>(&self, py: Python<'py>, table: Option<&str>) -> PyResult<Bound<'py, PyAny>> {
        let default = if self.report.online.is_some() {
            "online"
        } else {
            "tracking"
        };
        let cols = match table.unwrap_or(default) {
            "tracking" => self.tracking(py)?,
            "human_force" => self.human_force(py)?,
            "online" => self.online(py)?,
            "offline" => self.offline(py)?,
            other => {
                return Err(PyValueError::new_err(format!(
                    "table: {other:?}; expected \"tracking\", \"human_force\", \"online\" or \"offline\""
                )))
            }
        };
        let pd = py.import("pandas")?;
        pd.call_method1("DataFrame", (cols,))
    }
    /// Writes what `hrc run` writes into `out_dir` (plan.csv, tracking.csv, human_force.csv,
    /// summary.json and, with `figures`, the figures, arm.gif and report.html). Returns the paths.
    #[pyo3(signature = (out_dir, figures = true))]
    fn write(&self, py: Python<'_>, out_dir: PathBuf, figures: bool) -> PyResult<Vec<PathBuf>> {
        let r = &self.report;
        py.detach(|| hrc::write_run(r, &out_dir, &hrc::WriteOptions { figures }))
            .map_err(|e| facade_error(py, "write", e))
    }
    fn __repr__(&self) -> String {
        format!(
            "Run(scenario={:?}, status={:?})",
            self.report.scenario_name,
            self.report.status().as_str()
        )
    }
}

/// The columns of an online run's CSV (`hrc_sim::write_online_csv_to`), parsed back: the names
/// are the library's header and every value round-trips exactly (Rust prints the shortest string
/// that parses to the same float), so the arrays equal the file's numbers bit for bit.
fn online_columns(r: &hrc_sim::OnlineResult) -> PyResult<Vec<hrc::Column>> {
    let mut text = Vec::new();
    hrc_sim::write_online_csv_to(&mut text, r).map_err(|e| runtime_error("online", e))?;
    let text = String::from_utf8(text).map_err(|e| runtime_error("online", e))?;
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default();
    let mut cols: Vec<hrc::Column> = header
        .split(',')
        .map(|name| hrc::Column {
            name: name.to_string(),
            values: Vec::with_capacity(r.series.len()),
        })
        .collect();
    for (k, line) in lines.enumerate() {
        for (c, field) in cols.iter_mut().zip(line.split(',')) {
            let v = field.parse::<f64>().map_err(|e| {
                runtime_error(
                    "online",
                    format!("row {k}, column {}: {field:?}: {e}", c.name),
                )
            })?;
            c.values.push(v);
        }
    }
    Ok(cols)
}

/// Runs a scenario (Algorithm 1: plan → reference → controller → plant) with the scenario's
/// controller or `controller`; `online=True` runs the online mode and its offline replay. `dt` (s)
/// is the plan's sample period. A failed plan or a diverged loop is a `Run` with that status.
#[pyfunction]
#[pyo3(signature = (sc, controller = None, online = false, dt = None))]
pub fn run(
    py: Python<'_>,
    sc: PyRef<'_, Scenario>,
    controller: Option<&Bound<'_, PyAny>>,
    online: bool,
    dt: Option<&Bound<'_, PyAny>>,
) -> PyResult<Run> {
    let controller = match controller {
        None => None,
        Some(c) => {
            let name: String = c.extract().map_err(|_| {
                PyTypeError::new_err("controller: expected a str such as \"neuro_pid\"")
            })?;
            Some(controller_kind(&name)?)
        }
    };
    let opts = hrc::RunOptions {
        controller,
        dt: scalar_or(dt, "dt", 1e-3)?,
        online,
    };
    let inner = sc.inner.clone();
    let report = py
        .detach(|| hrc::run(&inner, &opts))
        .map_err(|e| facade_error(py, "run", e))?;
    Ok(Run {
        report,
        plan: std::sync::OnceLock::new(),
        tables: Tables::default(),
    })
}

/// The four controllers on the scenario's plan: the rows of `compare.csv` as a list of dicts.
#[pyfunction]
pub fn compare<'py>(py: Python<'py>, sc: PyRef<'_, Scenario>) -> PyResult<Bound<'py, PyAny>> {
    let inner = sc.inner.clone();
    let report = py
        .detach(|| hrc::compare(&inner))
        .map_err(|e| facade_error(py, "compare", e))?;
    json_to_py(py, &report.rows)
}

/// Randomized online runs (`runs` in the whole sweep, run j drawn from (seed, j) only) of the share
/// `shard = (i, k)`, in parallel with the GIL released: the rows of `sweep.csv` as a list of dicts.
#[pyfunction]
#[pyo3(signature = (sc, runs, seed = 0, shard = (0, 1)))]
pub fn sweep<'py>(
    py: Python<'py>,
    sc: PyRef<'_, Scenario>,
    runs: usize,
    seed: u64,
    shard: (usize, usize),
) -> PyResult<Bound<'py, PyAny>> {
    let (index, count) = shard;
    if count == 0 || index >= count {
        return Err(PyValueError::new_err(format!(
            "shard: ({index}, {count}); expected (i, k) with 0 <= i < k"
        )));
    }
    if runs == 0 {
        return Err(PyValueError::new_err("runs: 0; expected at least 1"));
    }
    let opts = hrc::SweepOptions {
        runs,
        seed,
        shard: hrc::Shard { index, count },
    };
    let inner = sc.inner.clone();
    let report = py
        .detach(|| hrc::sweep(&inner, &opts))
        .map_err(|e| facade_error(py, "sweep", e))?;
    let rows = json_to_py(py, &report.rows)?;
    if !rows.is_instance_of::<PyList>() {
        return Err(runtime_error("sweep", "rows are not a list"));
    }
    Ok(rows)
}
