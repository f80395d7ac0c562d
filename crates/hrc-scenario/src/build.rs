//! The planning sections (`[task]`, `[impedance]`, `[human]`, `[cost]`, `[planner]`) as a
//! validated [`InteractionModel`], [`Boundary`] and [`RiccatiSettings`].

use hrc_model::{Boundary, Cost, Human, Impedance, InteractionModel, StateBlock};
use hrc_planner::{Method, RiccatiSettings, StepControl};
use nalgebra::DVector;
use toml::Spanned;

use crate::convert::{Ctx, RawPlanner, RawScenario, RawTask, SVec};
use crate::ScenarioError;

/// The boundary conditions of `[task]` in the task frame, and the frame's world origin.
pub(crate) struct TaskPart {
    pub boundary: Boundary,
    pub origin: DVector<f64>,
}

pub(crate) fn task(cx: &Ctx, task: &RawTask) -> Result<TaskPart, ScenarioError> {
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
    if !(t0.is_finite() && tf.is_finite()) || tf <= t0 {
        return Err(cx.err(
            "task.tf",
            task.tf.span(),
            format!("expected a finite end time greater than task.t0 = {t0} s, found {tf} s"),
        ));
    }
    let zeros = DVector::zeros(n_e);
    let opt = |key: &str, v: &Option<SVec>| match v {
        Some(v) => cx.vector(key, v, n_e),
        None => Ok(zeros.clone()),
    };
    let x0 = cx.vector("task.x0", &task.x0, n_e)?;
    let xf = cx.vector("task.xf", &task.xf, n_e)?;
    let v0 = opt("task.v0", &task.v0)?;
    let vf = opt("task.vf", &task.vf)?;
    let fh0 = opt("task.fh0", &task.fh0)?;
    let fhf = opt("task.fhf", &task.fhf)?;
    let mut free_terminal = vec![false; n];
    for item in task.free_terminal.iter().flat_map(|l| l.get_ref()) {
        let Some(b) = StateBlock::from_name(item.get_ref()) else {
            return Err(cx.err(
                "task.free_terminal",
                item.span(),
                format!(
                    "expected \"x\", \"v\" or \"fh\", found \"{}\"",
                    item.get_ref()
                ),
            ));
        };
        for i in 0..n_e {
            free_terminal[b.offset() * n_e + i] = true;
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
    let stack = |a: &DVector<f64>, b: &DVector<f64>, c: &DVector<f64>| {
        DVector::from_iterator(n, a.iter().chain(b.iter()).chain(c.iter()).copied())
    };
    let boundary = Boundary {
        t0,
        tf,
        x0: stack(&(&x0 - &origin), &v0, &fh0),
        xf: stack(&(&xf - &origin), &vf, &fhf),
        free_terminal,
    };
    Ok(TaskPart { boundary, origin })
}

/// The interaction model of `[impedance]`, `[human]`, `[cost]`, validated over the horizon and
/// checked for controllability.
pub(crate) fn model(
    cx: &Ctx,
    raw: &RawScenario,
    boundary: &Boundary,
) -> Result<InteractionModel, ScenarioError> {
    let n_e = boundary.x0.len() / 3;
    let n = 3 * n_e;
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
    let (t0, tf) = (boundary.t0, boundary.tf);
    let model = InteractionModel::new(n_e, impedance, human, cost).map_err(|e| cx.model_err(e))?;
    model.validate(t0, tf).map_err(|e| cx.model_err(e))?;
    model
        .check_controllability(t0, &boundary.free_terminal)
        .map_err(|e| cx.model_err(e))?;
    boundary.validate(n).map_err(|e| cx.model_err(e))?;
    Ok(model)
}

/// `[planner]` on top of the defaults.
pub(crate) fn planner(cx: &Ctx, p: Option<&RawPlanner>) -> Result<RiccatiSettings, ScenarioError> {
    let mut planner = RiccatiSettings::default();
    let Some(p) = p else {
        return Ok(planner);
    };
    if let Some(m) = &p.method {
        planner.method = match m.get_ref().as_str() {
            "backward" => Method::Backward,
            "forward" => Method::Forward,
            "two-sweep" => Method::TwoSweep,
            other => {
                return Err(cx.err(
                    "planner.method",
                    m.span(),
                    format!(
                        "expected \"backward\", \"forward\" or \"two-sweep\", found \"{other}\""
                    ),
                ))
            }
        };
    }
    let rtol = p.rtol.as_ref().map_or(1e-10, |r| *r.get_ref());
    let atol = p.atol.as_ref().map_or(1e-12, |a| *a.get_ref());
    planner.step = StepControl::Adaptive { rtol, atol };
    if let Some(h) = &p.fixed_step {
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
        planner.max_condition = *c.get_ref();
    }
    planner.validate().map_err(|e| {
        let key = match &e {
            hrc_planner::PlanError::InvalidSetting { what, .. } => what.clone(),
            _ => "planner".into(),
        };
        let full = e.to_string();
        let msg = full
            .strip_prefix(&format!("{key}: "))
            .unwrap_or(&full)
            .to_string();
        cx.err(&key, 0..0, msg)
    })?;
    Ok(planner)
}
