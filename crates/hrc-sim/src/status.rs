//! What every closed-loop run shares, offline and online alike: its outcome ([`RunStatus`], with a
//! typed [`DivergenceReason`]) and the one divergence check ([`DivergencePolicy::check`], the
//! scenario's `[sim.divergence]` section).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::error::{bad, SimError};

/// The numerical outcome of a closed-loop run (the offline run, the online run and its offline
/// replay). Printed ([`std::fmt::Display`]) as `ok`, `diverged at t = … s: …` or
/// `plan failed: …`; [`RunStatus::name`] is the word of the sweep CSV.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum RunStatus {
    /// The run reached its duration with a finite state inside the divergence bounds.
    Completed,
    /// The run was stopped at time `t` (s, the end of the step that broke a bound, or the tick
    /// whose torque could not be computed); the samples up to it are kept (all finite).
    Diverged {
        /// Simulation time at which it was detected, s.
        t: f64,
        /// What was detected.
        reason: DivergenceReason,
    },
    /// The initial plan did not converge (no reference); nothing ran (the online run: its series
    /// is empty).
    PlanFailed {
        /// The planner's status, printed.
        status: String,
    },
}

impl RunStatus {
    /// True for [`RunStatus::Completed`].
    pub fn is_ok(&self) -> bool {
        matches!(self, RunStatus::Completed)
    }

    /// A short word: `ok`, `diverged`, `plan_failed`.
    pub fn name(&self) -> &'static str {
        match self {
            RunStatus::Completed => "ok",
            RunStatus::Diverged { .. } => "diverged",
            RunStatus::PlanFailed { .. } => "plan_failed",
        }
    }
}

impl std::fmt::Display for RunStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunStatus::Completed => write!(f, "ok"),
            RunStatus::Diverged { t, reason } => write!(f, "diverged at t = {t} s: {reason}"),
            RunStatus::PlanFailed { status } => write!(f, "plan failed: {status}"),
        }
    }
}

/// Why a run diverged. Joint indices are 0-based (printed 1-based where the message says
/// "joint").
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum DivergenceReason {
    /// A component of the checked state is not finite: index into `[q; q̇; other…; f_h]`
    /// ([`DivergenceState`]).
    NonFinite {
        /// The component.
        component: usize,
    },
    /// The controller's torque is not finite (offline torque source).
    NonFiniteTorque {
        /// The joint.
        joint: usize,
    },
    /// A joint left its position limits (`[sim.divergence] joint_limits`).
    JointLimit {
        /// The joint.
        joint: usize,
        /// Its position, rad (m for a prismatic joint).
        q: f64,
        /// Its lower limit.
        lower: f64,
        /// Its upper limit.
        upper: f64,
    },
    /// `|q̇_i|` above `[sim.divergence] max_joint_velocity` (the fastest joint).
    VelocityRunaway {
        /// The joint.
        joint: usize,
        /// `|q̇_i|`, rad/s (m/s for a prismatic joint).
        dq: f64,
        /// The bound.
        bound: f64,
    },
    /// `‖f_h‖` above `[sim.divergence] max_interaction_force`.
    ForceRunaway {
        /// `‖f_h‖`, N.
        f: f64,
        /// The bound, N.
        bound: f64,
    },
    /// The controller could not produce a command (online: an unreachable reference, a
    /// non-finite torque); its message.
    Controller {
        /// The controller's message.
        message: String,
    },
}

impl std::fmt::Display for DivergenceReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NonFinite { component } => write!(f, "non-finite state component {component}"),
            Self::NonFiniteTorque { joint } => write!(f, "non-finite torque tau[{joint}]"),
            Self::JointLimit {
                joint,
                q,
                lower,
                upper,
            } => write!(
                f,
                "joint {} at {q} rad outside [{lower}, {upper}]",
                joint + 1
            ),
            Self::VelocityRunaway { dq, .. } => write!(f, "runaway joint velocity {dq:.1} rad/s"),
            Self::ForceRunaway { f: v, .. } => write!(f, "runaway interaction force {v:.1} N"),
            Self::Controller { message } => f.write_str(message),
        }
    }
}

/// The state one divergence check sees after a plant step: the joints, what else must stay
/// finite, the interaction force and the plant's joint limits.
#[derive(Debug, Clone, Copy)]
pub struct DivergenceState<'a> {
    /// `q`, rad.
    pub q: &'a [f64],
    /// `q̇`, rad/s.
    pub dq: &'a [f64],
    /// Further values that must stay finite, in this order after `q̇` (the human agent's state,
    /// the controller's next task reference).
    pub other: &'a [&'a [f64]],
    /// The interaction force on the robot, N (empty: none).
    pub force: &'a [f64],
    /// The plant's lower position limits (one per joint; `-inf`: none).
    pub lower: &'a [f64],
    /// The plant's upper position limits (one per joint; `+inf`: none).
    pub upper: &'a [f64],
}

/// `[sim.divergence]`: when a closed-loop run (offline or online) stops as diverged. A
/// non-finite state always stops it; the other checks follow these settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct DivergencePolicy {
    /// Stop when a joint leaves its position limits (joints with finite limits). Default true.
    pub joint_limits: bool,
    /// Stop when some `|q̇_i|` exceeds this, rad/s (m/s for a prismatic joint). Default 100.
    /// Must be > 0 (`inf`: no bound).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub max_joint_velocity: f64,
    /// Stop when the interaction force `‖f_h‖` exceeds this, N. Default 1e5. Must be > 0
    /// (`inf`: no bound).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub max_interaction_force: f64,
}

impl Default for DivergencePolicy {
    fn default() -> Self {
        Self {
            joint_limits: true,
            max_joint_velocity: 100.0,
            max_interaction_force: 1e5,
        }
    }
}

impl DivergencePolicy {
    /// Checks the bounds: each > 0 and not NaN; the error names the key
    /// (`sim.divergence.max_joint_velocity`), its value and the expected range.
    pub fn validate(&self) -> Result<(), SimError> {
        for (key, v, unit) in [
            ("max_joint_velocity", self.max_joint_velocity, "rad/s"),
            ("max_interaction_force", self.max_interaction_force, "N"),
        ] {
            if v.is_nan() || v <= 0.0 {
                return Err(bad(
                    format!("sim.divergence.{key}"),
                    v,
                    format!("a value > 0 {unit} (inf: no bound)"),
                ));
            }
        }
        Ok(())
    }

    /// The one divergence check of every closed loop, in this order: a non-finite component
    /// (always), a joint outside its limits (`joint_limits`), the fastest joint above
    /// `max_joint_velocity`, the force above `max_interaction_force`. `None`: go on.
    pub fn check(&self, s: &DivergenceState<'_>) -> Option<DivergenceReason> {
        let values =
            s.q.iter()
                .chain(s.dq)
                .chain(s.other.iter().flat_map(|v| v.iter()))
                .chain(s.force);
        if let Some(component) = values.into_iter().position(|v| !v.is_finite()) {
            return Some(DivergenceReason::NonFinite { component });
        }
        if self.joint_limits {
            let out = (0..s.q.len()).find(|&i| s.q[i] < s.lower[i] || s.q[i] > s.upper[i]);
            if let Some(joint) = out {
                return Some(DivergenceReason::JointLimit {
                    joint,
                    q: s.q[joint],
                    lower: s.lower[joint],
                    upper: s.upper[joint],
                });
            }
        }
        let fastest = (0..s.dq.len()).fold(None, |best: Option<usize>, i| match best {
            Some(b) if s.dq[b].abs() >= s.dq[i].abs() => Some(b),
            _ => Some(i),
        });
        if let Some(joint) = fastest {
            let dq = s.dq[joint].abs();
            if dq > self.max_joint_velocity {
                return Some(DivergenceReason::VelocityRunaway {
                    joint,
                    dq,
                    bound: self.max_joint_velocity,
                });
            }
        }
        let f = s.force.iter().map(|v| v * v).sum::<f64>().sqrt();
        if f > self.max_interaction_force {
            return Some(DivergenceReason::ForceRunaway {
                f,
                bound: self.max_interaction_force,
            });
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state<'a>(q: &'a [f64], dq: &'a [f64], force: &'a [f64]) -> DivergenceState<'a> {
        DivergenceState {
            q,
            dq,
            other: &[],
            force,
            lower: &[-1.0, -1.0],
            upper: &[1.0, 1.0],
        }
    }

    #[test]
    fn each_bound_in_its_order_with_its_values() {
        let p = DivergencePolicy::default();
        assert_eq!(
            p.check(&state(&[0.0, 0.5], &[1.0, -2.0], &[3.0, 4.0])),
            None
        );
        assert_eq!(
            p.check(&state(&[0.0, f64::NAN], &[1.0, 2.0], &[])),
            Some(DivergenceReason::NonFinite { component: 1 })
        );
        let r = p.check(&state(&[0.0, 1.5], &[0.0, 200.0], &[])).unwrap();
        assert_eq!(r.to_string(), "joint 2 at 1.5 rad outside [-1, 1]");
        let off = DivergencePolicy {
            joint_limits: false,
            ..p
        };
        let r = off
            .check(&state(&[0.0, 1.5], &[-150.0, 120.0], &[]))
            .unwrap();
        assert_eq!(
            r,
            DivergenceReason::VelocityRunaway {
                joint: 0,
                dq: 150.0,
                bound: 100.0
            }
        );
        assert_eq!(r.to_string(), "runaway joint velocity 150.0 rad/s");
        // At the bound is not above it.
        assert_eq!(p.check(&state(&[0.0; 2], &[0.0; 2], &[6e4, 8e4])), None);
        let r = p
            .check(&state(&[0.0; 2], &[0.0; 2], &[0.0, 1.5e5]))
            .unwrap();
        assert_eq!(
            r,
            DivergenceReason::ForceRunaway {
                f: 1.5e5,
                bound: 1e5
            }
        );
        assert_eq!(r.to_string(), "runaway interaction force 150000.0 N");
    }

    #[test]
    fn bad_bounds_name_the_key() {
        for (v, ok) in [
            (0.0, false),
            (-1.0, false),
            (f64::NAN, false),
            (f64::INFINITY, true),
        ] {
            let p = DivergencePolicy {
                max_joint_velocity: v,
                ..Default::default()
            };
            let r = p.validate();
            assert_eq!(r.is_ok(), ok, "{v}");
            if let Err(e) = r {
                assert!(
                    e.to_string().contains("sim.divergence.max_joint_velocity"),
                    "{e}"
                );
            }
        }
    }
}
