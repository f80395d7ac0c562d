//! The dynamics passes through the workspace's runtime target-feature dispatch
//! ([`hrc_model::simd::dispatch`]: AVX2+FMA when the CPU has it, else the baseline; the same bits
//! on both). Each pass body is `#[inline(always)]` and so is compiled into both copies. The
//! three-operand VEX encoding needs fewer register copies than SSE2's two-operand one (callgrind:
//! 16 % fewer instructions for the Panda CRBA).

use super::rnea::rnea_pass_body;
use super::{aba_pass_body, crba_pass_body, fk_pass_body, gravity_pass_body, ExternalForce};
use crate::data::RobotData;
use crate::model::RobotModel;
use hrc_model::simd::dispatch;
#[cfg(all(test, target_arch = "x86_64"))]
use hrc_model::simd::dispatch_with;

struct Rnea<'a> {
    model: &'a RobotModel,
    data: &'a mut RobotData,
    q: &'a [f64],
    dq: &'a [f64],
    ddq: Option<&'a [f64]>,
    with_gravity: bool,
}

impl pulp::WithSimd for Rnea<'_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) {
        rnea_pass_body(
            self.model,
            self.data,
            self.q,
            self.dq,
            self.ddq,
            self.with_gravity,
        )
    }
}

/// RNEA (see `rnea_pass_body`), dispatched.
pub(super) fn rnea_pass(
    model: &RobotModel,
    data: &mut RobotData,
    q: &[f64],
    dq: &[f64],
    ddq: Option<&[f64]>,
    with_gravity: bool,
) {
    dispatch(Rnea {
        model,
        data,
        q,
        dq,
        ddq,
        with_gravity,
    })
}

struct Fk<'a> {
    model: &'a RobotModel,
    data: &'a mut RobotData,
    q: &'a [f64],
}

impl pulp::WithSimd for Fk<'_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) {
        fk_pass_body(self.model, self.data, self.q)
    }
}

/// Forward kinematics (see `fk_pass_body`), dispatched.
pub(super) fn fk_pass(model: &RobotModel, data: &mut RobotData, q: &[f64]) {
    dispatch(Fk { model, data, q })
}

struct Gravity<'a> {
    model: &'a RobotModel,
    data: &'a mut RobotData,
    q: &'a [f64],
}

impl pulp::WithSimd for Gravity<'_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) {
        gravity_pass_body(self.model, self.data, self.q)
    }
}

/// The generalized gravity with its kinematics pass (see `gravity_pass_body`), dispatched.
pub(super) fn gravity_pass(model: &RobotModel, data: &mut RobotData, q: &[f64]) {
    dispatch(Gravity { model, data, q })
}

struct Crba<'a> {
    model: &'a RobotModel,
    data: &'a mut RobotData,
    q: &'a [f64],
}

impl pulp::WithSimd for Crba<'_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) {
        crba_pass_body(self.model, self.data, self.q)
    }
}

/// CRBA (see `crba_pass_body`), dispatched.
pub(super) fn crba_pass(model: &RobotModel, data: &mut RobotData, q: &[f64]) {
    dispatch(Crba { model, data, q })
}

struct Aba<'a, 'f> {
    model: &'a RobotModel,
    data: &'a mut RobotData,
    q: &'a [f64],
    dq: &'a [f64],
    tau: &'a [f64],
    ext: Option<ExternalForce<'f>>,
}

impl pulp::WithSimd for Aba<'_, '_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) {
        aba_pass_body(self.model, self.data, self.q, self.dq, self.tau, self.ext)
    }
}

/// ABA (see `aba_pass_body`), dispatched.
pub(super) fn aba_pass(
    model: &RobotModel,
    data: &mut RobotData,
    q: &[f64],
    dq: &[f64],
    tau: &[f64],
    ext: Option<ExternalForce<'_>>,
) {
    dispatch(Aba {
        model,
        data,
        q,
        dq,
        tau,
        ext,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every arch this machine has gives the baseline build's bits.
    #[test]
    fn each_arch_gives_the_same_bits() {
        let model = crate::sample_models::panda().unwrap();
        let q = [0.1, -0.4, 0.2, -2.0, 0.3, 1.6, 0.7];
        let dq = [0.3, -0.2, 0.1, 0.4, -0.5, 0.2, 0.1];
        let ddq = [1.0, -0.5, 0.3, 0.2, -0.1, 0.6, -0.4];
        let outputs = |d: &RobotData| {
            let mut v: Vec<f64> = d.tau.iter().copied().collect();
            v.extend(d.mass.iter());
            v.extend(d.ddq.iter());
            v.extend(d.g.iter());
            v
        };
        let run = |with: &dyn Fn(&mut RobotData)| {
            let mut d = model.create_data();
            with(&mut d);
            outputs(&d)
        };
        let scalar = run(&|d| {
            rnea_pass_body(&model, d, &q, &dq, Some(&ddq), true);
            crba_pass_body(&model, d, &q);
            aba_pass_body(&model, d, &q, &dq, &ddq, None);
            gravity_pass_body(&model, d, &q);
        });
        let dispatched = run(&|d| {
            rnea_pass(&model, d, &q, &dq, Some(&ddq), true);
            crba_pass(&model, d, &q);
            aba_pass(&model, d, &q, &dq, &ddq, None);
            gravity_pass(&model, d, &q);
        });
        assert_eq!(scalar, dispatched);
        // The path of a CPU without AVX2+FMA (it once called `dispatch` again, without end).
        #[cfg(target_arch = "x86_64")]
        {
            let fallback = run(&|d| {
                dispatch_with(
                    None,
                    Rnea {
                        model: &model,
                        data: d,
                        q: &q,
                        dq: &dq,
                        ddq: Some(&ddq),
                        with_gravity: true,
                    },
                );
                dispatch_with(
                    None,
                    Crba {
                        model: &model,
                        data: d,
                        q: &q,
                    },
                );
                dispatch_with(
                    None,
                    Aba {
                        model: &model,
                        data: d,
                        q: &q,
                        dq: &dq,
                        tau: &ddq,
                        ext: None,
                    },
                );
                dispatch_with(
                    None,
                    Gravity {
                        model: &model,
                        data: d,
                        q: &q,
                    },
                );
            });
            assert_eq!(scalar, fallback);
        }
        #[cfg(target_arch = "x86_64")]
        if let Some(v3) = pulp::x86::V3::try_new() {
            let v3_out = run(&|d| {
                pulp::Simd::vectorize(
                    v3,
                    Rnea {
                        model: &model,
                        data: d,
                        q: &q,
                        dq: &dq,
                        ddq: Some(&ddq),
                        with_gravity: true,
                    },
                );
                pulp::Simd::vectorize(
                    v3,
                    Crba {
                        model: &model,
                        data: d,
                        q: &q,
                    },
                );
                pulp::Simd::vectorize(
                    v3,
                    Aba {
                        model: &model,
                        data: d,
                        q: &q,
                        dq: &dq,
                        tau: &ddq,
                        ext: None,
                    },
                );
                pulp::Simd::vectorize(
                    v3,
                    Gravity {
                        model: &model,
                        data: d,
                        q: &q,
                    },
                );
            });
            assert_eq!(scalar, v3_out);
        }
    }

    #[test]
    fn the_z_axis_specialization_gives_the_general_formulas_numbers_bit_for_bit() {
        let panda = crate::sample_models::panda().unwrap();
        assert!(
            panda.cache.iter().all(|c| c.rev_z),
            "every Panda joint turns about +z"
        );
        for c in &panda.cache {
            let general = crate::model::JointCache {
                rev_z: false,
                ..c.clone()
            };
            for q in [-2.9, -0.4, 0.0, 0.3, 1.7, 3.1, 1e-9] {
                let (a, b) = (general.transform(q), c.transform(q));
                // `==` on f64: equal values (a zero's sign aside), i.e. the same rounding.
                assert_eq!(a.rot, b.rot, "q = {q}");
                assert_eq!(a.trans, b.trans);
                let o = crate::spatial::Se3::from_xyz_rpy([0.3, -0.1, 0.7], [0.2 + q, -0.5, 1.1]);
                assert_eq!(general.world_subspace(&o), c.world_subspace(&o));
            }
        }
    }
}
