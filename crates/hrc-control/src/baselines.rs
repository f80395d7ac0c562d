//! Baseline laws behind the same [`Controller`] interface.

use hrc_robot::RobotModel;

use crate::controller::{
    check_period, Controller, Diagnostics, ErrorSignals, ErrorState, JointReference, ModelTerms,
    Saturation, StepInfo,
};
use crate::error::Result;
use crate::settings::{ControllerSettings, Feedforward};

/// Fixed-gain PID with the paper's `e_c` structure and no adaptation:
/// `τ = k_rc e_c`, `e_c = 2ζ e + ζ² ∫e + ė` (eqs. `eq:E1`, `eq_tau1` with `k_R ≡ 0`), plus the same
/// optional feed-forward and saturation as [`crate::NeuroAdaptivePid`]. `∫e ← ∫e + h e`.
#[derive(Debug, Clone)]
pub struct FixedGainPid {
    s: ControllerSettings,
    err: ErrorState,
    h: f64,
    sat: Saturation,
    terms: ModelTerms,
    scale: Vec<f64>,
}

impl FixedGainPid {
    /// Builds the law for the controller's `model` with sample period `h` (s).
    pub fn new(settings: &ControllerSettings, model: &RobotModel, h: f64) -> Result<Self> {
        settings.validate()?;
        check_period(h)?;
        Ok(Self {
            s: settings.clone(),
            err: ErrorState::new(model.dof(), settings.zeta),
            h,
            sat: Saturation::new(settings, model)?,
            terms: ModelTerms::new(model),
            scale: crate::settings::joint_scale(settings, model.dof())?,
        })
    }
}

impl Controller for FixedGainPid {
    fn name(&self) -> &'static str {
        "fixed_pid"
    }
    fn dof(&self) -> usize {
        self.err.e.len()
    }
    fn reset(&mut self) {
        self.err.reset();
    }
    fn set_period(&mut self, h: f64) -> Result<()> {
        check_period(h)?;
        self.h = h;
        Ok(())
    }
    fn period(&self) -> f64 {
        self.h
    }
    fn output(
        &mut self,
        _t: f64,
        q: &[f64],
        qd: &[f64],
        r: &JointReference<'_>,
        tau: &mut [f64],
    ) -> Result<StepInfo> {
        self.err.compute(q, qd, r, tau.len())?;
        for ((t, ec), sc) in tau.iter_mut().zip(&self.err.ec).zip(&self.scale) {
            *t = sc * self.s.k_rc * ec;
        }
        match self.s.feedforward {
            Feedforward::None => {}
            Feedforward::Gravity => self.terms.add_gravity(q, tau),
            Feedforward::InverseDynamics => self.terms.add_inverse_dynamics(q, qd, r.qdd_d, tau),
        }
        let (saturated_mask, saturated) = self.sat.apply(tau);
        Ok(StepInfo {
            saturated_mask,
            saturated,
            ..Default::default()
        })
    }
    fn advance(&mut self, h: f64) {
        self.err.advance(h);
    }
    fn diagnostics(&self) -> Option<&dyn Diagnostics> {
        Some(self)
    }
}

impl Diagnostics for FixedGainPid {
    fn errors(&self) -> ErrorSignals<'_> {
        self.err.signals()
    }
}

/// PD with gravity compensation: `τ = K_p e + K_d ė + G(q)` (`G` from the controller's model),
/// `K_p = pd_kp`, `K_d = pd_kd` on every joint. `e_c` is computed for logging only.
#[derive(Debug, Clone)]
pub struct PdGravity {
    kp: f64,
    kd: f64,
    err: ErrorState,
    h: f64,
    sat: Saturation,
    terms: ModelTerms,
}

impl PdGravity {
    /// Builds the law for the controller's `model` with sample period `h` (s).
    pub fn new(settings: &ControllerSettings, model: &RobotModel, h: f64) -> Result<Self> {
        settings.validate()?;
        check_period(h)?;
        Ok(Self {
            kp: settings.pd_kp,
            kd: settings.pd_kd,
            err: ErrorState::new(model.dof(), settings.zeta),
            h,
            sat: Saturation::new(settings, model)?,
            terms: ModelTerms::new(model),
        })
    }
}

impl Controller for PdGravity {
    fn name(&self) -> &'static str {
        "pd_gravity"
    }
    fn dof(&self) -> usize {
        self.err.e.len()
    }
    fn reset(&mut self) {
        self.err.reset();
    }
    fn set_period(&mut self, h: f64) -> Result<()> {
        check_period(h)?;
        self.h = h;
        Ok(())
    }
    fn period(&self) -> f64 {
        self.h
    }
    fn output(
        &mut self,
        _t: f64,
        q: &[f64],
        qd: &[f64],
        r: &JointReference<'_>,
        tau: &mut [f64],
    ) -> Result<StepInfo> {
        self.err.compute(q, qd, r, tau.len())?;
        for i in 0..tau.len() {
            tau[i] = self.kp * self.err.e[i] + self.kd * self.err.ed[i];
        }
        self.terms.add_gravity(q, tau);
        let (saturated_mask, saturated) = self.sat.apply(tau);
        Ok(StepInfo {
            saturated_mask,
            saturated,
            ..Default::default()
        })
    }
    fn advance(&mut self, h: f64) {
        self.err.advance(h);
    }
    fn diagnostics(&self) -> Option<&dyn Diagnostics> {
        Some(self)
    }
}

impl Diagnostics for PdGravity {
    fn errors(&self) -> ErrorSignals<'_> {
        self.err.signals()
    }
}

/// Computed-torque control: `τ = M(q)(q̈_d + K_d ė + K_p e) + C(q, q̇) q̇ + G(q)` from the controller's
/// model (one RNEA call), `K_p = ctc_kp`, `K_d = ctc_kd`. With a perfect model the error obeys
/// `ë + K_d ė + K_p e = 0`. `e_c` is computed for logging only.
#[derive(Debug, Clone)]
pub struct ComputedTorque {
    kp: f64,
    kd: f64,
    err: ErrorState,
    a: Vec<f64>,
    h: f64,
    sat: Saturation,
    terms: ModelTerms,
}

impl ComputedTorque {
    /// Builds the law for the controller's `model` with sample period `h` (s).
    pub fn new(settings: &ControllerSettings, model: &RobotModel, h: f64) -> Result<Self> {
        settings.validate()?;
        check_period(h)?;
        Ok(Self {
            kp: settings.ctc_kp,
            kd: settings.ctc_kd,
            err: ErrorState::new(model.dof(), settings.zeta),
            a: vec![0.0; model.dof()],
            h,
            sat: Saturation::new(settings, model)?,
            terms: ModelTerms::new(model),
        })
    }
}

impl Controller for ComputedTorque {
    fn name(&self) -> &'static str {
        "computed_torque"
    }
    fn dof(&self) -> usize {
        self.err.e.len()
    }
    fn reset(&mut self) {
        self.err.reset();
    }
    fn set_period(&mut self, h: f64) -> Result<()> {
        check_period(h)?;
        self.h = h;
        Ok(())
    }
    fn period(&self) -> f64 {
        self.h
    }
    fn output(
        &mut self,
        _t: f64,
        q: &[f64],
        qd: &[f64],
        r: &JointReference<'_>,
        tau: &mut [f64],
    ) -> Result<StepInfo> {
        self.err.compute(q, qd, r, tau.len())?;
        for i in 0..tau.len() {
            self.a[i] = r.qdd_d[i] + self.kd * self.err.ed[i] + self.kp * self.err.e[i];
        }
        tau.fill(0.0);
        self.terms.add_inverse_dynamics(q, qd, &self.a, tau);
        let (saturated_mask, saturated) = self.sat.apply(tau);
        Ok(StepInfo {
            saturated_mask,
            saturated,
            ..Default::default()
        })
    }
    fn advance(&mut self, h: f64) {
        self.err.advance(h);
    }
    fn diagnostics(&self) -> Option<&dyn Diagnostics> {
        Some(self)
    }
}

impl Diagnostics for ComputedTorque {
    fn errors(&self) -> ErrorSignals<'_> {
        self.err.signals()
    }
}
