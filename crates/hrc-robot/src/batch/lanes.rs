//! Lane arithmetic for the batch kernels: `L` independent states side by side, each operation a
//! plain loop over `[f64; L]` that LLVM turns into SIMD instructions (AVX2 or AVX-512 inside
//! [`pulp::Arch::dispatch`]). Every function is `#[inline(always)]` so that it is compiled with
//! the target features of the dispatching function. Products are summed with fused
//! multiply-adds ([`F::madd`]): only call these where the target has FMA (pulp's x86 V3/V4,
//! aarch64 NEON), never on pulp's `Scalar` arch, where `f64::mul_add` is a libm call.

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
