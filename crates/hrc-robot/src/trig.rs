//! `(sin q, cos q)` of the joint angles, the one sine and cosine of the dynamics, the kinematics
//! and the batch kernels: fdlibm's algorithm (Sun Microsystems, 1993; FreeBSD `e_rem_pio2.c`,
//! `k_sin.c`, `k_cos.c`) in plain `f64` arithmetic, without fused multiply-adds and without
//! branches, so that a loop over lanes ([`sin_cos_lanes`]) vectorizes and every copy of the
//! runtime dispatch (baseline, AVX2) gives the same bits as the scalar [`sin_cos`].
//!
//! - **Reduction** `x = k π/2 + (y₀ + y₁)`, `k = round(2x/π)`, `|y₀ + y₁| ≤ π/4`: fdlibm's
//!   "medium" case (`|x| < 2²⁰ π/2`), its second round always taken (fdlibm takes it only after a
//!   cancellation of more than 16 bits; it is never less accurate than the first) and its third
//!   chosen per lane by a select after a cancellation of more than 49 bits (fdlibm's test, in
//!   floating point), good to 151 bits, which "covers all possible cases". π/2 is split into
//!   33-bit pieces, so `k · PIO2_i` is exact for `|k| < 2²⁰`. Beyond [`SIN_COS_MAX`] (and for a
//!   non-finite argument) [`sin_cos`] calls the platform's `f64::sin_cos`.
//! - **Kernels** on `[−π/4, π/4]`: fdlibm's minimax polynomials for `sin` and `cos` with the
//!   tail `y₁` (`__kernel_sin(y₀, y₁, 1)`, `__kernel_cos(y₀, y₁)`), error below 1 ulp.
//! - **Quadrant** `k mod 4` from the low bits of `2x/π + 1.5·2⁵²`, selecting and signing the two
//!   kernels.
//!
//! Within 0.75 ulp of the exact values (mpmath, `fixtures/robot/trig`), within 1 ulp of glibc's
//! `sincos` on every argument of the tests and equal to it on most (docs/BENCHMARKS.md, "Fourth
//! dynamics round", gives the fractions); `tests::*` pin them. Why not the platform's call: it is a library call per joint
//! (about 117 instructions, 17 % of the Panda CRBA), it cannot be vectorized across the joints,
//! and its bits depend on the libm (glibc picks an FMA or a non-FMA build at run time).

// The fdlibm constants below are kept with the digits of their source.
#![allow(clippy::excessive_precision)]

/// Joints whose `(sin q, cos q)` the forward passes compute together (`algorithms::Angles`): one
/// AVX2 register of lanes.
pub(crate) const ANGLE_LANES: usize = 4;

/// Largest |x| that [`sin_cos_lanes`] reduces itself: with `k = round(2x/π) < 2²⁰` the products
/// `k · PIO2_i` are exact. [`sin_cos`] hands larger (and non-finite) arguments to `f64::sin_cos`.
pub(crate) const SIN_COS_MAX: f64 = 1.0e5;

/// fdlibm's `invpio2` (6.36619772367581382433e-01), the correctly rounded 2/π.
const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;
// fdlibm's split of π/2 (e_rem_pio2.c): three 33-bit pieces and the tails of the last two (the
// first's tail, PIO2_1T, is not needed: the second round is always taken).
const PIO2_1: f64 = 1.570_796_326_734_125_614_17e+00;
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
const PIO2_2T: f64 = 2.022_266_248_795_950_631_54e-21;
const PIO2_3: f64 = 2.022_266_248_711_166_455_80e-21;
const PIO2_3T: f64 = 8.478_427_660_368_899_569_97e-32;
/// 2⁻⁴⁹: the third round's cancellation test.
const TWO_M49: f64 = 1.0 / 562_949_953_421_312.0;
/// 1.5 · 2⁵²: adding and subtracting it rounds to the nearest integer (|x| < 2⁵¹), and the sum's
/// low mantissa bits are that integer modulo 4.
const ROUND: f64 = 6_755_399_441_055_744.0;
// fdlibm's __kernel_sin (k_sin.c) and __kernel_cos (k_cos.c) coefficients on [−π/4, π/4].
const S1: f64 = -1.666_666_666_666_663_243_48e-01;
const S2: f64 = 8.333_333_333_322_489_461_24e-03;
const S3: f64 = -1.984_126_982_985_794_931_34e-04;
const S4: f64 = 2.755_731_370_707_006_767_89e-06;
const S5: f64 = -2.505_076_025_340_686_341_95e-08;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;
const C1: f64 = 4.166_666_666_666_660_190_37e-02;
const C2: f64 = -1.388_888_888_887_410_957_49e-03;
const C3: f64 = 2.480_158_728_947_672_941_78e-05;
const C4: f64 = -2.755_731_435_139_066_330_35e-07;
const C5: f64 = 2.087_572_321_298_174_827_90e-09;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// One lane: `(sin x, cos x)` for |x| ≤ [`SIN_COS_MAX`] (module documentation).
#[inline(always)]
fn lane(x: f64) -> (f64, f64) {
    let t = x * TWO_OVER_PI + ROUND;
    let quadrant = t.to_bits() & 3;
    let k = t - ROUND;
    // e_rem_pio2.c's medium case. The first round's `x − k·PIO2_1` is exact (Sterbenz), and
    // its tail `k·PIO2_1T` is superseded by the second round's, which fdlibm takes after a
    // cancellation of more than 16 bits and which is never less accurate, so it is always taken
    // here. Its tail `((t − r) − w)` is the subtraction's exact error.
    let t = x - k * PIO2_1;
    let w = k * PIO2_2;
    let r2 = t - w;
    let w2 = k * PIO2_2T - ((t - r2) - w);
    // The third round (fdlibm: after a cancellation of more than 49 bits, where `t − w` above
    // was exact), chosen by a select, so both are computed on every lane. The test is fdlibm's
    // in floating point (`|y₀| < 2⁻⁴⁹ |x|` rather than its exponents' difference > 49, the same
    // but at the boundary, where either round is good), so that it is one vector compare.
    let w = k * PIO2_3;
    let r3 = r2 - w;
    let w3 = k * PIO2_3T - ((r2 - r3) - w);
    let third = (r2 - w2).abs() < x.abs() * TWO_M49;
    let (r, w) = if third { (r3, w3) } else { (r2, w2) };
    let y0 = r - w;
    let y1 = (r - y0) - w;
    // __kernel_sin(y0, y1, 1)
    let z = y0 * y0;
    let v = z * y0;
    // The polynomials in Estrin's scheme (powers of z side by side), not fdlibm's Horner: the
    // same coefficients, half the dependent operations.
    let z2 = z * z;
    let z4 = z2 * z2;
    let rs = (S2 + z * S3) + z2 * ((S4 + z * S5) + z2 * S6);
    let sr = y0 - ((z * (0.5 * y1 - v * rs) - y1) - v * S1);
    // __kernel_cos(y0, y1)
    let rc = z * (((C1 + z * C2) + z2 * (C3 + z * C4)) + z4 * (C5 + z * C6));
    let hz = 0.5 * z;
    let wc = 1.0 - hz;
    let cr = wc + (((1.0 - wc) - hz) + (z * rc - y0 * y1));
    // quadrant 0: (s, c); 1: (c, −s); 2: (−s, −c); 3: (−c, s): the swap and the signs as bit
    // operations on 64-bit lanes (SSE2 has them all; a negation is the sign bit's flip).
    let swap = (quadrant & 1).wrapping_neg();
    let (sb, cb) = (sr.to_bits(), cr.to_bits());
    let a = (sb & !swap) | (cb & swap);
    let b = (cb & !swap) | (sb & swap);
    let s = f64::from_bits(a ^ ((quadrant & 2) << 62));
    let c = f64::from_bits(b ^ (((quadrant + 1) & 2) << 62));
    (s, c)
}

/// `(sin x, cos x)` (module documentation): the kernel for |x| ≤ [`SIN_COS_MAX`], else (and for
/// NaN and ±∞) `f64::sin_cos`.
#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= SIN_COS_MAX {
        lane(x)
    } else {
        x.sin_cos()
    }
}

/// [`sin_cos`] of `L` arguments into `s`, `c`: the kernel on every lane (a loop LLVM vectorizes
/// inside the dispatched copies), then `f64::sin_cos` on the lanes beyond [`SIN_COS_MAX`]. The
/// same bits as `L` calls of [`sin_cos`].
#[inline(always)]
pub(crate) fn sin_cos_lanes<const L: usize>(x: &[f64; L], s: &mut [f64; L], c: &mut [f64; L]) {
    for l in 0..L {
        (s[l], c[l]) = lane(x[l]);
    }
    // One branch for the group (a vector compare), not one per lane.
    let beyond = x
        .iter()
        .fold(false, |b, v| b | (v.is_nan() | (v.abs() > SIN_COS_MAX)));
    if beyond {
        for l in 0..L {
            if x[l].is_nan() || x[l].abs() > SIN_COS_MAX {
                (s[l], c[l]) = x[l].sin_cos();
            }
        }
    }
}

#[cfg(test)]
mod tests;
