//! The corrected inverse differential Riccati equation (iDRE) and its vector companion, for fixed and
//! free boundary components.
//!
//! Pontryagin's principle for `Ẋ = AX + Bu`, cost `½∫(XᵀQX + 2XᵀSu + uᵀRu)` gives
//! `u = −R⁻¹(Bᵀλ + SᵀX)` and the Hamiltonian system
//!
//! ```text
//!   Ẋ =  Ã X − G λ,      Ã = A − B R⁻¹ Sᵀ,   G = B R⁻¹ Bᵀ,
//!   λ̇ = −Q̃ X − Ãᵀ λ,     Q̃ = Q − S R⁻¹ Sᵀ.
//! ```
//!
//! The sweep `X = P λ + V` turns it into (paper eqs. `P` and `V`, with the paper's typo corrected:
//! the last term of eq. `P` is `−B R⁻¹ Bᵀ`, not `−P B R⁻¹ Bᵀ P`)
//!
//! ```text
//!   Ṗ = Ã P + P Ãᵀ + P Q̃ P − G,      V̇ = (Ã + P Q̃) V.
//! ```
//!
//! A component `i` that is free at the pinned end (`λ_i = 0` there instead of `X_i` given) is handled by
//! the symplectic swap `(X_i, λ_i) → (λ_i, −X_i)`: in the swapped coordinates `z = (y, w)` the boundary
//! relation is again `y = Π w + ν` with `Π = 0` at the pinned end, and with the blocks `H_yy, H_yw, H_wy,
//! H_ww` of the transformed Hamiltonian matrix
//!
//! ```text
//!   Π̇ = H_yy Π + H_yw − Π H_wy Π − Π H_ww,      ν̇ = (H_yy − Π H_wy) ν.
//! ```
//!
//! With no free component this is exactly the equation above. `Π` stays symmetric (the swap is
//! symplectic), which the integrator enforces after every step.

use hrc_model::linalg::{cond1, norm1, Lu};
use hrc_model::Coefficients;
use nalgebra::{SMatrix, SVector};

use crate::integrator::OdeState;
use crate::products::{mul, mul_vec, tr_mul_vec};

/// The sweep variables `(Π, ν)` of the relation `y = Π w + ν`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepState<const N: usize> {
    /// `Π` (the paper's `P`), `N×N`, symmetric.
    pub p: SMatrix<f64, N, N>,
    /// `ν` (the paper's `V`), `N`.
    pub v: SVector<f64, N>,
}

impl<const N: usize> OdeState for SweepState<N> {
    fn zero() -> Self {
        Self {
            p: SMatrix::zeros(),
            v: SVector::zeros(),
        }
    }
    #[inline(always)]
    fn axpy(&mut self, a: f64, x: &Self) {
        for (d, s) in self.p.iter_mut().zip(x.p.iter()) {
            *d += a * s;
        }
        for (d, s) in self.v.iter_mut().zip(x.v.iter()) {
            *d += a * s;
        }
    }
    #[inline(always)]
    fn err_sq(e: &Self, y0: &Self, y1: &Self, atol: f64, rtol: f64) -> (f64, usize) {
        let mut s = 0.0;
        for i in 0..N * N {
            let sc = atol + rtol * y0.p[i].abs().max(y1.p[i].abs());
            s += (e.p[i] / sc).powi(2);
        }
        for i in 0..N {
            let sc = atol + rtol * y0.v[i].abs().max(y1.v[i].abs());
            s += (e.v[i] / sc).powi(2);
        }
        (s, N * N + N)
    }
    fn is_finite(&self) -> bool {
        self.p.as_slice().iter().all(|x| x.is_finite())
            && self.v.as_slice().iter().all(|x| x.is_finite())
    }
    #[inline(always)]
    fn lincomb<const K: usize>(base: &Self, c: [f64; K], k: [&Self; K]) -> Self {
        let mut out = *base;
        for (i, o) in out.p.as_mut_slice().iter_mut().enumerate() {
            let mut acc = *o;
            for j in 0..K {
                acc += c[j] * k[j].p[i];
            }
            *o = acc;
        }
        for (i, o) in out.v.as_mut_slice().iter_mut().enumerate() {
            let mut acc = *o;
            for j in 0..K {
                acc += c[j] * k[j].v[i];
            }
            *o = acc;
        }
        out
    }
    #[inline(always)]
    fn combine5(r: &[Self; 5], c: &[f64; 5]) -> Self {
        // Any initial value serves (`combine5_into` writes every entry): a copy of r0, no zero fill.
        let mut out = r[0];
        Self::combine5_into(r, c, &mut out);
        out
    }
    #[inline(always)]
    fn combine5_into(r: &[Self; 5], c: &[f64; 5], out: &mut Self) {
        let [r0, r1, r2, r3, r4] = r;
        for (k, o) in out.p.as_mut_slice().iter_mut().enumerate() {
            *o = c[0] * r0.p[k] + c[1] * r1.p[k] + c[2] * r2.p[k] + c[3] * r3.p[k] + c[4] * r4.p[k];
        }
        for (k, o) in out.v.as_mut_slice().iter_mut().enumerate() {
            *o = c[0] * r0.v[k] + c[1] * r1.v[k] + c[2] * r2.v[k] + c[3] * r3.v[k] + c[4] * r4.v[k];
        }
    }
    #[inline]
    fn project(&mut self) {
        for i in 0..N {
            for j in (i + 1)..N {
                let m = 0.5 * (self.p[(i, j)] + self.p[(j, i)]);
                self.p[(i, j)] = m;
                self.p[(j, i)] = m;
            }
        }
    }
}

/// The Hamiltonian data at one instant, derived from [`Coefficients`].
#[derive(Debug, Clone, Copy)]
#[allow(non_snake_case)]
pub struct Hamiltonian<const N: usize, const M: usize> {
    /// `Ã = A − B R⁻¹ Sᵀ`.
    pub At: SMatrix<f64, N, N>,
    /// `G = B R⁻¹ Bᵀ`.
    pub G: SMatrix<f64, N, N>,
    /// `Q̃ = Q − S R⁻¹ Sᵀ`.
    pub Qt: SMatrix<f64, N, N>,
    /// `R⁻¹`.
    pub Rinv: SMatrix<f64, M, M>,
    /// `B`.
    pub B: SMatrix<f64, N, M>,
    /// `S`.
    pub S: SMatrix<f64, N, M>,
    /// `Q` (for the cost integrand).
    pub Q: SMatrix<f64, N, N>,
    /// `R` (for the cost integrand).
    pub R: SMatrix<f64, M, M>,
}

impl<const N: usize, const M: usize> Hamiltonian<N, M> {
    /// Builds the Hamiltonian data. `R` is positive definite after validation; a singular `R` yields
    /// non-finite values, which the integrator reports as a status.
    #[allow(non_snake_case)]
    pub fn new(c: &Coefficients<N, M>) -> Self {
        let Rinv = Lu::new(c.R)
            .map(|lu| lu.inverse())
            .unwrap_or(SMatrix::from_element(f64::NAN));
        let BRinv = c.B * Rinv;
        let G = BRinv * c.B.transpose();
        // Without a cross term (the common case) Ã = A and Q̃ = Q.
        let (At, Qt) = if c.S.iter().all(|&v| v == 0.0) {
            (c.A, c.Q)
        } else {
            let RinvSt = Rinv * c.S.transpose();
            (c.A - c.B * RinvSt, c.Q - c.S * RinvSt)
        };
        Self {
            At,
            G,
            Qt,
            Rinv,
            B: c.B,
            S: c.S,
            Q: c.Q,
            R: c.R,
        }
    }

    /// The optimal input `u = −R⁻¹ (Bᵀ λ + Sᵀ X)`.
    #[inline]
    pub fn input(&self, x: &SVector<f64, N>, lambda: &SVector<f64, N>) -> SVector<f64, M> {
        -(self.Rinv * (self.B.transpose() * lambda + self.S.transpose() * x))
    }

    /// Entry `(r, c)` of the Hamiltonian matrix `H = [[Ã, −G], [−Q̃, −Ãᵀ]]` (`2N×2N`).
    #[inline]
    fn h(&self, r: usize, c: usize) -> f64 {
        match (r < N, c < N) {
            (true, true) => self.At[(r, c)],
            (true, false) => -self.G[(r, c - N)],
            (false, true) => -self.Qt[(r - N, c)],
            (false, false) => -self.At[(c - N, r - N)],
        }
    }

    /// The blocks `(H_yy, H_yw, H_wy, H_ww)` in the swapped coordinates of `mask`.
    pub fn blocks(&self, mask: &[bool; N]) -> [SMatrix<f64, N, N>; 4] {
        // y_i = X_i (fixed) or λ_i (free); w_i = λ_i (fixed) or −X_i (free).
        let py = |i: usize| if mask[i] { (N + i, 1.0) } else { (i, 1.0) };
        let pw = |i: usize| if mask[i] { (i, -1.0) } else { (N + i, 1.0) };
        let mut out = [SMatrix::<f64, N, N>::zeros(); 4];
        for a in 0..N {
            for b in 0..N {
                let (ya, sya) = py(a);
                let (yb, syb) = py(b);
                let (wa, swa) = pw(a);
                let (wb, swb) = pw(b);
                out[0][(a, b)] = sya * syb * self.h(ya, yb);
                out[1][(a, b)] = sya * swb * self.h(ya, wb);
                out[2][(a, b)] = swa * syb * self.h(wa, yb);
                out[3][(a, b)] = swa * swb * self.h(wa, wb);
            }
        }
        out
    }
}

/// Right-hand side of the sweep in time `t` (the integrator flips the sign for backward sweeps).
#[inline(always)]
pub fn sweep_rhs<const N: usize, const M: usize>(
    h: &Hamiltonian<N, M>,
    blocks: Option<&[SMatrix<f64, N, N>; 4]>,
    st: &SweepState<N>,
) -> SweepState<N> {
    match blocks {
        None => {
            // Ṗ = ÃP + PÃᵀ + PQ̃P − G, V̇ = (Ã + PQ̃)V, using the symmetry of P.
            // The products inline (`products.rs`); the sums as nalgebra's operators do them.
            let ap = mul(&h.At, &st.p);
            let pq = mul(&st.p, &h.Qt);
            let pqp = mul(&pq, &st.p);
            let mut p = pqp;
            for c in 0..N {
                for r in 0..N {
                    p[(r, c)] = ap[(r, c)] + ap[(c, r)] + pqp[(r, c)] - h.G[(r, c)];
                }
            }
            let v = mul_vec(&h.At, &st.v) + mul_vec(&pq, &st.v);
            SweepState { p, v }
        }
        Some([hyy, hyw, hwy, hww]) => {
            let phwy = mul(&st.p, hwy);
            let p = mul(hyy, &st.p) + hyw - mul(&phwy, &st.p) - mul(&st.p, hww);
            let v = mul_vec(hyy, &st.v) - mul_vec(&phwy, &st.v);
            SweepState { p, v }
        }
    }
}

/// The costate-like variable `w` of a sweep, integrated from the unpinned end, together with the pinned
/// variable `y` as a quadrature. Without free components `w = λ` and `y = X`.
///
/// `y` is not fed back into any derivative (they use `Π w + ν` from the sweep), so integrating it adds no
/// instability; it gives the state a dense output of its own, so sampling the plan costs two
/// `N`-vector interpolations instead of an `N×N` one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostatePair<const N: usize> {
    /// `w` (the costate `λ` when no component is free).
    pub w: SVector<f64, N>,
    /// `y` (the state `X` when no component is free).
    pub y: SVector<f64, N>,
}

impl<const N: usize> OdeState for CostatePair<N> {
    fn zero() -> Self {
        Self {
            w: SVector::zeros(),
            y: SVector::zeros(),
        }
    }
    #[inline(always)]
    fn axpy(&mut self, a: f64, x: &Self) {
        <SVector<f64, N> as OdeState>::axpy(&mut self.w, a, &x.w);
        <SVector<f64, N> as OdeState>::axpy(&mut self.y, a, &x.y);
    }
    #[inline(always)]
    fn err_sq(e: &Self, y0: &Self, y1: &Self, atol: f64, rtol: f64) -> (f64, usize) {
        // Only `w` drives the dynamics; `y` is a quadrature along the same steps.
        <SVector<f64, N> as OdeState>::err_sq(&e.w, &y0.w, &y1.w, atol, rtol)
    }
    fn is_finite(&self) -> bool {
        self.w.as_slice().iter().all(|x| x.is_finite())
            && self.y.as_slice().iter().all(|x| x.is_finite())
    }
    #[inline(always)]
    fn combine5(r: &[Self; 5], c: &[f64; 5]) -> Self {
        let w = [r[0].w, r[1].w, r[2].w, r[3].w, r[4].w];
        let y = [r[0].y, r[1].y, r[2].y, r[3].y, r[4].y];
        Self {
            w: <SVector<f64, N> as OdeState>::combine5(&w, c),
            y: <SVector<f64, N> as OdeState>::combine5(&y, c),
        }
    }
    #[inline(always)]
    fn lincomb<const K: usize>(base: &Self, c: [f64; K], k: [&Self; K]) -> Self {
        Self {
            w: <SVector<f64, N> as OdeState>::lincomb(&base.w, c, k.map(|x| &x.w)),
            y: <SVector<f64, N> as OdeState>::lincomb(&base.y, c, k.map(|x| &x.y)),
        }
    }
}

/// Right-hand side of [`CostatePair`] along a sweep: `ẇ = H_wy ŷ + H_ww w` and `ẏ = H_yy ŷ + H_yw w`,
/// with `ŷ = Π w + ν` from the sweep. Without free components `w = λ`, `ŷ = X = P λ + V`, and this is
/// `λ̇ = −Q̃ X − Ãᵀ λ`, `Ẋ = Ã X − G λ`.
#[inline(always)]
pub fn costate_rhs<const N: usize, const M: usize>(
    h: &Hamiltonian<N, M>,
    blocks: Option<&[SMatrix<f64, N, N>; 4]>,
    st: &SweepState<N>,
    z: &CostatePair<N>,
) -> CostatePair<N> {
    let yhat = mul_vec(&st.p, &z.w) + st.v;
    match blocks {
        None => CostatePair {
            w: -mul_vec(&h.Qt, &yhat) - tr_mul_vec(&h.At, &z.w),
            y: mul_vec(&h.At, &yhat) - mul_vec(&h.G, &z.w),
        },
        Some([hyy, hyw, hwy, hww]) => CostatePair {
            w: mul_vec(hwy, &yhat) + mul_vec(hww, &z.w),
            y: mul_vec(hyy, &yhat) + mul_vec(hyw, &z.w),
        },
    }
}

/// Maps swapped coordinates `(y, w)` back to `(X, λ)`.
#[inline]
pub fn unswap<const N: usize>(
    mask: &[bool; N],
    y: &SVector<f64, N>,
    w: &SVector<f64, N>,
) -> (SVector<f64, N>, SVector<f64, N>) {
    let mut x = SVector::zeros();
    let mut l = SVector::zeros();
    for i in 0..N {
        if mask[i] {
            l[i] = y[i];
            x[i] = -w[i];
        } else {
            x[i] = y[i];
            l[i] = w[i];
        }
    }
    (x, l)
}

/// Maps `(X, λ)` to swapped coordinates `(y, w)`.
#[inline]
pub fn swap<const N: usize>(
    mask: &[bool; N],
    x: &SVector<f64, N>,
    l: &SVector<f64, N>,
) -> (SVector<f64, N>, SVector<f64, N>) {
    let mut y = SVector::zeros();
    let mut w = SVector::zeros();
    for i in 0..N {
        if mask[i] {
            y[i] = l[i];
            w[i] = -x[i];
        } else {
            y[i] = x[i];
            w[i] = l[i];
        }
    }
    (y, w)
}

/// The linear system `(Y − Π W) λ = Π w0 + ν − y0` for the costate at one instant, from the pinned-end
/// relation `y = Π w + ν` (swapped by `mask`) and `X = Pₓ λ + vₓ`, where `y = Y λ + y0`, `w = W λ + w0`.
#[inline(always)]
fn lambda_system<const N: usize>(
    pi: &SMatrix<f64, N, N>,
    nu: &SVector<f64, N>,
    mask: &[bool; N],
    px: &SMatrix<f64, N, N>,
    vx: &SVector<f64, N>,
) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
    (lambda_matrix(pi, mask, px), lambda_rhs(pi, nu, mask, vx))
}

/// The matrix `Y − Π W` of [`lambda_system`] (`Pₓ − Π` without a free component): it does not
/// depend on `ν`, `vₓ`, so one factorization serves every state at one instant.
#[inline(always)]
pub(crate) fn lambda_matrix<const N: usize>(
    pi: &SMatrix<f64, N, N>,
    mask: &[bool; N],
    px: &SMatrix<f64, N, N>,
) -> SMatrix<f64, N, N> {
    if !mask.iter().any(|&m| m) {
        // No free component: (Pₓ − Π) λ = ν − vₓ.
        return px - pi;
    }
    let mut ymat = SMatrix::<f64, N, N>::zeros();
    let mut wmat = SMatrix::<f64, N, N>::zeros();
    for i in 0..N {
        if mask[i] {
            ymat[(i, i)] = 1.0;
            for j in 0..N {
                wmat[(i, j)] = -px[(i, j)];
            }
        } else {
            for j in 0..N {
                ymat[(i, j)] = px[(i, j)];
            }
            wmat[(i, i)] = 1.0;
        }
    }
    ymat - pi * wmat
}

/// [`lambda_matrix`] with `Pₓ = 0` (the feedback law's matrix), bit for bit, without the
/// `N × N × N` product `Π W` when there is a free component. Then `W` holds `1` at `(j, j)` for
/// each fixed `j`, and zeros of either sign elsewhere, so a finite `Π` gives
/// `(Π W)_{ij} = Π_{ij}` (plus zeros, which change no nonzero sum) for a fixed `j` and a zero for
/// a free `j`; and `Y` is `1` at `(j, j)` for each free `j`, else `+0`. Subtracting from `+0` turns
/// a zero of either sign into `+0`, so the entry is `0 − Π_{ij}` for a fixed column `j`, and
/// `1` or `+0` for a free one. A non-finite `Π` (its products by zero are NaN) takes the product.
#[inline(always)]
pub(crate) fn feedback_matrix<const N: usize>(
    pi: &SMatrix<f64, N, N>,
    mask: &[bool; N],
) -> SMatrix<f64, N, N> {
    if mask.iter().any(|&m| m) {
        feedback_matrix_free(pi, mask)
    } else {
        lambda_matrix(pi, mask, &SMatrix::zeros())
    }
}

/// [`feedback_matrix`] with a free component. Inlined, so that it runs in the tick's AVX2 copy
/// (out of line it ran in the baseline build: 1 500 instructions a Panda tick more; it was out of
/// line while its code made the planar tick 2 % dearer, which it no longer does).
#[inline(always)]
fn feedback_matrix_free<const N: usize>(
    pi: &SMatrix<f64, N, N>,
    mask: &[bool; N],
) -> SMatrix<f64, N, N> {
    // On the slice (nalgebra's matrix iterator costs about 15 instructions an entry here), and
    // without an early exit, so that it vectorizes (finite is the common case).
    if !pi.as_slice().iter().fold(true, |ok, v| ok & v.is_finite()) {
        return lambda_matrix(pi, mask, &SMatrix::zeros());
    }
    let mut out = SMatrix::<f64, N, N>::zeros();
    for (j, free) in mask.iter().enumerate() {
        if *free {
            out[(j, j)] = 1.0;
        } else {
            for i in 0..N {
                out[(i, j)] = 0.0 - pi[(i, j)];
            }
        }
    }
    out
}

/// The right-hand side `Π w0 + ν − y0` of [`lambda_system`] (`ν − vₓ` without a free component).
#[inline(always)]
pub(crate) fn lambda_rhs<const N: usize>(
    pi: &SMatrix<f64, N, N>,
    nu: &SVector<f64, N>,
    mask: &[bool; N],
    vx: &SVector<f64, N>,
) -> SVector<f64, N> {
    if !mask.iter().any(|&m| m) {
        return nu - vx;
    }
    let mut y0 = SVector::<f64, N>::zeros();
    let mut w0 = SVector::<f64, N>::zeros();
    for i in 0..N {
        if mask[i] {
            w0[i] = -vx[i];
        } else {
            y0[i] = vx[i];
        }
    }
    pi * w0 + nu - y0
}

/// Solves for the costate `λ` at one instant from two relations: the pinned-end relation
/// `y = Π w + ν` (swapped by `mask`) and `X = Pₓ λ + vₓ`.
///
/// `(Pₓ, vₓ)` is the forward sweep `(P_f, V_f)` in the two-sweep identity
/// `λ = (P_f − P_b)⁻¹ (V_b − V_f)`, or `(0, X)` for a known state (the feedback law). Returns `λ` and,
/// when `want_cond`, the 1-norm condition number of the system matrix; `None` when it is singular.
#[inline(always)]
pub fn solve_lambda<const N: usize>(
    pi: &SMatrix<f64, N, N>,
    nu: &SVector<f64, N>,
    mask: &[bool; N],
    px: &SMatrix<f64, N, N>,
    vx: &SVector<f64, N>,
    want_cond: bool,
) -> Option<(SVector<f64, N>, f64)> {
    let (a, rhs) = lambda_system(pi, nu, mask, px, vx);
    let lu = Lu::new(a)?;
    let lambda = lu.solve(&rhs);
    let cond = if want_cond {
        norm1(&a) * lu.inverse_norm1()
    } else {
        0.0
    };
    if lambda.as_slice().iter().all(|x| x.is_finite()) {
        Some((lambda, cond))
    } else {
        None
    }
}

/// Condition number of the system matrix of [`solve_lambda`] (for statistics).
pub fn lambda_condition<const N: usize>(
    pi: &SMatrix<f64, N, N>,
    mask: &[bool; N],
    px: &SMatrix<f64, N, N>,
) -> f64 {
    cond1(&lambda_system(pi, &SVector::zeros(), mask, px, &SVector::zeros()).0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `feedback_matrix` is `lambda_matrix` with `Pₓ = 0` bit for bit: every mask of a 6-state
    /// system and a spread of 9-state ones, on matrices with zeros of both signs, tiny and huge
    /// entries, and non-finite ones (which take the product).
    #[test]
    fn the_feedback_matrix_is_lambda_matrix_at_zero_px_bit_for_bit() {
        fn check<const N: usize>(masks: impl Iterator<Item = u32>, seed: u64) -> usize {
            let mut x = seed;
            let mut next = move || {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                x
            };
            let mut cases = 0;
            for m in masks {
                let mask: [bool; N] = std::array::from_fn(|i| m >> i & 1 == 1);
                for case in 0..20 {
                    let pi = SMatrix::<f64, N, N>::from_fn(|_, _| {
                        let r = next();
                        let v = (r >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                        match r % 8 {
                            0 => 0.0,
                            1 => -0.0,
                            2 => v * 1e-300,
                            3 => v * 1e300,
                            4 if case == 19 => f64::NAN,
                            5 if case == 18 => f64::NEG_INFINITY,
                            _ => v,
                        }
                    });
                    let bits = |a: &SMatrix<f64, N, N>| a.map(f64::to_bits);
                    let want = lambda_matrix(&pi, &mask, &SMatrix::zeros());
                    assert_eq!(bits(&feedback_matrix(&pi, &mask)), bits(&want), "{mask:?}");
                    cases += 1;
                }
            }
            cases
        }
        assert_eq!(check::<6>(0..64, 0x9e37_79b9_7f4a_7c15), 64 * 20);
        let masks9 = [
            0u32,
            1,
            0b1_0000_0000,
            0b111,
            0b1_1111_1111,
            0b1_0101_0101,
            0b0_0111_0000,
        ];
        assert_eq!(
            check::<9>(masks9.into_iter(), 0x2545_f491_4f6c_dd1d),
            7 * 20
        );
    }
}
