//! Lane arithmetic for the batch kernels: `L` independent states side by side, each operation a
//! plain loop over `[f64; L]` that LLVM turns into SIMD instructions (AVX2 or AVX-512 inside
//! [`pulp::Arch::dispatch`]). Every function is `#[inline(always)]` so that it is compiled with
//! the target features of the dispatching function. Products are summed with fused
//! multiply-adds ([`F::madd`]): only call these where the target has FMA (pulp's x86 V3/V4,
//! aarch64 NEON), never on pulp's `Scalar` arch, where `f64::mul_add` is a libm call.

// The fdlibm constants below are kept with the digits of their source.
#![allow(clippy::excessive_precision)]

use std::ops::{Add, Mul, Neg, Sub};

use nalgebra::{Matrix3, Vector3};

/// States per block (lanes): one AVX-512 register, two AVX2 registers, four SSE2 registers.
pub(crate) const L: usize = 8;

/// One `f64` per lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct F(pub [f64; L]);

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for F {
            type Output = F;
            #[inline(always)]
            fn $f(self, o: F) -> F {
                let mut r = self.0;
                for l in 0..L {
                    r[l] $op o.0[l];
                }
                F(r)
            }
        }
        impl $tr<f64> for F {
            type Output = F;
            #[inline(always)]
            fn $f(self, o: f64) -> F {
                let mut r = self.0;
                for x in &mut r {
                    *x $op o;
                }
                F(r)
            }
        }
    };
}
lane_op!(Add, add, +=);
lane_op!(Sub, sub, -=);
lane_op!(Mul, mul, *=);

impl Neg for F {
    type Output = F;
    #[inline(always)]
    fn neg(self) -> F {
        let mut r = self.0;
        for x in &mut r {
            *x = -*x;
        }
        F(r)
    }
}

impl F {
    /// The same value in every lane.
    #[inline(always)]
    pub(crate) fn splat(x: f64) -> F {
        F([x; L])
    }
    /// `self · b + c`, fused (one rounding).
    #[inline(always)]
    pub(crate) fn madd(self, b: F, c: F) -> F {
        let mut r = self.0;
        for l in 0..L {
            r[l] = r[l].mul_add(b.0[l], c.0[l]);
        }
        F(r)
    }
    /// `self · b + c` with a constant `b`, fused.
    #[inline(always)]
    pub(crate) fn madd_c(self, b: f64, c: F) -> F {
        let mut r = self.0;
        for l in 0..L {
            r[l] = r[l].mul_add(b, c.0[l]);
        }
        F(r)
    }
}

/// A 3-vector per lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct V3 {
    pub x: F,
    pub y: F,
    pub z: F,
}

impl V3 {
    /// The zero vector.
    pub(crate) const ZERO: V3 = V3 {
        x: F([0.0; L]),
        y: F([0.0; L]),
        z: F([0.0; L]),
    };
    /// The same vector in every lane.
    #[inline(always)]
    pub(crate) fn splat(v: &Vector3<f64>) -> V3 {
        V3 {
            x: F::splat(v.x),
            y: F::splat(v.y),
            z: F::splat(v.z),
        }
    }
    #[inline(always)]
    pub(crate) fn add(&self, o: &V3) -> V3 {
        V3 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
    #[inline(always)]
    pub(crate) fn sub(&self, o: &V3) -> V3 {
        V3 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
    /// Lane-wise scaling `s v`.
    #[inline(always)]
    pub(crate) fn scale(&self, s: F) -> V3 {
        V3 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
    /// `s a` for a constant vector `a` and a scalar per lane.
    #[inline(always)]
    pub(crate) fn of_axis(a: &Vector3<f64>, s: F) -> V3 {
        V3 {
            x: s * a.x,
            y: s * a.y,
            z: s * a.z,
        }
    }
    /// Cross product `self × o`.
    #[inline(always)]
    pub(crate) fn cross(&self, o: &V3) -> V3 {
        V3 {
            x: self.y.madd(o.z, -(self.z * o.y)),
            y: self.z.madd(o.x, -(self.x * o.z)),
            z: self.x.madd(o.y, -(self.y * o.x)),
        }
    }
    /// Cross product `c × self` with a constant `c`.
    #[inline(always)]
    pub(crate) fn const_cross(c: &Vector3<f64>, o: &V3) -> V3 {
        V3 {
            x: o.z.madd_c(c.y, -(o.y * c.z)),
            y: o.x.madd_c(c.z, -(o.z * c.x)),
            z: o.y.madd_c(c.x, -(o.x * c.y)),
        }
    }
    /// Dot product with a constant vector.
    #[inline(always)]
    pub(crate) fn dot_const(&self, a: &Vector3<f64>) -> F {
        self.z.madd_c(a.z, self.y.madd_c(a.y, self.x * a.x))
    }
    /// `A v` with a constant 3×3 matrix `A`.
    #[inline(always)]
    pub(crate) fn const_mul(m: &Matrix3<f64>, v: &V3) -> V3 {
        let row = |i: usize| {
            v.z.madd_c(m[(i, 2)], v.y.madd_c(m[(i, 1)], v.x * m[(i, 0)]))
        };
        V3 {
            x: row(0),
            y: row(1),
            z: row(2),
        }
    }
}

/// A 3×3 matrix per lane, row-major (`r[i][j]` = row i, column j).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct M3 {
    pub r: [[F; 3]; 3],
}

impl M3 {
    /// Identity in every lane.
    pub(crate) const IDENTITY: M3 = {
        let (o, z) = (F([1.0; L]), F([0.0; L]));
        M3 {
            r: [[o, z, z], [z, o, z], [z, z, o]],
        }
    };
    /// `A₀ + s A₁ + t A₂` with constant matrices and a scalar pair per lane (Rodrigues' form of
    /// a revolute joint's `P R_a(q)`, see `JointCache`).
    #[inline(always)]
    pub(crate) fn affine(
        a0: &Matrix3<f64>,
        a1: &Matrix3<f64>,
        a2: &Matrix3<f64>,
        s: F,
        t: F,
    ) -> M3 {
        let mut m = M3::IDENTITY;
        for i in 0..3 {
            for j in 0..3 {
                m.r[i][j] = s.madd_c(a1[(i, j)], t.madd_c(a2[(i, j)], F::splat(a0[(i, j)])));
            }
        }
        m
    }
    /// A constant matrix in every lane.
    #[inline(always)]
    pub(crate) fn splat(a: &Matrix3<f64>) -> M3 {
        let mut m = M3::IDENTITY;
        for i in 0..3 {
            for j in 0..3 {
                m.r[i][j] = F::splat(a[(i, j)]);
            }
        }
        m
    }
    /// `R v`.
    #[inline(always)]
    pub(crate) fn mul(&self, v: &V3) -> V3 {
        let r = &self.r;
        let row = |i: usize| r[i][2].madd(v.z, r[i][1].madd(v.y, r[i][0] * v.x));
        V3 {
            x: row(0),
            y: row(1),
            z: row(2),
        }
    }
    /// `Rᵀ v`.
    #[inline(always)]
    pub(crate) fn tr_mul(&self, v: &V3) -> V3 {
        let r = &self.r;
        let col = |j: usize| r[2][j].madd(v.z, r[1][j].madd(v.y, r[0][j] * v.x));
        V3 {
            x: col(0),
            y: col(1),
            z: col(2),
        }
    }
}

/// Largest |x| that [`sin_cos`] reduces itself (beyond it the caller uses `f64::sin_cos`): with
/// `k = round(2x/π) < 2²⁰` the products `k · PIO2_1` and `k · PIO2_2` are exact.
pub(crate) const SIN_COS_MAX: f64 = 1.0e5;

// fdlibm's split of π/2 (e_rem_pio2.c): 33 + 33 bits, then the rest.
const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
const PIO2_2: f64 = 6.077_100_506_303_965_976_6e-11;
const PIO2_2T: f64 = 2.022_266_248_795_950_631_54e-21;
const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;
/// 1.5 · 2⁵²: adding and subtracting it rounds to the nearest integer (|x| < 2⁵¹).
const ROUND: f64 = 6_755_399_441_055_744.0;
// fdlibm's __kernel_sin / __kernel_cos minimax coefficients on [−π/4, π/4].
const S: [f64; 6] = [
    -1.666_666_666_666_663_243_48e-01,
    8.333_333_333_322_489_461_24e-03,
    -1.984_126_982_985_794_931_34e-04,
    2.755_731_370_707_006_767_89e-06,
    -2.505_076_025_340_686_341_95e-08,
    1.589_690_995_211_550_102_21e-10,
];
const C: [f64; 6] = [
    4.166_666_666_666_660_190_37e-02,
    -1.388_888_888_887_410_957_49e-03,
    2.480_158_728_947_672_941_78e-05,
    -2.755_731_435_139_066_330_35e-07,
    2.087_572_321_298_174_827_90e-09,
    -1.135_964_755_778_819_482_65e-11,
];

/// `(sin x, cos x)` per lane for |x| ≤ [`SIN_COS_MAX`], within 1–2 ulp of `f64::sin_cos`:
/// Cody–Waite reduction `x = k π/2 + r`, |r| ≤ π/4, fdlibm's kernels for `sin r`, `cos r`, and
/// the quadrant `k mod 4` selecting and signing them. Branch-free, so it vectorizes.
#[inline(always)]
pub(crate) fn sin_cos(x: F) -> (F, F) {
    let mut s = [0.0; L];
    let mut c = [0.0; L];
    for l in 0..L {
        let v = x.0[l];
        let kr = (v * TWO_OVER_PI + ROUND) - ROUND;
        let quadrant = (v * TWO_OVER_PI + ROUND).to_bits() & 3;
        // kr·PIO2_1 and kr·PIO2_2 are exact (33-bit constants), so fusing changes nothing there.
        let r = (-kr).mul_add(PIO2_2T, (-kr).mul_add(PIO2_2, (-kr).mul_add(PIO2_1, v)));
        let z = r * r;
        let horner = |c: &[f64]| c.iter().rev().fold(0.0, |acc: f64, &k| acc.mul_add(z, k));
        let sr = (z * r).mul_add(z.mul_add(horner(&S[1..]), S[0]), r);
        let pc = z * horner(&C);
        let hz = 0.5 * z;
        let w = 1.0 - hz;
        let cr = w + z.mul_add(pc, (1.0 - w) - hz);
        let swap = quadrant & 1 == 1;
        let (a, b) = if swap { (cr, sr) } else { (sr, cr) };
        // quadrant 0: (s, c); 1: (c, −s); 2: (−s, −c); 3: (−c, s)
        s[l] = if quadrant & 2 == 2 { -a } else { a };
        c[l] = if (quadrant + 1) & 2 == 2 { -b } else { b };
    }
    (F(s), F(c))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sin_cos_matches_libm_within_two_ulp() {
        let mut worst = 0.0f64;
        let mut k = 0u64;
        let mut x = [0.0; L];
        for i in 0..200_000 {
            // A spread of magnitudes, including multiples of π/2 and the limit.
            let t = (i as f64) * 0.618_033_988_749_894_9;
            let v = match i % 4 {
                0 => (t.fract() - 0.5) * 20.0,
                1 => (t.fract() - 0.5) * 2.0 * SIN_COS_MAX,
                2 => (i as f64 - 100_000.0) * std::f64::consts::FRAC_PI_2,
                _ => (t.fract() - 0.5) * 1e-6,
            };
            x[i % L] = v;
            if i % L == L - 1 {
                let (s, c) = sin_cos(F(x));
                for l in 0..L {
                    let (se, ce) = x[l].sin_cos();
                    worst = worst.max((s.0[l] - se).abs()).max((c.0[l] - ce).abs());
                    k += 1;
                }
            }
        }
        assert!(k > 199_000);
        // 2 ulp of a value of magnitude ≤ 1.
        assert!(worst <= 2.0 * f64::EPSILON, "worst {worst:e}");
    }
}
