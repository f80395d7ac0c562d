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
