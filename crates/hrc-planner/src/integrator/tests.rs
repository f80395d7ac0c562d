//! The integrator's tests.

use super::*;
use nalgebra::Vector2;

/// Integrates `dy/dt = f(t, t_ref, y)` from `t_start` over `length` seconds in `direction` (`±1`),
/// stopping at every breakpoint (given in `t`), into a new step buffer.
fn integrate<S, F>(
    f: F,
    t_start: f64,
    direction: f64,
    length: f64,
    y0: S,
    breakpoints: &[f64],
    control: &StepControl,
    max_steps: usize,
) -> DenseSolution<S>
where
    S: OdeState,
    F: FnMut(f64, f64, &S) -> S,
{
    let span = Span {
        t_start,
        direction,
        length,
    };
    let mut sol =
        DenseSolution::with_capacity(y0, reserve_estimate(&span, breakpoints, control, max_steps));
    let limit = StepLimit {
        max_steps,
        capacity: None,
    };
    integrate_into(&mut sol, f, &span, y0, breakpoints, control, &limit);
    sol
}

#[test]
fn harmonic_oscillator_is_accurate_with_dense_output() {
    let ctl = StepControl::Adaptive {
        rtol: 1e-10,
        atol: 1e-12,
    };
    let f = |_t: f64, _r: f64, y: &Vector2<f64>| Vector2::new(y[1], -y[0]);
    let sol = integrate(
        f,
        0.0,
        1.0,
        10.0,
        Vector2::new(1.0, 0.0),
        &[3.3],
        &ctl,
        100_000,
    );
    assert_eq!(sol.outcome, IntegrationOutcome::Completed);
    let mut hint = 0;
    for k in 0..=1000 {
        let t = k as f64 * 0.01;
        let (y, h) = sol.eval_t(t, hint);
        hint = h;
        assert!((y[0] - t.cos()).abs() < 1e-8, "t = {t}: {}", y[0] - t.cos());
    }
    // Backward from t = 10 reproduces cos as well.
    let y10 = Vector2::new(10f64.cos(), -10f64.sin());
    let sol = integrate(f, 10.0, -1.0, 10.0, y10, &[], &ctl, 100_000);
    let (y, _) = sol.eval_t(0.0, 0);
    assert!((y[0] - 1.0).abs() < 1e-8);
    // Fixed steps: 5th order convergence.
    let e = |h: f64| {
        let sol = integrate(
            f,
            0.0,
            1.0,
            1.0,
            Vector2::new(1.0, 0.0),
            &[],
            &StepControl::Fixed { h },
            1 << 20,
        );
        (sol.final_state()[0] - 1f64.cos()).abs()
    };
    let ratio = e(0.1) / e(0.05);
    assert!(ratio > 20.0 && ratio < 80.0, "ratio {ratio}");
}

/// `eval_t_into` writes `eval_t`'s bits (the feedback law's in-place evaluation), for the sweep
/// state (its own `combine5_into`) and a plain vector (the default), across steps and at both
/// ends, with a stale slot each time.
#[test]
fn eval_t_into_is_eval_t_bit_for_bit() {
    use crate::sweep::SweepState;
    use nalgebra::{Matrix3, Vector3};
    let ctl = StepControl::Adaptive {
        rtol: 1e-9,
        atol: 1e-12,
    };
    let a = Matrix3::new(-0.5, 0.2, 0.0, 0.1, -1.0, 0.3, 0.0, -0.2, -0.7);
    let f = move |t: f64, _r: f64, y: &SweepState<3>| SweepState {
        p: a * y.p + y.p * a.transpose() + Matrix3::identity() * t.sin(),
        v: a * y.v + Vector3::new(1.0, -t, 0.5),
    };
    let y0 = SweepState {
        p: Matrix3::identity(),
        v: Vector3::new(0.3, -0.2, 0.1),
    };
    let sol = integrate(f, 2.0, -1.0, 2.0, y0, &[1.1], &ctl, 10_000);
    assert_eq!(sol.outcome, IntegrationOutcome::Completed);
    assert!(sol.steps.len() > 5, "{} steps", sol.steps.len());
    let g = |_t: f64, _r: f64, y: &Vector2<f64>| Vector2::new(y[1], -y[0]);
    let sol2 = integrate(g, 0.0, 1.0, 2.0, Vector2::new(1.0, 0.0), &[], &ctl, 10_000);
    let mut out = SweepState {
        p: Matrix3::from_element(f64::NAN),
        v: Vector3::from_element(f64::NAN),
    };
    let mut out2 = Vector2::from_element(f64::NAN);
    let (mut hint, mut hint2) = (0, 0);
    for k in 0..=400 {
        let t = -0.1 + k as f64 * 0.0055;
        let (want, h) = sol.eval_t(t, hint);
        let got_h = sol.eval_t_into(t, hint, &mut out);
        assert_eq!(got_h, h, "t = {t}");
        let bits = |s: &SweepState<3>| {
            (s.p.as_slice().iter().chain(s.v.as_slice()))
                .map(|x| x.to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&out), bits(&want), "t = {t}");
        // Against Hairer's `CONTD5` sum written out here, left to right.
        let st = &sol.steps[h];
        let sv = (sol.direction * (t - sol.t_start)).max(0.0);
        let th = ((sv - st.s0) / st.h).clamp(0.0, 1.0);
        let a5 = th * (1.0 - th);
        let c = [1.0, th, a5, a5 * th, a5 * a5];
        let r = &st.r;
        let sum = |e: &dyn Fn(&SweepState<3>) -> f64| {
            c[0] * e(&r[0]) + c[1] * e(&r[1]) + c[2] * e(&r[2]) + c[3] * e(&r[3]) + c[4] * e(&r[4])
        };
        for i in 0..9 {
            assert_eq!(out.p[i].to_bits(), sum(&|s| s.p[i]).to_bits(), "t = {t}");
        }
        for i in 0..3 {
            assert_eq!(out.v[i].to_bits(), sum(&|s| s.v[i]).to_bits(), "t = {t}");
        }
        hint = h;
        let (want2, h2) = sol2.eval_t(t, hint2);
        assert_eq!(sol2.eval_t_into(t, hint2, &mut out2), h2);
        assert_eq!(out2.map(f64::to_bits), want2.map(f64::to_bits), "t = {t}");
        hint2 = h2;
    }
}
