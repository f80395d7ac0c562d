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
