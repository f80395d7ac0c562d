//! Runtime parameter changes with ramps (project issue #15): the impedance `M, B, K` and human gains
//! `K_d, K_p, k_h` of the robot's interaction model, the torque-rate limit and the goal, changed while
//! the controller runs and blended over `ramp_s` seconds with the quintic smoothstep, so that the
//! commanded torque does not jump (the ros2_controllers #1169 failure).
//!
//! A change starts at the controller's current time `t_s` from the value in effect at `t_s` (the
//! scenario's schedule, or an earlier change, possibly mid-ramp) and reaches the target at
//! `t_s + ramp_s`:
//! ```text
//! P(t) = P_from + σ((t − t_s)/ramp_s) (P_to − P_from),   σ(s) = s³(10 − 15s + 6s²)  (clamped to [0, 1])
//! ```
//! With `ramp_s = 0` the target applies from the next tick (a step) and the change is reported as
//! [`ParamChange::Step`].
//!
//! The model parameters live in [`TunedSystem`], the [`LtvSystem`] the online planner ticks and
//! re-sweeps with; it holds its overrides in atomics so that it stays `Sync` without a lock (one
//! writer: the thread that owns the controller). The feedback law of the current plan keeps the gains
//! of the model it was swept with; the next re-sweep plans with the changed model.
#![allow(non_snake_case)]

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use hrc_model::{Coefficients, InteractionSystem, Interp, LtvSystem};
use nalgebra::{Matrix2, SMatrix};

use crate::error::{bad, OnlineError};

type M2 = Matrix2<f64>;

/// A parameter that can be changed at runtime ([`crate::OnlineController::set_param`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    /// `impedance.m`: impedance mass `M` (kg), diagonal, > 0.
    ImpedanceM,
    /// `impedance.b`: impedance damping `B` (N·s/m), diagonal, ≥ 0.
    ImpedanceB,
    /// `impedance.k`: impedance stiffness `K` (N/m), diagonal, ≥ 0.
    ImpedanceK,
    /// `human.kd`: human time constant `K_d` (s), diagonal, > 0.
    HumanKd,
    /// `human.kp`: human proportional gain `K_p` (1), diagonal, ≥ 0.
    HumanKp,
    /// `human.kh`: human stiffness toward the target `k_h = −k_e` (N/m), diagonal, > 0.
    HumanKh,
    /// `online.torque_rate_limit`: `ρ` of the rate limiter (N·m/s), one value, ≥ 0 (0 disables).
    TorqueRateLimit,
    /// `goal`: the planner's goal `g` (m), `n_e` values (the end point the plan converges to).
    Goal,
}

impl Param {
    /// Every parameter with its name, in documentation order.
    pub const ALL: [(Param, &'static str); 8] = [
        (Param::ImpedanceM, "impedance.m"),
        (Param::ImpedanceB, "impedance.b"),
        (Param::ImpedanceK, "impedance.k"),
        (Param::HumanKd, "human.kd"),
        (Param::HumanKp, "human.kp"),
        (Param::HumanKh, "human.kh"),
        (Param::TorqueRateLimit, "online.torque_rate_limit"),
        (Param::Goal, "goal"),
    ];

    /// The parameter named `name` (exact, lower case), or an error listing the valid names.
    pub fn from_name(name: &str) -> Result<Self, OnlineError> {
        Self::ALL
            .iter()
            .find(|(_, n)| *n == name)
            .map(|(p, _)| *p)
            .ok_or_else(|| OnlineError::UnknownParameter {
                name: name.to_string(),
                valid: Self::ALL.map(|(_, n)| n).join(", "),
            })
    }

    /// The parameter's name.
    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(p, _)| *p == self)
            .map_or("", |(_, n)| n)
    }

    /// Checks one value: finite and in range (see the variants).
    pub(crate) fn check_value(self, v: f64) -> Result<(), OnlineError> {
        let (ok, expected) = match self {
            Param::ImpedanceM | Param::HumanKd | Param::HumanKh => (v > 0.0, "a finite value > 0"),
            Param::Goal => (true, "a finite position (m)"),
            _ => (v >= 0.0, "a finite value >= 0"),
        };
        if ok && v.is_finite() {
            Ok(())
        } else {
            Err(bad(self.name(), expected, v))
        }
    }

    /// Slot of a model parameter in [`TunedSystem`] (`None` for the limiter and the goal).
    fn slot(self) -> Option<usize> {
        match self {
            Param::ImpedanceM => Some(0),
            Param::ImpedanceB => Some(1),
            Param::ImpedanceK => Some(2),
            Param::HumanKd => Some(3),
            Param::HumanKp => Some(4),
            Param::HumanKh => Some(5),
            _ => None,
        }
    }
}

/// How a parameter change is applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamChange {
    /// Blended over `ramp_s > 0`.
    Ramped,
    /// Applied as a step (`ramp_s = 0`): the commanded torque may jump (the rate limiter, when
    /// enabled, still bounds it).
    Step,
}

/// The smoothstep weight of a ramp started at `t_s` lasting `d` seconds, at `t`: 0 before, 1 after.
#[inline]
fn weight(t: f64, t_s: f64, d: f64) -> f64 {
    if d <= 0.0 || t >= t_s + d {
        1.0
    } else if t <= t_s {
        0.0
    } else {
        Interp::Smooth.weight((t - t_s) / d)
    }
}

/// A matrix ramp `P(t) = P_from + σ((t − t_s)/d)(P_to − P_from)` (module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ramp<const R: usize, const C: usize> {
    /// Value at `t_s`.
    pub from: SMatrix<f64, R, C>,
    /// Value from `t_s + duration` on.
    pub to: SMatrix<f64, R, C>,
    /// Start time `t_s`, s.
    pub t_start: f64,
    /// Duration `ramp_s`, s (0: a step).
    pub duration: f64,
}

impl<const R: usize, const C: usize> Ramp<R, C> {
    /// The value at `t` (s).
    #[inline]
    pub fn at(&self, t: f64) -> SMatrix<f64, R, C> {
        let w = weight(t, self.t_start, self.duration);
        if w >= 1.0 {
            self.to
        } else {
            self.from + (self.to - self.from) * w
        }
    }
}

/// Lock-free storage of an optional 2×2 ramp: word 0 is the active flag, then `t_s`, `d`, `from`
/// (4, column-major), `to` (4).
#[derive(Debug, Default)]
struct RampCell([AtomicU64; 11]);

impl RampCell {
    fn load(&self) -> Option<Ramp<2, 2>> {
        let w = |i: usize| f64::from_bits(self.0[i].load(Ordering::Relaxed));
        if self.0[0].load(Ordering::Relaxed) == 0 {
            return None;
        }
        Some(Ramp {
            t_start: w(1),
            duration: w(2),
            from: M2::new(w(3), w(5), w(4), w(6)),
            to: M2::new(w(7), w(9), w(8), w(10)),
        })
    }

    fn store(&self, r: Option<Ramp<2, 2>>) {
        let Some(r) = r else {
            self.0[0].store(0, Ordering::Relaxed);
            return;
        };
        let vals = [r.t_start, r.duration];
        let all = vals.iter().chain(r.from.as_slice()).chain(r.to.as_slice());
        for (i, v) in all.enumerate() {
            self.0[i + 1].store(v.to_bits(), Ordering::Relaxed);
        }
        self.0[0].store(1, Ordering::Release);
    }
}

/// The human gains at one instant: `K_d` (s), `K_p` (1), `k_h = −k_e` (N/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HumanGains {
    /// `K_d`.
    pub kd: M2,
    /// `K_p`.
    pub kp: M2,
    /// `k_h`.
    pub kh: M2,
}

/// The robot's interaction system (`n_e = 2`, goal-centred) with runtime overrides of its impedance
/// and human gains. Without an override its coefficients are exactly those of the base system.
#[derive(Debug)]
pub struct TunedSystem {
    base: Arc<InteractionSystem<6, 2>>,
    slots: [RampCell; 6],
}

impl TunedSystem {
    /// Wraps `base` with no override.
    pub fn new(base: Arc<InteractionSystem<6, 2>>) -> Self {
        Self {
            base,
            slots: Default::default(),
        }
    }

    /// The system without overrides.
    pub fn base(&self) -> &Arc<InteractionSystem<6, 2>> {
        &self.base
    }

    /// True when some model parameter has been changed at runtime.
    pub fn is_tuned(&self) -> bool {
        self.slots
            .iter()
            .any(|s| s.0[0].load(Ordering::Relaxed) != 0)
    }

    /// Removes every override.
    pub fn clear(&self) {
        for s in &self.slots {
            s.store(None);
        }
    }

    /// The schedule value of slot `i` at `t` (on the piece containing `t_ref`).
    fn scheduled(&self, i: usize, t: f64, t_ref: f64) -> M2 {
        let m = self.base.model();
        let s = [
            &m.impedance.M,
            &m.impedance.B,
            &m.impedance.K,
            &m.human.Kd,
            &m.human.Kp,
            &m.human.ke,
        ][i];
        let v: M2 = s.eval_on_piece(t, t_ref);
        if i == 5 {
            -v
        } else {
            v
        }
    }

    /// The value of slot `i` in effect at `t`.
    fn effective(&self, i: usize, t: f64, t_ref: f64) -> M2 {
        match self.slots[i].load() {
            Some(r) => r.at(t),
            None => self.scheduled(i, t, t_ref),
        }
    }

    /// Starts a ramp of model parameter `p` at `t_s` to `diag(values)` over `ramp_s` seconds.
    /// Returns false for a parameter that is not part of the model.
    pub(crate) fn set(&self, p: Param, values: &[f64; 2], t_s: f64, ramp_s: f64) -> bool {
        let Some(i) = p.slot() else { return false };
        let from = self.effective(i, t_s, t_s);
        self.slots[i].store(Some(Ramp {
            from,
            to: M2::new(values[0], 0.0, 0.0, values[1]),
            t_start: t_s,
            duration: ramp_s,
        }));
        true
    }

    /// The human gains in effect at `t` (the observer's human model).
    #[inline]
    pub fn human_gains(&self, t: f64) -> HumanGains {
        let h = &self.base.model().human;
        let get = |i: usize, v: &dyn Fn() -> M2| self.slots[i].load().map_or_else(v, |r| r.at(t));
        HumanGains {
            kd: get(3, &|| h.Kd.eval(t)),
            kp: get(4, &|| h.Kp.eval(t)),
            kh: get(5, &|| -h.ke.eval::<2, 2>(t)),
        }
    }
}

/// `A` of the interaction model (`docs/DERIVATION.md` §1) from its parameter blocks:
/// `A = [0 I 0; −M⁻¹K −M⁻¹B 0; K_d⁻¹k_e 0 −K_d⁻¹K_p]` with `k_e = −k_h`.
fn a_matrix(p: &[M2; 6]) -> SMatrix<f64, 6, 6> {
    let nan = M2::from_element(f64::NAN);
    let Minv = p[0].try_inverse().unwrap_or(nan);
    let Kdinv = p[3].try_inverse().unwrap_or(nan);
    let blocks = [
        (1, 0, -(Minv * p[2])),
        (1, 1, -(Minv * p[1])),
        (2, 0, -(Kdinv * p[5])),
        (2, 2, -(Kdinv * p[4])),
        (0, 1, M2::identity()),
    ];
    let mut A = SMatrix::<f64, 6, 6>::zeros();
    for (r, c, b) in blocks {
        A.fixed_view_mut::<2, 2>(2 * r, 2 * c).copy_from(&b);
    }
    A
}

impl LtvSystem<6, 2> for TunedSystem {
    #[inline]
    fn coefficients(&self, t: f64, t_ref: f64) -> Coefficients<6, 2> {
        let c = self.base.coefficients(t, t_ref);
        if !self.is_tuned() {
            return c;
        }
        let p = std::array::from_fn(|i| self.effective(i, t, t_ref));
        Coefficients {
            A: a_matrix(&p),
            ..c
        }
    }

    #[inline]
    fn coefficients_ref<'a>(
        &'a self,
        t: f64,
        t_ref: f64,
        scratch: &'a mut Coefficients<6, 2>,
    ) -> &'a Coefficients<6, 2> {
        if self.is_tuned() {
            *scratch = self.coefficients(t, t_ref);
            scratch
        } else {
            self.base.coefficients_ref(t, t_ref, scratch)
        }
    }

    fn breakpoints(&self) -> &[f64] {
        self.base.breakpoints()
    }

    fn is_time_invariant(&self) -> bool {
        !self.is_tuned() && self.base.is_time_invariant()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn untuned_coefficients_are_the_base_ones_and_a_matrix_matches_the_model() {
        let cfg = crate::ControllerConfig::from_scenario(
            &hrc_scenario::Scenario::load(std::path::Path::new(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../scenarios/handover_change.toml"
            )))
            .unwrap(),
        )
        .unwrap();
        let base = Arc::new(cfg.model.system::<6, 2>().unwrap());
        let s = TunedSystem::new(base.clone());
        let mut scratch = base.coefficients(0.0, 0.0);
        for t in [0.0, 1.0, 2.6, 6.1] {
            assert_eq!(s.coefficients(t, t), base.coefficients(t, t));
            assert_eq!(
                *s.coefficients_ref(t, t, &mut scratch),
                s.coefficients(t, t)
            );
            let p = std::array::from_fn(|i| s.scheduled(i, t, t));
            let a = a_matrix(&p);
            let d = (a - base.coefficients(t, t).A).amax();
            assert!(d < 1e-12, "t = {t}: {d}");
        }
        // A damping change ramps: half-way the smoothstep is 1/2.
        let b0 = s.effective(1, 1.0, 1.0);
        assert!(s.set(Param::ImpedanceB, &[200.0, 200.0], 1.0, 0.2));
        assert!(s.is_tuned());
        assert_eq!(s.effective(1, 1.0, 1.0), b0);
        let mid = s.effective(1, 1.1, 1.1)[(0, 0)];
        assert!((mid - 0.5 * (b0[(0, 0)] + 200.0)).abs() < 1e-12, "{mid}");
        assert_eq!(s.effective(1, 1.3, 1.3)[(1, 1)], 200.0);
        let a = s.coefficients(1.3, 1.3).A;
        // Tuned: the overridden coefficients, written into the scratch.
        let at: *const Coefficients<6, 2> = &scratch;
        let by_ref = s.coefficients_ref(1.3, 1.3, &mut scratch);
        assert!(std::ptr::eq(by_ref, at));
        assert_eq!(*by_ref, s.coefficients(1.3, 1.3));
        assert_ne!(by_ref.A, base.coefficients(1.3, 1.3).A);
        let m = s.effective(0, 1.3, 1.3)[(0, 0)];
        assert!((a[(2, 2)] + 200.0 / m).abs() < 1e-12);
        s.clear();
        assert_eq!(s.coefficients(1.3, 1.3), base.coefficients(1.3, 1.3));
    }

    #[test]
    fn names_round_trip_and_unknown_names_list_the_valid_ones() {
        for (p, n) in Param::ALL {
            assert_eq!(Param::from_name(n).unwrap(), p);
            assert_eq!(p.name(), n);
        }
        let e = Param::from_name("impedance.d").unwrap_err().to_string();
        assert!(
            e.contains("impedance.d") && e.contains("impedance.b"),
            "{e}"
        );
        assert!(Param::ImpedanceM.check_value(0.0).is_err());
        assert!(Param::ImpedanceB.check_value(f64::NAN).is_err());
        assert!(Param::Goal.check_value(-1.0).is_ok());
    }
}
