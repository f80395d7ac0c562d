//! Warnings about valid but physically doubtful settings.

use hrc_model::InteractionModel;
use nalgebra::{DMatrix, SymmetricEigen};

use crate::convert::Ctx;
use crate::error::{location, ScenarioWarning};

/// Eigenvalues of the symmetric part `(M + Mᵀ)/2`, ascending; `None` if not finite or the
/// iteration does not converge (bounded: never hangs).
fn symmetric_eigenvalues(m: &DMatrix<f64>) -> Option<Vec<f64>> {
    let s = (m + m.transpose()) * 0.5;
    if !s.iter().all(|x| x.is_finite()) {
        return None;
    }
    let e = SymmetricEigen::try_new(s, 1e-14, 10_000)?;
    let mut v: Vec<f64> = e.eigenvalues.iter().copied().collect();
    v.sort_by(f64::total_cmp);
    Some(v)
}

/// True for the paper's `M_imp = [[5, 1], [1, −3]]` (Section V).
fn is_papers(m: &DMatrix<f64>) -> bool {
    m.shape() == (2, 2) && m.as_slice() == [5.0, 1.0, 1.0, -3.0]
}

/// A warning when the apparent mass `M_imp` (eq. `impedance_model`, `M_imp ẍ + B_imp ẋ + K_imp x = f_h`) is
/// indefinite or negative at any knot: its kinetic energy `½ ẋᵀ M_imp ẋ` is then negative along
/// some direction, so the admittance is not passive there.
pub(crate) fn mass_warnings(cx: &Ctx, model: &InteractionModel) -> Vec<ScenarioWarning> {
    let key = "impedance.M";
    let at = cx.keys.find(key).map_or(0, |k| k.key.start);
    let mut out = Vec::new();
    for m in model.impedance.M.values() {
        let Some(ev) = symmetric_eigenvalues(&m) else {
            continue;
        };
        let (lo, hi) = (ev[0], ev[ev.len() - 1]);
        if lo >= 0.0 {
            continue;
        }
        let list: Vec<String> = ev.iter().map(|v| format!("{v:.4}")).collect();
        let what = if hi > 0.0 {
            "indefinite"
        } else {
            "negative definite"
        };
        let message = format!(
            "the apparent mass M_imp is {what} (eigenvalues of its symmetric part: {} kg). Along \
             an eigenvector of a negative eigenvalue the end effector accelerates against the \
             human's push (negative kinetic energy ½ ẋᵀM_imp ẋ), so the admittance is not passive \
             and a real human–robot coupling can go unstable. {}A planned motion can still be \
             computed, but no physical robot should render it (use a positive definite M, e.g. \
             M = {{ diag = [5.0, 5.0] }} kg)",
            list.join(", "),
            if is_papers(&m) {
                "This is the paper's own M_imp = [[5, 1], [1, -3]]: it is indefinite. "
            } else {
                "(The paper's own M_imp = [[5, 1], [1, -3]] is indefinite too.) "
            }
        );
        out.push(ScenarioWarning {
            key: key.into(),
            location: location(cx.src, at),
            message,
        });
        break;
    }
    out
}

/// A warning when the human pulls toward the world origin without saying so: `k_e` is negative
/// definite at some knot (paper eq. 4, `K_d ḟ_h + K_p f_h = k_e x_d`, is then a human pulling
/// toward `x_d = 0`), `task.origin` is not written (so the task frame's origin is the world's),
/// and the goal is away from it. The online model's human pulls toward the goal
/// (docs/ONLINE.md §2); the offline pipeline says so with `task.origin = "goal"`.
pub(crate) fn origin_warnings(
    cx: &Ctx,
    model: &InteractionModel,
    goal: &nalgebra::DVector<f64>,
) -> Vec<ScenarioWarning> {
    let written = |path: &str| cx.keys.find(path).is_some_and(|k| k.path == path);
    if written("task.origin") || goal.norm() == 0.0 {
        return Vec::new();
    }
    let pulls = model
        .human
        .ke
        .values()
        .iter()
        .any(|k| symmetric_eigenvalues(k).is_some_and(|ev| ev[ev.len() - 1] < 0.0));
    if !pulls {
        return Vec::new();
    }
    let key = if written("human.ke") {
        "human.ke"
    } else {
        "phases.phase"
    };
    let at = cx.keys.find(key).map_or(0, |k| k.key.start);
    let xf: Vec<String> = goal.iter().map(|v| format!("{v}")).collect();
    vec![ScenarioWarning {
        key: key.into(),
        location: location(cx.src, at),
        message: format!(
            "k_e is negative definite, so the human of eq. 4 (K_d ḟ_h + K_p f_h = k_e x) pulls \
             toward the task frame's origin, and with no task.origin that is the world origin, \
             {:.3} m from the goal task.xf = [{}]. A human pulling toward the goal (the online \
             model, docs/ONLINE.md §2) needs task.origin = \"goal\"",
            goal.norm(),
            xf.join(", ")
        ),
    }]
}
