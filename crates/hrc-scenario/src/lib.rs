//! # hrc-scenario
//!
//! Scenario files in TOML: the one place in the framework that reads them. A scenario gives the task
//! (horizon, start and goal states, free terminal components), the robot impedance, the human model, the
//! cost weights and optional planner settings; it becomes a validated [`InteractionModel`], a
//! [`Boundary`] and [`RiccatiSettings`]. The format is documented in `docs/SCENARIO.md`.
//!
//! Errors carry the file, line, column and key path:
//! `my.toml:12:5: impedance.M: expected a 2×2 matrix, found 3 rows`.
//!
//! ```
//! let s = hrc_scenario::Scenario::paper();
//! assert_eq!(s.name, "paper");
//! assert_eq!(s.model.task_dim(), 2);
//! let e = hrc_scenario::Scenario::from_toml_str("name = 1", "bad.toml").unwrap_err();
//! assert!(e.to_string().starts_with("bad.toml:1:"));
//! ```

use std::ops::Range;
use std::path::Path;

use hrc_model::{
    Boundary, Cost, Human, Impedance, InteractionModel, Interp, MatrixSchedule, ModelError,
    StateBlock,
};
use hrc_planner::{Method, RiccatiSettings, StepControl};
use nalgebra::{DMatrix, DVector};
use serde::Deserialize;
use thiserror::Error;
use toml::{Spanned, Value};

/// The paper's scenario (Section V), embedded. `hrc init` writes this text.
pub const PAPER_TOML: &str = include_str!("../scenarios/paper.toml");

/// A scenario that cannot be read or is invalid.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file cannot be read.
    #[error("{path}: cannot read the scenario: {message}")]
    Io {
        /// The path given.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// The text is not valid TOML, or a key is unknown or has the wrong type.
    #[error("{file}:{line}:{column}: {message}")]
    Syntax {
        /// File name.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// A value is invalid.
    #[error("{file}:{line}:{column}: {key}: {message}")]
    Invalid {
        /// File name.
        file: String,
        /// 1-based line of the value (of its section when the value is absent).
        line: usize,
        /// 1-based column.
        column: usize,
        /// Key path, e.g. `impedance.M`.
        key: String,
        /// What is wrong and what was expected.
        message: String,
    },
}

impl ScenarioError {
    /// The key path the error is about, if any.
    pub fn key(&self) -> Option<&str> {
        match self {
            ScenarioError::Invalid { key, .. } => Some(key),
            _ => None,
        }
    }
}

/// A loaded and validated scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Scenario name (used for the default output folder `out/<name>/`).
    pub name: String,
    /// The interaction model.
    pub model: InteractionModel,
    /// Start and goal, in the task frame (positions relative to [`Scenario::task_origin`]).
    pub boundary: Boundary,
    /// World position of the task frame's origin (`task.origin`, m; zeros by default): the planner
    /// and the human model (eq. 4) work in the task frame, everything downstream in world
    /// coordinates. `task.origin = "goal"` puts it at the goal, so that the human's force vanishes
    /// at rest there.
    pub task_origin: DVector<f64>,
    /// Planner settings (`[planner]`).
    pub planner: RiccatiSettings,
    /// Sections that later stages read (`[robot]`, `[controller]`, `[sim]`, `[online]`, …), as TOML values
    /// with their location, for the stage that owns them to deserialize.
    pub sections: Vec<(String, Value, Location)>,
    /// The source text.
    pub source: String,
    /// The file name used in messages.
    pub file: String,
}

/// A position in the source text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Location {
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
}

fn location(src: &str, offset: usize) -> Location {
    let offset = offset.min(src.len());
    let before = &src[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Location { line, column }
}

// ---- Raw, span-carrying representation --------------------------------------------------------

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: Option<Spanned<String>>,
    task: Spanned<RawTask>,
    impedance: Spanned<RawImpedance>,
    human: Spanned<RawHuman>,
    cost: Spanned<RawCost>,
    planner: Option<Spanned<RawPlanner>>,
    robot: Option<Spanned<Value>>,
    controller: Option<Spanned<Value>>,
    sim: Option<Spanned<Value>>,
    online: Option<Spanned<Value>>,
    human_agent: Option<Spanned<Value>>,
    phases: Option<Spanned<Value>>,
    report: Option<Spanned<Value>>,
}

type SVec = Spanned<Vec<f64>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTask {
    dim: Spanned<i64>,
    t0: Option<Spanned<f64>>,
    tf: Spanned<f64>,
    x0: SVec,
    xf: SVec,
    v0: Option<SVec>,
    vf: Option<SVec>,
    fh0: Option<SVec>,
    fhf: Option<SVec>,
    free_terminal: Option<Spanned<Vec<Spanned<String>>>>,
    origin: Option<Spanned<Value>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
struct RawImpedance {
    M: Spanned<Value>,
    B: Spanned<Value>,
    K: Spanned<Value>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
struct RawHuman {
    Kd: Spanned<Value>,
    Kp: Spanned<Value>,
    ke: Spanned<Value>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
struct RawCost {
    Q: Spanned<Value>,
    R: Spanned<Value>,
    S: Option<Spanned<Value>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlanner {
    method: Option<Spanned<String>>,
    rtol: Option<Spanned<f64>>,
    atol: Option<Spanned<f64>>,
    fixed_step: Option<Spanned<f64>>,
    max_steps: Option<Spanned<i64>>,
    max_condition: Option<Spanned<f64>>,
}

// ---- Conversion -------------------------------------------------------------------------------

struct Ctx<'a> {
    src: &'a str,
    file: &'a str,
    /// Key paths with the span of their value, for locating later validation errors.
    spans: Vec<(String, Range<usize>)>,
}

impl Ctx<'_> {
    fn err(&self, key: &str, span: Range<usize>, message: impl Into<String>) -> ScenarioError {
        let l = location(self.src, span.start);
        ScenarioError::Invalid {
            file: self.file.into(),
            line: l.line,
            column: l.column,
            key: key.into(),
            message: message.into(),
        }
    }

    /// Maps a model error to a located scenario error, by the longest recorded key that prefixes its key.
    fn model_err(&self, e: ModelError) -> ScenarioError {
        let key = e.key().to_string();
        let span = self
            .spans
            .iter()
            .filter(|(k, _)| key.starts_with(k.as_str()))
            .max_by_key(|(k, _)| k.len())
            .map(|(_, s)| s.clone())
            .unwrap_or(0..0);
        let full = e.to_string();
        let message = full
            .strip_prefix(&format!("{key}: "))
            .unwrap_or(&full)
            .to_string();
        self.err(&key, span, message)
    }

    fn number(&self, key: &str, span: &Range<usize>, v: &Value) -> Result<f64, ScenarioError> {
        match v {
            Value::Float(x) => Ok(*x),
            Value::Integer(i) => Ok(*i as f64),
            other => Err(self.err(
                key,
                span.clone(),
                format!("expected a number, found {}", kind(other)),
            )),
        }
    }

    fn vector(&self, key: &str, v: &SVec, n: usize) -> Result<DVector<f64>, ScenarioError> {
        if v.get_ref().len() != n {
            return Err(self.err(
                key,
                v.span(),
                format!(
                    "expected {n} components (task.dim = {n}), found {}",
                    v.get_ref().len()
                ),
            ));
        }
        if let Some((i, x)) = v.get_ref().iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(self.err(
                key,
                v.span(),
                format!("component {i} is {x}, expected a finite number"),
            ));
        }
        Ok(DVector::from_column_slice(v.get_ref()))
    }

    /// One constant matrix: rows, `{ diag = [...] }`, or a scalar (× I).
    fn matrix(
        &self,
        key: &str,
        span: &Range<usize>,
        v: &Value,
        rows: usize,
        cols: usize,
    ) -> Result<DMatrix<f64>, ScenarioError> {
        let shape = format!("{rows}×{cols}");
        match v {
            Value::Float(_) | Value::Integer(_) => {
                let s = self.number(key, span, v)?;
                if rows != cols {
                    return Err(self.err(key, span.clone(), format!("expected a {shape} matrix (rows or {{ diag = [...] }}); a scalar means scalar × I and needs a square matrix")));
                }
                Ok(DMatrix::identity(rows, cols) * s)
            }
            Value::Array(rs) => {
                if rs
                    .iter()
                    .all(|r| matches!(r, Value::Float(_) | Value::Integer(_)))
                    && !rs.is_empty()
                {
                    return Err(self.err(
                        key,
                        span.clone(),
                        format!("expected a {shape} matrix as rows [[...], ...], found a flat list of {} numbers (use {{ diag = [...] }} for a diagonal)", rs.len()),
                    ));
                }
                if rs.len() != rows {
                    return Err(self.err(
                        key,
                        span.clone(),
                        format!("expected a {shape} matrix, found {} rows", rs.len()),
                    ));
                }
                let mut m = DMatrix::zeros(rows, cols);
                for (i, r) in rs.iter().enumerate() {
                    let Value::Array(r) = r else {
                        return Err(self.err(
                            key,
                            span.clone(),
                            format!(
                                "row {i}: expected an array of {cols} numbers, found {}",
                                kind(r)
                            ),
                        ));
                    };
                    if r.len() != cols {
                        return Err(self.err(
                            key,
                            span.clone(),
                            format!(
                                "expected a {shape} matrix, but row {i} has {} columns",
                                r.len()
                            ),
                        ));
                    }
                    for (j, x) in r.iter().enumerate() {
                        m[(i, j)] = self.number(&format!("{key}[{i}][{j}]"), span, x)?;
                    }
                }
                Ok(m)
            }
            Value::Table(t) => {
                let keys: Vec<&String> = t.keys().collect();
                if keys.as_slice() != [&"diag".to_string()] {
                    return Err(self.err(key, span.clone(), format!("expected a {shape} matrix as rows, a scalar or {{ diag = [...] }}, found a table with keys {keys:?}")));
                }
                if rows != cols {
                    return Err(self.err(
                        key,
                        span.clone(),
                        format!(
                            "expected a {shape} matrix; {{ diag = [...] }} needs a square matrix"
                        ),
                    ));
                }
                let Some(Value::Array(d)) = t.get("diag") else {
                    return Err(self.err(key, span.clone(), "diag: expected an array of numbers"));
                };
                if d.len() != rows {
                    return Err(self.err(
                        key,
                        span.clone(),
                        format!("diag: expected {rows} numbers, found {}", d.len()),
                    ));
                }
                let mut m = DMatrix::zeros(rows, cols);
                for (i, x) in d.iter().enumerate() {
                    m[(i, i)] = self.number(&format!("{key}.diag[{i}]"), span, x)?;
                }
                Ok(m)
            }
            other => Err(self.err(
                key,
                span.clone(),
                format!("expected a {shape} matrix, found {}", kind(other)),
            )),
        }
    }

    /// A constant or time-varying matrix.
    fn schedule(
        &mut self,
        key: &str,
        v: &Spanned<Value>,
        rows: usize,
        cols: usize,
    ) -> Result<MatrixSchedule, ScenarioError> {
        let span = v.span();
        self.spans.push((key.to_string(), span.clone()));
        let value = v.get_ref();
        if let Value::Table(t) = value {
            if t.contains_key("times") || t.contains_key("values") || t.contains_key("interp") {
                for k in t.keys() {
                    if !["times", "values", "interp"].contains(&k.as_str()) {
                        return Err(self.err(key, span, format!("unknown key `{k}` in a time-varying matrix (expected times, values, interp)")));
                    }
                }
                let times = match t.get("times") {
                    Some(Value::Array(a)) => a
                        .iter()
                        .map(|x| self.number(&format!("{key}.times"), &span, x))
                        .collect::<Result<Vec<_>, _>>()?,
                    _ => {
                        return Err(self.err(
                            key,
                            span,
                            "times: expected an array of knot times in s",
                        ))
                    }
                };
                let values = match t.get("values") {
                    Some(Value::Array(a)) => a
                        .iter()
                        .enumerate()
                        .map(|(i, x)| {
                            self.matrix(&format!("{key}.values[{i}]"), &span, x, rows, cols)
                        })
                        .collect::<Result<Vec<_>, _>>()?,
                    _ => {
                        return Err(self.err(
                            key,
                            span,
                            "values: expected an array of matrices, one per knot",
                        ))
                    }
                };
                let interp = match t.get("interp") {
                    None => Interp::Linear,
                    Some(Value::String(s)) => match s.as_str() {
                        "linear" => Interp::Linear,
                        "hold" => Interp::Hold,
                        "smooth" => Interp::Smooth,
                        other => return Err(self.err(key, span, format!("interp: expected \"linear\", \"hold\" or \"smooth\", found \"{other}\""))),
                    },
                    Some(other) => return Err(self.err(key, span, format!("interp: expected a string, found {}", kind(other)))),
                };
                return MatrixSchedule::new(key, times, values, interp)
                    .map_err(|e| self.model_err(e));
            }
        }
        let m = self.matrix(key, &span, value, rows, cols)?;
        if let Some((i, x)) = m.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(self.err(
                key,
                span,
                format!("entry {i} is {x}, expected a finite number"),
            ));
        }
        Ok(MatrixSchedule::constant(m))
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a number",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a date",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}

impl Scenario {
    /// The paper's scenario (embedded; see [`PAPER_TOML`]).
    pub fn paper() -> Self {
        Self::from_toml_str(PAPER_TOML, "paper.toml").expect("the embedded paper scenario is valid")
    }

    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// Parses and validates scenario text; `file` is used in messages.
    pub fn from_toml_str(src: &str, file: &str) -> Result<Self, ScenarioError> {
        let raw: RawScenario = toml::from_str(src).map_err(|e| {
            let l = location(src, e.span().map_or(0, |s| s.start));
            ScenarioError::Syntax {
                file: file.into(),
                line: l.line,
                column: l.column,
                message: e.message().trim().replace('\n', " "),
            }
        })?;
        let mut cx = Ctx {
            src,
            file,
            spans: Vec::new(),
        };
        let task = raw.task.get_ref();
        let dim = *task.dim.get_ref();
        if !(1..=3).contains(&dim) {
            return Err(cx.err(
                "task.dim",
                task.dim.span(),
                format!("expected 1, 2 or 3, found {dim}"),
            ));
        }
        let n_e = dim as usize;
        let n = 3 * n_e;
        let t0 = task.t0.as_ref().map_or(0.0, |t| *t.get_ref());
        let tf = *task.tf.get_ref();
        cx.spans.push(("task.tf".into(), task.tf.span()));
        if !(t0.is_finite() && tf.is_finite()) || tf <= t0 {
            return Err(cx.err(
                "task.tf",
                task.tf.span(),
                format!("expected a finite end time greater than task.t0 = {t0} s, found {tf} s"),
            ));
        }
        let zeros = DVector::zeros(n_e);
        let opt = |cx: &Ctx, key: &str, v: &Option<SVec>| match v {
            Some(v) => cx.vector(key, v, n_e),
            None => Ok(zeros.clone()),
        };
        let x0 = cx.vector("task.x0", &task.x0, n_e)?;
        let xf = cx.vector("task.xf", &task.xf, n_e)?;
        let v0 = opt(&cx, "task.v0", &task.v0)?;
        let vf = opt(&cx, "task.vf", &task.vf)?;
        let fh0 = opt(&cx, "task.fh0", &task.fh0)?;
        let fhf = opt(&cx, "task.fhf", &task.fhf)?;
        let mut free_terminal = vec![false; n];
        if let Some(list) = &task.free_terminal {
            for item in list.get_ref() {
                match StateBlock::from_name(item.get_ref()) {
                    Some(b) => {
                        for i in 0..n_e {
                            free_terminal[b.offset() * n_e + i] = true;
                        }
                    }
                    None => {
                        return Err(cx.err(
                            "task.free_terminal",
                            item.span(),
                            format!(
                                "expected \"x\", \"v\" or \"fh\", found \"{}\"",
                                item.get_ref()
                            ),
                        ))
                    }
                }
            }
        }
        // The task frame: x0, xf are world positions; the planner gets them relative to the origin.
        let origin = match &task.origin {
            None => zeros.clone(),
            Some(o) => {
                let numbers: Option<Vec<f64>> = o.get_ref().as_array().and_then(|a| {
                    a.iter()
                        .map(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)))
                        .collect()
                });
                match (o.get_ref().as_str(), numbers) {
                    (Some("goal"), _) => xf.clone(),
                    (_, Some(v)) => cx.vector("task.origin", &Spanned::new(o.span(), v), n_e)?,
                    _ => {
                        return Err(cx.err(
                            "task.origin",
                            o.span(),
                            "expected an array of numbers (m) or \"goal\"",
                        ))
                    }
                }
            }
        };
        let x0 = &x0 - &origin;
        let xf = &xf - &origin;
        let stack = |a: &DVector<f64>, b: &DVector<f64>, c: &DVector<f64>| {
            DVector::from_iterator(n, a.iter().chain(b.iter()).chain(c.iter()).copied())
        };
        let boundary = Boundary {
            t0,
            tf,
            x0: stack(&x0, &v0, &fh0),
            xf: stack(&xf, &vf, &fhf),
            free_terminal,
        };

        let imp = raw.impedance.get_ref();
        let hum = raw.human.get_ref();
        let cost = raw.cost.get_ref();
        let impedance = Impedance {
            M: cx.schedule("impedance.M", &imp.M, n_e, n_e)?,
            B: cx.schedule("impedance.B", &imp.B, n_e, n_e)?,
            K: cx.schedule("impedance.K", &imp.K, n_e, n_e)?,
        };
        let human = Human {
            Kd: cx.schedule("human.Kd", &hum.Kd, n_e, n_e)?,
            Kp: cx.schedule("human.Kp", &hum.Kp, n_e, n_e)?,
            ke: cx.schedule("human.ke", &hum.ke, n_e, n_e)?,
        };
        let cost = Cost {
            Q: cx.schedule("cost.Q", &cost.Q, n, n)?,
            R: cx.schedule("cost.R", &cost.R, n_e, n_e)?,
            S: match &cost.S {
                Some(s) => Some(cx.schedule("cost.S", s, n, n_e)?),
                None => None,
            },
        };
        let model =
            InteractionModel::new(n_e, impedance, human, cost).map_err(|e| cx.model_err(e))?;
        model.validate(t0, tf).map_err(|e| cx.model_err(e))?;
        model
            .check_controllability(t0, &boundary.free_terminal)
            .map_err(|e| cx.model_err(e))?;
        boundary.validate(n).map_err(|e| cx.model_err(e))?;

        let mut planner = RiccatiSettings::default();
        if let Some(p) = &raw.planner {
            let p = p.get_ref();
            if let Some(m) = &p.method {
                planner.method = match m.get_ref().as_str() {
                    "backward" => Method::Backward,
                    "forward" => Method::Forward,
                    "two-sweep" => Method::TwoSweep,
                    other => {
                        return Err(cx.err(
                            "planner.method",
                            m.span(),
                            format!("expected \"backward\", \"forward\" or \"two-sweep\", found \"{other}\""),
                        ))
                    }
                };
            }
            let (mut rtol, mut atol) = (1e-10, 1e-12);
            if let Some(r) = &p.rtol {
                rtol = *r.get_ref();
                cx.spans.push(("planner.rtol".into(), r.span()));
            }
            if let Some(a) = &p.atol {
                atol = *a.get_ref();
                cx.spans.push(("planner.atol".into(), a.span()));
            }
            planner.step = StepControl::Adaptive { rtol, atol };
            if let Some(h) = &p.fixed_step {
                cx.spans.push(("planner.fixed_step".into(), h.span()));
                planner.step = StepControl::Fixed { h: *h.get_ref() };
            }
            if let Some(m) = &p.max_steps {
                if *m.get_ref() < 1 {
                    return Err(cx.err(
                        "planner.max_steps",
                        m.span(),
                        format!("expected at least 1, found {}", m.get_ref()),
                    ));
                }
                planner.max_steps = *m.get_ref() as usize;
            }
            if let Some(c) = &p.max_condition {
                cx.spans.push(("planner.max_condition".into(), c.span()));
                planner.max_condition = *c.get_ref();
            }
            planner.validate().map_err(|e| {
                let key = match &e {
                    hrc_planner::PlanError::InvalidSetting { what, .. } => what.clone(),
                    _ => "planner".into(),
                };
                let span = cx
                    .spans
                    .iter()
                    .find(|(k, _)| *k == key)
                    .map_or(0..0, |(_, s)| s.clone());
                let full = e.to_string();
                let msg = full
                    .strip_prefix(&format!("{key}: "))
                    .unwrap_or(&full)
                    .to_string();
                cx.err(&key, span, msg)
            })?;
        }

        let mut sections = Vec::new();
        for (name, v) in [
            ("robot", raw.robot),
            ("controller", raw.controller),
            ("sim", raw.sim),
            ("online", raw.online),
            ("human_agent", raw.human_agent),
            ("phases", raw.phases),
            ("report", raw.report),
        ] {
            if let Some(v) = v {
                let loc = location(src, v.span().start);
                sections.push((name.to_string(), v.into_inner(), loc));
            }
        }
        let name = raw
            .name
            .map_or_else(|| "scenario".to_string(), |n| n.into_inner());
        Ok(Scenario {
            name,
            model,
            boundary,
            task_origin: origin,
            planner,
            sections,
            source: src.to_string(),
            file: file.to_string(),
        })
    }

    /// Plans the scenario ([`hrc_planner::plan_interaction`]) and expresses the plan in world
    /// coordinates ([`hrc_planner::AnyPlan::with_origin`] with [`Scenario::task_origin`]).
    pub fn plan(&self) -> Result<hrc_planner::AnyPlan, hrc_planner::PlanError> {
        hrc_planner::plan_interaction(&self.model, &self.boundary, &self.planner)?
            .with_origin(self.task_origin.as_slice())
    }

    /// A later stage's section (e.g. `"controller"`), with its location for messages.
    pub fn section(&self, name: &str) -> Option<(&Value, Location)> {
        self.sections
            .iter()
            .find(|(n, _, _)| n == name)
            .map(|(_, v, l)| (v, *l))
    }

    /// Deserializes a later stage's section into `T` (its `Default` when the section is absent). Unknown
    /// keys are errors when `T` denies them; the error is located at the section.
    pub fn section_as<T: serde::de::DeserializeOwned + Default>(
        &self,
        name: &str,
    ) -> Result<T, ScenarioError> {
        match self.section(name) {
            None => Ok(T::default()),
            Some((v, loc)) => {
                v.clone()
                    .try_into()
                    .map_err(|e: toml::de::Error| ScenarioError::Invalid {
                        file: self.file.clone(),
                        line: loc.line,
                        column: loc.column,
                        key: name.into(),
                        message: e.message().trim().replace('\n', " "),
                    })
            }
        }
    }

    /// A file-system-safe form of the name, for `out/<name>/`.
    pub fn slug(&self) -> String {
        let s: String = self
            .name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        if s.is_empty() {
            "scenario".into()
        } else {
            s
        }
    }
}
