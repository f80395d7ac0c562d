//! The interaction system of the online loop for a task dimension `n_e` ([`TaskSystem`]): the
//! planar one with runtime overrides ([`TunedSystem`], `n_e = 2`) and the fixed spatial one
//! (`InteractionSystem<9, 3>`, `n_e = 3`, no runtime model changes).

use std::sync::Arc;

use hrc_model::{InteractionSystem, LtvSystem};

use crate::tuning::{Param, TunedSystem};

use hrc_model::Gains;

/// What the online loop needs of its interaction system (`X = [x − g; ẋ; f_h] ∈ ℝ^{NX}`,
/// `NX = 3 NE`): the coefficients (via [`LtvSystem`]), the believed human gains, the base system
/// without runtime changes, and (optionally) runtime parameter changes.
pub trait TaskSystem<const NX: usize, const NE: usize>: LtvSystem<NX, NE> + 'static {
    /// The human gains in effect at `t`.
    fn gains(&self, t: f64) -> Gains<NE>;
    /// The system without runtime changes.
    fn base_system(&self) -> &Arc<InteractionSystem<NX, NE>>;
    /// Starts a ramp of model parameter `p` to `diag(values)` at `t_s` over `ramp_s` s; false when
    /// this system does not support runtime changes of `p`.
    fn tune(&self, p: Param, values: &[f64; 2], t_s: f64, ramp_s: f64) -> bool;
}

impl TaskSystem<6, 2> for TunedSystem {
    #[inline]
    fn gains(&self, t: f64) -> Gains<2> {
        let h = self.human_gains(t);
        Gains {
            kd: h.kd,
            kp: h.kp,
            kh: h.kh,
        }
    }
    fn base_system(&self) -> &Arc<InteractionSystem<6, 2>> {
        self.base()
    }
    fn tune(&self, p: Param, values: &[f64; 2], t_s: f64, ramp_s: f64) -> bool {
        self.set(p, values, t_s, ramp_s)
    }
}

/// The spatial system (`n_e = 3`) as planned: no runtime model changes.
#[derive(Debug)]
pub struct FixedSystem<const NX: usize, const NE: usize>(pub Arc<InteractionSystem<NX, NE>>);

impl<const NX: usize, const NE: usize> LtvSystem<NX, NE> for FixedSystem<NX, NE> {
    #[inline]
    fn coefficients(&self, t: f64, t_ref: f64) -> hrc_model::Coefficients<NX, NE> {
        self.0.coefficients(t, t_ref)
    }
    #[inline]
    fn coefficients_ref<'a>(
        &'a self,
        t: f64,
        t_ref: f64,
        scratch: &'a mut hrc_model::Coefficients<NX, NE>,
    ) -> &'a hrc_model::Coefficients<NX, NE> {
        self.0.coefficients_ref(t, t_ref, scratch)
    }
    fn breakpoints(&self) -> &[f64] {
        self.0.breakpoints()
    }
    fn is_time_invariant(&self) -> bool {
        self.0.is_time_invariant()
    }
}

impl<const NX: usize, const NE: usize> TaskSystem<NX, NE> for FixedSystem<NX, NE> {
    #[inline]
    fn gains(&self, t: f64) -> Gains<NE> {
        let h = &self.0.model().human;
        Gains {
            kd: h.Kd.eval(t),
            kp: h.Kp.eval(t),
            kh: -h.ke.eval::<NE, NE>(t),
        }
    }
    fn base_system(&self) -> &Arc<InteractionSystem<NX, NE>> {
        &self.0
    }
    fn tune(&self, _p: Param, _values: &[f64; 2], _t_s: f64, _ramp_s: f64) -> bool {
        false
    }
}
