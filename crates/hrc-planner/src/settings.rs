//! Planner settings.

use serde::{Deserialize, Serialize};

use crate::PlanError;

/// How the sweeps are combined into the trajectory. All three solve the same two-point boundary-value
/// problem exactly (up to the integration tolerance); see `docs/DERIVATION.md` §4.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// A forward sweep from `t0` (`P(t0) = 0, V(t0) = X0`) and a backward sweep from `tf`
    /// (`P(tf) = 0, V(tf) = Xf`), combined algebraically at every instant:
    /// `λ = (P_f − P_b)⁻¹ (V_b − V_f)`, `X = P_f λ + V_f`. No inverse of a vanishing `P` is ever formed,
    /// and no third ODE is integrated: the most accurate method (about 10× smaller error than the
    /// others at the same tolerance), but each sample costs a `3n_e × 3n_e` solve.
    TwoSweep,
    /// Default. The paper's first convention: the forward sweep pins the start; the goal enters through
    /// `λ(tf) = P_f(tf)⁻¹ (Xf − V_f(tf))`, and the costate is integrated backward (a stable direction).
    /// The fastest and, with the state quadrature, the more accurate of the two conventions on the
    /// paper scenario (docs/BENCHMARKS.md).
    #[default]
    Forward,
    /// The paper's second convention: the backward sweep pins the goal; `λ(t0)` follows from `X0`, and
    /// the costate is integrated forward (a stable direction). Also yields the state-feedback law
    /// `u(t, X) = −R⁻¹ Bᵀ P_b⁻¹ (X − V_b)` for online use ([`crate::OnlinePlanner`] always uses it).
    Backward,
}

/// Step-size control of the Runge–Kutta integration (Dormand–Prince 5(4)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum StepControl {
    /// Error-controlled steps: the local error estimate of every component is kept below
    /// `atol + rtol·|y|`.
    Adaptive {
        /// Relative tolerance, in (0, 0.1]. Default `1e-10`.
        rtol: f64,
        /// Absolute tolerance, > 0. Default `1e-12`.
        atol: f64,
    },
    /// Fixed steps of at most `h` seconds (each segment between parameter knots is split evenly).
    Fixed {
        /// Step length, s, > 0.
        h: f64,
    },
}

/// Settings of the iDRE planner. Every field has a documented default ([`Default`]); call
/// [`RiccatiSettings::validate`] (the planner does) to check them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RiccatiSettings {
    /// How sweeps are combined. Default [`Method::Forward`].
    pub method: Method,
    /// Step control. Default adaptive with `rtol = 1e-10`, `atol = 1e-12`.
    pub step: StepControl,
    /// Largest number of accepted steps per integration. Default `1_000_000`.
    pub max_steps: usize,
    /// Condition number of the linear solve for `λ` above which the plan is reported as
    /// [`crate::PlanStatus::IllConditioned`]. Default `1e13`.
    pub max_condition: f64,
}

impl Default for RiccatiSettings {
    fn default() -> Self {
        Self {
            method: Method::Forward,
            step: StepControl::Adaptive {
                rtol: 1e-10,
                atol: 1e-12,
            },
            max_steps: 1_000_000,
            max_condition: 1e13,
        }
    }
}

impl RiccatiSettings {
    /// Checks every field; the error names the field, its value and the allowed range.
    pub fn validate(&self) -> Result<(), PlanError> {
        let bad = |what: &str, expected: &str, found: f64| PlanError::InvalidSetting {
            what: what.into(),
            expected: expected.into(),
            found: found.to_string(),
        };
        match self.step {
            StepControl::Adaptive { rtol, atol } => {
                if !(rtol > 0.0 && rtol <= 0.1) {
                    return Err(bad("planner.rtol", "a number in (0, 0.1]", rtol));
                }
                if !(atol > 0.0 && atol.is_finite()) {
                    return Err(bad("planner.atol", "a finite number > 0", atol));
                }
            }
            StepControl::Fixed { h } => {
                if !(h > 0.0 && h.is_finite()) {
                    return Err(bad("planner.fixed_step", "a finite step > 0 s", h));
                }
            }
        }
        if self.max_steps == 0 {
            return Err(bad("planner.max_steps", "at least 1", 0.0));
        }
        if self.max_condition.is_nan() || self.max_condition <= 1.0 {
            return Err(bad(
                "planner.max_condition",
                "a number > 1",
                self.max_condition,
            ));
        }
        Ok(())
    }
}
