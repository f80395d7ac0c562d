//! `hrc.Scenario`: a loaded and validated scenario (`hrc_scenario::Scenario`), to and from TOML
//! text and Python dicts.

use std::path::PathBuf;

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use crate::errors::{from_scenario, scenario_error, ErrorPlace};

/// A scenario: interaction model, task, planner, robot, controller and simulator settings.
///
/// Build one with `Scenario.paper()`, `Scenario.load(path)`, `Scenario.from_toml(text)` or
/// `Scenario.from_dict(d)`; every constructor validates and raises `hrc.ScenarioError`.
#[pyclass(module = "hrc", frozen)]
#[derive(Clone)]
pub struct Scenario {
    pub inner: hrc_scenario::Scenario,
}

/// TOML value → Python object.
fn toml_to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    use toml::Value as V;
    Ok(match v {
        V::String(s) => PyString::new(py, s).into_any(),
        V::Integer(i) => i.into_pyobject(py)?.into_any(),
        V::Float(f) => PyFloat::new(py, *f).into_any(),
        V::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        V::Datetime(d) => PyString::new(py, &d.to_string()).into_any(),
        V::Array(a) => {
            let items = a
                .iter()
                .map(|x| toml_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        V::Table(t) => table_to_py(py, t)?.into_any(),
    })
}

fn table_to_py<'py>(py: Python<'py>, t: &toml::Table) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, x) in t {
        d.set_item(k, toml_to_py(py, x)?)?;
    }
    Ok(d)
}

/// Python object → TOML value; `path` names the key in errors.
fn py_to_toml(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<toml::Value> {
    use toml::Value as V;
    if obj.is_instance_of::<PyBool>() {
        return Ok(V::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        let i: i64 = obj
            .extract()
            .map_err(|_| PyTypeError::new_err(format!("{path}: integer out of the i64 range")))?;
        return Ok(V::Integer(i));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(V::Float(obj.extract()?));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(V::String(obj.extract()?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        return Ok(V::Table(dict_to_table(d, path)?));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut a = Vec::new();
        for (i, x) in obj.try_iter()?.enumerate() {
            a.push(py_to_toml(&x?, &format!("{path}[{i}]"))?);
        }
        return Ok(V::Array(a));
    }
    // numpy scalars and arrays: through their Python value.
    if obj.hasattr("tolist")? {
        return py_to_toml(&obj.call_method0("tolist")?, path);
    }
    Err(PyTypeError::new_err(format!(
        "{path}: cannot be written to TOML: {} (expected bool, int, float, str, list or dict)",
        obj.get_type().name()?
    )))
}

fn dict_to_table(d: &Bound<'_, PyDict>, path: &str) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let key: String = k.extract().map_err(|_| {
            PyTypeError::new_err(format!("{path}: dict keys must be str, got {k:?}"))
        })?;
        let sub = if path.is_empty() {
            key.clone()
        } else {
            format!("{path}.{key}")
        };
        t.insert(key, py_to_toml(&v, &sub)?);
    }
    Ok(t)
}

#[pymethods]
impl Scenario {
    /// The paper's scenario (Section V): planar 2-link arm, 1-D impedance per axis, t ∈ [0, 10] s.
    #[staticmethod]
    fn paper() -> Self {
        Scenario {
            inner: hrc_scenario::Scenario::paper(),
        }
    }

    /// Reads and validates a scenario TOML file (`path`: str or os.PathLike).
    /// Raises `hrc.ScenarioError` (also for a missing or unreadable file, with `line` None).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let inner = hrc_scenario::Scenario::load(&path).map_err(|e| from_scenario(py, e))?;
        Ok(Scenario { inner })
    }

    /// Parses and validates scenario TOML text. `file` is the name used in error messages.
    #[staticmethod]
    #[pyo3(signature = (text, file = "<string>"))]
    fn from_toml(py: Python<'_>, text: &str, file: &str) -> PyResult<Self> {
        let inner =
            hrc_scenario::Scenario::from_toml_str(text, file).map_err(|e| from_scenario(py, e))?;
        Ok(Scenario { inner })
    }

    /// Builds a scenario from a dict shaped like the TOML file (as `to_dict()` returns).
    /// Values must be bool, int, float, str, list or dict (numpy scalars/arrays are converted).
    #[staticmethod]
    fn from_dict(py: Python<'_>, d: &Bound<'_, PyAny>) -> PyResult<Self> {
        let d = d.cast::<PyDict>().map_err(|_| {
            PyTypeError::new_err(format!(
                "d: expected a dict, got {}",
                d.get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_default()
            ))
        })?;
        let table = dict_to_table(d, "")?;
        let text = toml::to_string(&table).map_err(|e| {
            scenario_error(
                py,
                format!("<dict>: cannot be written as TOML: {e}"),
                ErrorPlace {
                    file: "<dict>".into(),
                    ..Default::default()
                },
            )
        })?;
        Self::from_toml(py, &text, "<dict>")
    }

    /// The scenario's TOML text (the source it was read from).
    fn to_toml(&self) -> String {
        self.inner.source().to_owned()
    }

    /// The scenario as nested dicts (TOML tables), lists, floats, ints, bools and strs.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t: toml::Table = toml::from_str(self.inner.source())
            .map_err(|e| crate::errors::value_error("to_dict", e))?;
        table_to_py(py, &t)
    }

    /// Scenario name (`name`; the CLI's default output folder is `out/<slug>/`).
    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_owned()
    }

    /// File name used in messages (`<paper>`, `<string>`, `<dict>` or the path).
    #[getter]
    fn file(&self) -> String {
        self.inner.file().to_owned()
    }

    /// Task-space dimension n_e (1, 2 or 3).
    #[getter]
    fn n_e(&self) -> usize {
        self.inner.boundary().x0.len() / 3
    }

    /// Start time t0 (s).
    #[getter]
    fn t0(&self) -> f64 {
        self.inner.boundary().t0
    }

    /// Final time tf (s).
    #[getter]
    fn tf(&self) -> f64 {
        self.inner.boundary().tf
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, file={:?}, n_e={}, t=[{}, {}] s)",
            self.inner.name(),
            self.inner.file(),
            self.n_e(),
            self.inner.boundary().t0,
            self.inner.boundary().tf
        )
    }
}
