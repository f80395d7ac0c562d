//! Dormand–Prince 5(4) Runge–Kutta integration with error control and 4th-order dense output
//! (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.5 and §II.6, code `DOPRI5`), on fixed-size states.
//!
//! The integrator never steps across a parameter breakpoint: each segment between breakpoints is
//! integrated on its own, and the right-hand side receives the segment midpoint as `t_ref` so that a
//! parameter that jumps at a knot is evaluated from the correct side.

use crate::settings::StepControl;

/// A state that the integrator can advance: a fixed-size vector space with a weighted RMS norm.
pub trait OdeState: Copy {
    /// The zero element.
    fn zero() -> Self;
    /// `self += a x`.
    fn axpy(&mut self, a: f64, x: &Self);
    /// Sum of squares of `e_i / (atol + rtol max(|y0_i|, |y1_i|))`, and the number of components.
    fn err_sq(e: &Self, y0: &Self, y1: &Self, atol: f64, rtol: f64) -> (f64, usize);
    /// True when every component is finite.
    fn is_finite(&self) -> bool;
    /// Post-step projection (e.g. symmetrization of a Riccati matrix). Default: none.
    fn project(&mut self) {}
    /// The linear combination `Σ_k c_k r_k` in one pass.
    fn combine5(r: &[Self; 5], c: &[f64; 5]) -> Self;
    /// `base + Σ_j c_j k_j` in one pass.
    fn lincomb<const K: usize>(base: &Self, c: [f64; K], k: [&Self; K]) -> Self;
}

impl<const N: usize> OdeState for nalgebra::SVector<f64, N> {
    fn zero() -> Self {
        Self::zeros()
    }
    #[inline]
    fn axpy(&mut self, a: f64, x: &Self) {
        for i in 0..N {
            self[i] += a * x[i];
        }
    }
    fn err_sq(e: &Self, y0: &Self, y1: &Self, atol: f64, rtol: f64) -> (f64, usize) {
        let mut s = 0.0;
        for i in 0..N {
            let sc = atol + rtol * y0[i].abs().max(y1[i].abs());
            s += (e[i] / sc).powi(2);
        }
        (s, N)
    }
    fn is_finite(&self) -> bool {
        self.iter().all(|x| x.is_finite())
    }
    #[inline(always)]
    fn lincomb<const K: usize>(base: &Self, c: [f64; K], k: [&Self; K]) -> Self {
        let mut out = *base;
        for (i, o) in out.as_mut_slice().iter_mut().enumerate() {
            let mut acc = *o;
            for j in 0..K {
                acc += c[j] * k[j][i];
            }
            *o = acc;
        }
        out
    }
    #[inline(always)]
    fn combine5(r: &[Self; 5], c: &[f64; 5]) -> Self {
        let mut out = r[0];
        for (k, o) in out.as_mut_slice().iter_mut().enumerate() {
            *o = c[0] * *o + c[1] * r[1][k] + c[2] * r[2][k] + c[3] * r[3][k] + c[4] * r[4][k];
        }
        out
    }
}

// Dormand–Prince coefficients.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// One accepted step with its dense-output polynomial, in the integration variable `s`.
#[derive(Debug, Clone, Copy)]
pub struct DenseStep<S> {
    /// Start of the step.
    pub s0: f64,
    /// Step length (> 0).
    pub h: f64,
    r: [S; 5],
}

impl<S: OdeState> DenseStep<S> {
    /// The state at `s0 + θ h`, `θ ∈ [0, 1]` (Hairer's `CONTD5`).
    #[inline(always)]
    pub fn eval(&self, theta: f64) -> S {
        let t1 = 1.0 - theta;
        // r1 + θ (r2 + θ1 (r3 + θ (r4 + θ1 r5))), expanded.
        let a = theta * t1;
        S::combine5(&self.r, &[1.0, theta, a, a * theta, a * a])
    }

    /// The state at the end of the step.
    pub fn end(&self) -> S {
        let mut y = self.r[0];
        y.axpy(1.0, &self.r[1]);
        y
    }
}

/// How an integration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntegrationOutcome {
    /// Reached the end.
    Completed,
    /// Stopped after the step budget.
    MaxSteps,
    /// The step size fell below the round-off limit.
    StepTooSmall,
    /// A non-finite value appeared.
    NonFinite,
}

/// A dense solution on `s ∈ [0, length]` (`length` as given to [`integrate`]), where `t = t_start + direction · s`.
#[derive(Debug, Clone)]
pub struct DenseSolution<S> {
    /// `t` at `s = 0`.
    pub t_start: f64,
    /// `+1` (forward in time) or `−1` (backward).
    pub direction: f64,
    /// Accepted steps, in increasing `s`.
    pub steps: Vec<DenseStep<S>>,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
    /// How it ended.
    pub outcome: IntegrationOutcome,
    /// The initial state.
    pub y0: S,
}

impl<S: OdeState> DenseSolution<S> {
    /// Index of the step containing `s`, starting the search from `hint`.
    #[inline]
    pub fn locate(&self, s: f64, hint: usize) -> usize {
        let n = self.steps.len();
        if n == 0 {
            return 0;
        }
        let mut i = hint.min(n - 1);
        // Walk a few steps from the hint (monotone sampling), else bisect.
        for _ in 0..4 {
            let st = &self.steps[i];
            if s < st.s0 {
                if i == 0 {
                    return 0;
                }
                i -= 1;
            } else if s > st.s0 + st.h {
                if i + 1 >= n {
                    return n - 1;
                }
                i += 1;
            } else {
                return i;
            }
        }
        let p = self.steps.partition_point(|st| st.s0 + st.h < s);
        p.min(n - 1)
    }

    /// The state at time `t` (clamped to the covered interval), with a search hint; returns the step
    /// index used as the next hint.
    #[inline(always)]
    pub fn eval_t(&self, t: f64, hint: usize) -> (S, usize) {
        if self.steps.is_empty() {
            return (self.y0, 0);
        }
        let s = (self.direction * (t - self.t_start)).max(0.0);
        let i = self.locate(s, hint);
        let st = &self.steps[i];
        let theta = ((s - st.s0) / st.h).clamp(0.0, 1.0);
        (st.eval(theta), i)
    }

    /// The state at the end of the covered interval.
    pub fn final_state(&self) -> S {
        self.steps.last().map(|s| s.end()).unwrap_or(self.y0)
    }
}

/// Integrates `dy/dt = f(t, t_ref, y)` from `t_start` over `length` seconds in `direction` (`±1`),
/// stopping at every breakpoint (given in `t`).
pub fn integrate<S, F>(
    mut f: F,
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
    // Segment boundaries in s.
    let mut cuts: Vec<f64> = breakpoints
        .iter()
        .map(|&b| direction * (b - t_start))
        .filter(|&s| s > 0.0 && s < length)
        .collect();
    cuts.sort_by(|a, b| a.total_cmp(b));
    cuts.push(length);

    let mut sol = DenseSolution {
        t_start,
        direction,
        steps: Vec::new(),
        rejected: 0,
        rhs_evals: 0,
        outcome: IntegrationOutcome::Completed,
        y0,
    };
    let est = match control {
        StepControl::Adaptive { .. } => (length / 1e-2).min(1e5) as usize,
        StepControl::Fixed { h } => ((length / h).ceil() as usize).min(1 << 22),
    };
    sol.steps.reserve(est + cuts.len());

    let mut g = |s: f64, s_ref: f64, y: &S| -> S {
        let mut d = f(t_start + direction * s, t_start + direction * s_ref, y);
        if direction < 0.0 {
            let z = d;
            d = S::zero();
            d.axpy(-1.0, &z);
        }
        d
    };

    let mut y = y0;
    let mut s = 0.0;
    let mut h_prev: Option<f64> = None;
    for &s_end in &cuts {
        let seg = s_end - s;
        if seg <= 0.0 {
            continue;
        }
        let s_ref = s + 0.5 * seg;
        let mut k1 = g(s, s_ref, &y);
        sol.rhs_evals += 1;
        let (mut h, fixed) = match control {
            StepControl::Fixed { h } => {
                let n = (seg / h).ceil().max(1.0);
                (seg / n, true)
            }
            StepControl::Adaptive { rtol, atol, .. } => {
                let h0 = match h_prev {
                    Some(hp) => hp,
                    None => initial_step(
                        &mut g,
                        s,
                        s_ref,
                        &y,
                        &k1,
                        seg,
                        *rtol,
                        *atol,
                        &mut sol.rhs_evals,
                    ),
                };
                (h0.min(seg), false)
            }
        };
        let (rtol, atol, safety, fac_min, fac_max) = match control {
            StepControl::Adaptive { rtol, atol, .. } => (*rtol, *atol, 0.9, 0.2, 10.0),
            StepControl::Fixed { .. } => (1.0, 1.0, 0.9, 0.2, 10.0),
        };
        let mut last_rejected = false;
        loop {
            if sol.steps.len() >= max_steps {
                sol.outcome = IntegrationOutcome::MaxSteps;
                return sol;
            }
            let remaining = s_end - s;
            let mut is_last = false;
            if h >= remaining * (1.0 - 1e-12) {
                h = remaining;
                is_last = true;
            }
            if h <= 1e-14 * s.abs().max(1.0) {
                sol.outcome = IntegrationOutcome::StepTooSmall;
                return sol;
            }
            // Stages.
            let k2 = g(s + C2 * h, s_ref, &S::lincomb(&y, [h * A21], [&k1]));
            let k3 = g(
                s + C3 * h,
                s_ref,
                &S::lincomb(&y, [h * A31, h * A32], [&k1, &k2]),
            );
            let k4 = g(
                s + C4 * h,
                s_ref,
                &S::lincomb(&y, [h * A41, h * A42, h * A43], [&k1, &k2, &k3]),
            );
            let k5 = g(
                s + C5 * h,
                s_ref,
                &S::lincomb(
                    &y,
                    [h * A51, h * A52, h * A53, h * A54],
                    [&k1, &k2, &k3, &k4],
                ),
            );
            let s_new = if is_last { s_end } else { s + h };
            let k6 = g(
                s_new,
                s_ref,
                &S::lincomb(
                    &y,
                    [h * A61, h * A62, h * A63, h * A64, h * A65],
                    [&k1, &k2, &k3, &k4, &k5],
                ),
            );
            let mut y1 = S::lincomb(
                &y,
                [h * A71, h * A73, h * A74, h * A75, h * A76],
                [&k1, &k3, &k4, &k5, &k6],
            );
            y1.project();
            let k7 = g(s_new, s_ref, &y1);
            sol.rhs_evals += 6;

            let err = if fixed {
                0.0
            } else {
                let e = S::lincomb(
                    &S::zero(),
                    [h * E1, h * E3, h * E4, h * E5, h * E6, h * E7],
                    [&k1, &k3, &k4, &k5, &k6, &k7],
                );
                let (sq, n) = S::err_sq(&e, &y, &y1, atol, rtol);
                (sq / n as f64).sqrt()
            };
            if !y1.is_finite() || !err.is_finite() {
                if fixed || h < 1e-12 * seg {
                    sol.outcome = IntegrationOutcome::NonFinite;
                    return sol;
                }
                h *= 0.1;
                sol.rejected += 1;
                last_rejected = true;
                continue;
            }
            if err <= 1.0 || fixed {
                // Dense output coefficients.
                let ydiff = S::lincomb(&y1, [-1.0], [&y]);
                let bspl = S::lincomb(&S::zero(), [h, -1.0], [&k1, &ydiff]);
                let r4 = S::lincomb(&ydiff, [-h, -1.0], [&k7, &bspl]);
                let r5 = S::lincomb(
                    &S::zero(),
                    [h * D1, h * D3, h * D4, h * D5, h * D6, h * D7],
                    [&k1, &k3, &k4, &k5, &k6, &k7],
                );
                sol.steps.push(DenseStep {
                    s0: s,
                    h: s_new - s,
                    r: [y, ydiff, bspl, r4, r5],
                });
                y = y1;
                k1 = k7;
                s = s_new;
                if !fixed {
                    let mut fac = safety * err.max(1e-10).powf(-0.2);
                    fac = fac.clamp(fac_min, if last_rejected { 1.0 } else { fac_max });
                    h_prev = Some(h * fac);
                    h *= fac;
                }
                last_rejected = false;
                if is_last {
                    break;
                }
            } else {
                let fac = (safety * err.powf(-0.2)).max(fac_min);
                h *= fac;
                sol.rejected += 1;
                last_rejected = true;
            }
        }
        // At a breakpoint the right-hand side may jump: k1 is recomputed for the next segment.
    }
    sol
}

/// Hairer's starting-step heuristic (`HINIT`).
fn initial_step<S, G>(
    g: &mut G,
    s: f64,
    s_ref: f64,
    y: &S,
    f0: &S,
    seg: f64,
    rtol: f64,
    atol: f64,
    evals: &mut usize,
) -> f64
where
    S: OdeState,
    G: FnMut(f64, f64, &S) -> S,
{
    let norm = |v: &S, y: &S| {
        let (sq, n) = S::err_sq(v, y, y, atol, rtol);
        (sq / n as f64).sqrt()
    };
    let d0 = norm(y, y);
    let d1 = norm(f0, y);
    let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h0 = h0.min(seg);
    let mut y1 = *y;
    y1.axpy(h0, f0);
    let f1 = g(s + h0, s_ref, &y1);
    *evals += 1;
    let mut df = f1;
    df.axpy(-1.0, f0);
    let d2 = norm(&df, y) / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(0.2)
    };
    (100.0 * h0).min(h1).min(seg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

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
}
