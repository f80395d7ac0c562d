//! One Dormand–Prince 5(4) step and its 4th-order dense output (Hairer, Nørsett & Wanner,
//! *Solving ODEs I*, §II.5 and §II.6, code `DOPRI5`), on fixed-size states: the state trait, the
//! coefficients, the stages of a trial step, its error estimate and the dense-output coefficients.
//! The step-size control around it is in `integrator.rs`.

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
    /// [`OdeState::combine5`] written into `out` (the same bits; no temporary to copy from).
    #[inline(always)]
    fn combine5_into(r: &[Self; 5], c: &[f64; 5], out: &mut Self) {
        *out = Self::combine5(r, c);
    }
    /// `base + Σ_j c_j k_j` in one pass.
    fn lincomb<const K: usize>(base: &Self, c: [f64; K], k: [&Self; K]) -> Self;
}

impl<const N: usize> OdeState for nalgebra::SVector<f64, N> {
    fn zero() -> Self {
        Self::zeros()
    }
    #[inline(always)]
    fn axpy(&mut self, a: f64, x: &Self) {
        for i in 0..N {
            self[i] += a * x[i];
        }
    }
    #[inline(always)]
    fn err_sq(e: &Self, y0: &Self, y1: &Self, atol: f64, rtol: f64) -> (f64, usize) {
        let mut s = 0.0;
        for i in 0..N {
            let sc = atol + rtol * y0[i].abs().max(y1[i].abs());
            s += (e[i] / sc).powi(2);
        }
        (s, N)
    }
    fn is_finite(&self) -> bool {
        self.as_slice().iter().all(|x| x.is_finite())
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

/// [`OdeState::lincomb`] through the runtime target-feature dispatch (`hrc_model::simd::dispatch`;
/// the same bits on every arch): in the baseline build the stage combinations of the 42-number
/// sweep state were 1.2 M of the paper plan's 8.2 M instructions (docs/BENCHMARKS.md).
#[inline(always)]
fn lincomb<S: OdeState, const K: usize>(base: &S, c: [f64; K], k: [&S; K]) -> S {
    hrc_model::simd::dispatch(Lincomb { base, c, k })
}

struct Lincomb<'a, S, const K: usize> {
    base: &'a S,
    c: [f64; K],
    k: [&'a S; K],
}

impl<S: OdeState, const K: usize> pulp::WithSimd for Lincomb<'_, S, K> {
    type Output = S;
    #[inline(always)]
    fn with_simd<V: pulp::Simd>(self, _: V) -> S {
        S::lincomb(self.base, self.c, self.k)
    }
}

/// [`Trial::error`] as an operation of the runtime dispatch.
struct ErrorNorm<'a, S> {
    trial: &'a Trial<S>,
    h: f64,
    y: &'a S,
    k1: &'a S,
    tol: (f64, f64),
}

impl<S: OdeState> pulp::WithSimd for ErrorNorm<'_, S> {
    type Output = f64;
    #[inline(always)]
    fn with_simd<V: pulp::Simd>(self, _: V) -> f64 {
        let (tr, h) = (self.trial, self.h);
        let e = S::lincomb(
            &S::zero(),
            [h * E1, h * E3, h * E4, h * E5, h * E6, h * E7],
            [self.k1, &tr.k3, &tr.k4, &tr.k5, &tr.k6, &tr.k7],
        );
        let (sq, n) = S::err_sq(&e, self.y, &tr.y1, self.tol.0, self.tol.1);
        (sq / n as f64).sqrt()
    }
}

/// One accepted step with its dense-output polynomial, in the integration variable `s`.
#[derive(Debug, Clone, Copy)]
pub struct DenseStep<S> {
    /// Start of the step.
    pub s0: f64,
    /// Step length (> 0).
    pub h: f64,
    pub(crate) r: [S; 5],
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

    /// [`DenseStep::eval`] written into `out` (the same bits).
    #[inline(always)]
    pub fn eval_into(&self, theta: f64, out: &mut S) {
        let t1 = 1.0 - theta;
        let a = theta * t1;
        S::combine5_into(&self.r, &[1.0, theta, a, a * theta, a * a], out)
    }

    /// The state at the end of the step.
    pub fn end(&self) -> S {
        let mut y = self.r[0];
        y.axpy(1.0, &self.r[1]);
        y
    }
}

/// The trial of one Dormand–Prince step from `(s, y)` of length `h` ending at `s_new`: the
/// 5th-order solution `y1` and the stages needed for the error estimate and the dense output.
pub(crate) struct Trial<S> {
    pub(crate) y1: S,
    k3: S,
    k4: S,
    k5: S,
    k6: S,
    pub(crate) k7: S,
}

/// Evaluates the stages 2–7 of a Dormand–Prince step (six right-hand-side evaluations).
#[inline(always)]
pub(crate) fn trial<S, G>(
    g: &mut G,
    s: f64,
    s_new: f64,
    s_ref: f64,
    h: f64,
    y: &S,
    k1: &S,
) -> Trial<S>
where
    S: OdeState,
    G: FnMut(f64, f64, &S) -> S,
{
    let k2 = g(s + C2 * h, s_ref, &lincomb(y, [h * A21], [k1]));
    let k3 = g(
        s + C3 * h,
        s_ref,
        &lincomb(y, [h * A31, h * A32], [k1, &k2]),
    );
    let k4 = g(
        s + C4 * h,
        s_ref,
        &lincomb(y, [h * A41, h * A42, h * A43], [k1, &k2, &k3]),
    );
    let k5 = g(
        s + C5 * h,
        s_ref,
        &lincomb(y, [h * A51, h * A52, h * A53, h * A54], [k1, &k2, &k3, &k4]),
    );
    let k6 = g(
        s_new,
        s_ref,
        &lincomb(
            y,
            [h * A61, h * A62, h * A63, h * A64, h * A65],
            [k1, &k2, &k3, &k4, &k5],
        ),
    );
    let mut y1 = lincomb(
        y,
        [h * A71, h * A73, h * A74, h * A75, h * A76],
        [k1, &k3, &k4, &k5, &k6],
    );
    y1.project();
    let k7 = g(s_new, s_ref, &y1);
    Trial {
        y1,
        k3,
        k4,
        k5,
        k6,
        k7,
    }
}

impl<S: OdeState> Trial<S> {
    /// The weighted RMS norm of the embedded 4th-order error estimate.
    /// Runs through the runtime dispatch (`hrc_model::simd`; 1.7 % fewer instructions for the paper
    /// plan than in the baseline build).
    #[inline(always)]
    pub(crate) fn error(&self, h: f64, y: &S, k1: &S, atol: f64, rtol: f64) -> f64 {
        hrc_model::simd::dispatch(ErrorNorm {
            trial: self,
            h,
            y,
            k1,
            tol: (atol, rtol),
        })
    }

    /// The accepted step from `(s0, y)` with its dense-output coefficients (Hairer's `CONTD5` data).
    #[inline(always)]
    pub(crate) fn dense(&self, s0: f64, step: f64, h: f64, y: &S, k1: &S) -> DenseStep<S> {
        let ydiff = lincomb(&self.y1, [-1.0], [y]);
        let bspl = lincomb(&S::zero(), [h, -1.0], [k1, &ydiff]);
        let r4 = lincomb(&ydiff, [-h, -1.0], [&self.k7, &bspl]);
        let r5 = lincomb(
            &S::zero(),
            [h * D1, h * D3, h * D4, h * D5, h * D6, h * D7],
            [k1, &self.k3, &self.k4, &self.k5, &self.k6, &self.k7],
        );
        DenseStep {
            s0,
            h: step,
            r: [*y, ydiff, bspl, r4, r5],
        }
    }
}
