//! Small dense linear algebra on fixed-size matrices, free of allocation and of nalgebra's
//! dimension-trait bounds, so that it can be used inside const-generic code.

use nalgebra::SMatrix;

/// LU factorization with partial pivoting of an `N×N` matrix, `P A = L U` (LAPACK `getrf` layout:
/// column-major, unit lower triangle below the diagonal, row interchanges in `ipiv`).
#[derive(Debug, Clone, Copy)]
pub struct Lu<const N: usize> {
    /// Columns of the packed factors: `a[c][r]` is entry `(r, c)`.
    a: [[f64; N]; N],
    ipiv: [usize; N],
}

impl<const N: usize> Lu<N> {
    /// Factorizes `m`. Returns `None` when a pivot is exactly zero or not finite.
    #[inline(always)]
    pub fn new(m: SMatrix<f64, N, N>) -> Option<Self> {
        let mut lu = Self {
            a: m.data.0,
            ipiv: [0usize; N],
        };
        lu.factor().then_some(lu)
    }

    /// The factors of the identity (a slot for [`Lu::refactor`]).
    pub fn identity() -> Self {
        Self {
            a: SMatrix::<f64, N, N>::identity().data.0,
            ipiv: std::array::from_fn(|i| i),
        }
    }

    /// [`Lu::new`] in place: `self` becomes the factors of `m` (the same bits). Returns false
    /// where [`Lu::new`] gives `None`; `self` then holds no valid factors.
    #[inline(always)]
    pub fn refactor(&mut self, m: &SMatrix<f64, N, N>) -> bool {
        // Column by column: one copy of the whole array (288 bytes for N = 6) is a call to
        // `memcpy`, about 60 instructions a tick's law (callgrind).
        for (dst, src) in self.a.iter_mut().zip(&m.data.0) {
            *dst = *src;
        }
        self.factor()
    }

    /// Gaussian elimination with partial pivoting of `self.a`, in place: the scalar loops of
    /// LAPACK's `getf2`, whose factors these are bit for bit
    /// (`tests::factor_is_the_scalar_elimination_bit_for_bit`). A column whose multiplier is zero
    /// is skipped, as in `dger` (it keeps `−0` and non-finite entries as they are). Each column
    /// update runs over all `N` rows with the rows it must not touch kept by a select (`i > k`),
    /// so that it is one masked vector operation; the kept lanes are the scalar loop's operations.
    #[inline(always)]
    fn factor(&mut self) -> bool {
        let Self { a, ipiv } = self;
        for k in 0..N {
            let mut piv = k;
            let mut best = a[k][k].abs();
            for i in (k + 1)..N {
                let v = a[k][i].abs();
                if v > best {
                    best = v;
                    piv = i;
                }
            }
            if !(best > 0.0 && best.is_finite()) {
                return false;
            }
            ipiv[k] = piv;
            if piv != k {
                for col in a.iter_mut() {
                    col.swap(k, piv);
                }
            }
            let d = 1.0 / a[k][k];
            let mut ck = a[k];
            for (i, v) in ck.iter_mut().enumerate() {
                *v = if i > k { *v * d } else { *v };
            }
            a[k] = ck;
            for col in a[k + 1..].iter_mut() {
                let f = col[k];
                if f != 0.0 {
                    for (i, (v, l)) in col.iter_mut().zip(&ck).enumerate() {
                        let w = *v - *l * f;
                        *v = if i > k { w } else { *v };
                    }
                }
            }
        }
        true
    }

    #[inline(always)]
    fn solve_col(&self, b: &mut [f64; N]) {
        for k in 0..N {
            b.swap(k, self.ipiv[k]);
        }
        for k in 0..N {
            let y = b[k];
            if y != 0.0 {
                for i in (k + 1)..N {
                    b[i] -= self.a[k][i] * y;
                }
            }
        }
        for k in (0..N).rev() {
            b[k] /= self.a[k][k];
            let y = b[k];
            for i in 0..k {
                b[i] -= self.a[k][i] * y;
            }
        }
    }

    /// Solves `A X = B` for `X`.
    #[inline(always)]
    pub fn solve<const K: usize>(&self, b: &SMatrix<f64, N, K>) -> SMatrix<f64, N, K> {
        let mut x = b.data.0;
        for col in x.iter_mut() {
            self.solve_col(col);
        }
        SMatrix::<f64, N, K>::from_data(nalgebra::ArrayStorage(x))
    }

    /// The inverse `A⁻¹`.
    pub fn inverse(&self) -> SMatrix<f64, N, N> {
        self.solve(&SMatrix::<f64, N, N>::identity())
    }

    /// `‖A⁻¹‖₁`, bit for bit [`norm1`]`(&self.inverse())`: the column solves of [`Lu::solve`] on
    /// the unit vectors, all `N` at once (row `i` of the array holds entry `i` of every column, so
    /// each substitution step is one row operation across the columns and vectorizes; each lane
    /// runs its column's scalar operations in their order), without building the inverse as a
    /// matrix (the condition checks of every control tick).
    #[inline(always)]
    pub fn inverse_norm1(&self) -> f64 {
        let a = &self.a;
        // The rows of `P I`: the solves' row interchanges applied to the unit vectors.
        let mut perm: [usize; N] = std::array::from_fn(|i| i);
        for k in 0..N {
            perm.swap(k, self.ipiv[k]);
        }
        let mut x = [[0.0; N]; N];
        for (row, p) in x.iter_mut().zip(&perm) {
            row[*p] = 1.0;
        }
        // Up to 6 × 6 the loops run over all rows with the triangle as a condition: constant trip
        // counts, so that they unroll into straight-line code with each row operation one vector
        // operation across the columns (fewest instructions for the planar arm's 6 × 6; unrolled,
        // the Panda's 9 × 9 took more).
        let unroll = N <= 6;
        for k in 0..N {
            let yk = x[k];
            for i in if unroll { 0 } else { k + 1 }..N {
                if i > k {
                    // The column solve skips a zero `y` (it keeps a `−0` entry).
                    for (v, y) in x[i].iter_mut().zip(&yk) {
                        let w = *v - a[k][i] * *y;
                        *v = if *y != 0.0 { w } else { *v };
                    }
                }
            }
        }
        for k in (0..N).rev() {
            let d = a[k][k];
            for v in x[k].iter_mut() {
                *v /= d;
            }
            let yk = x[k];
            for i in 0..if unroll { N } else { k } {
                if i < k {
                    for (v, y) in x[i].iter_mut().zip(&yk) {
                        *v -= a[k][i] * *y;
                    }
                }
            }
        }
        let mut sums = [0.0; N];
        for row in &x {
            for (s, v) in sums.iter_mut().zip(row) {
                *s += v.abs();
            }
        }
        sums.iter().fold(0.0f64, |best, s| best.max(*s))
    }
}

/// Induced 1-norm (largest absolute column sum).
#[inline(always)]
pub fn norm1<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>) -> f64 {
    let mut best = 0.0f64;
    for j in 0..C {
        let mut s = 0.0;
        for i in 0..R {
            s += a[(i, j)].abs();
        }
        best = best.max(s);
    }
    best
}

/// 1-norm condition number `‖A‖₁ ‖A⁻¹‖₁`; infinite when `A` is singular.
pub fn cond1<const N: usize>(a: &SMatrix<f64, N, N>) -> f64 {
    match Lu::new(*a) {
        Some(lu) => norm1(a) * lu.inverse_norm1(),
        None => f64::INFINITY,
    }
}

/// The inverse of a small square matrix: the closed form `[[d, −b], [−c, a]] / (ad − bc)` for 2×2
/// (`None` for `|det| ≤ 1e-300` or a non-finite determinant), nalgebra's `try_inverse` otherwise.
#[inline]
pub fn inv_small<const N: usize>(m: &SMatrix<f64, N, N>) -> Option<SMatrix<f64, N, N>> {
    if N == 2 {
        let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
        if det.abs() <= 1e-300 || !det.is_finite() {
            return None;
        }
        let mut r = SMatrix::<f64, N, N>::zeros();
        r[(0, 0)] = m[(1, 1)] / det;
        r[(0, 1)] = -m[(0, 1)] / det;
        r[(1, 0)] = -m[(1, 0)] / det;
        r[(1, 1)] = m[(0, 0)] / det;
        return Some(r);
    }
    m.try_inverse()
}

/// Inverse of `a`, or `None` when it is singular.
pub fn try_inverse<const N: usize>(a: &SMatrix<f64, N, N>) -> Option<SMatrix<f64, N, N>> {
    Lu::new(*a).map(|lu| lu.inverse())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    #[test]
    fn lu_solves_and_inverts() {
        let a = Matrix3::new(0.0, 2.0, 1.0, 1.0, -1.0, 4.0, 3.0, 0.5, 2.0);
        let b = Vector3::new(1.0, 2.0, 3.0);
        let lu = Lu::new(a).unwrap();
        let x = lu.solve(&b);
        assert!((a * x - b).amax() < 1e-14);
        let inv = lu.inverse();
        assert!((a * inv - Matrix3::identity()).amax() < 1e-14);
        assert!(cond1(&a) > 1.0);
    }

    #[test]
    fn singular_is_detected() {
        let a = Matrix3::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 0.0, 1.0);
        assert!(Lu::new(a).is_none() || cond1(&a) > 1e15);
        assert!(Lu::new(Matrix3::<f64>::zeros()).is_none());
        assert_eq!(cond1(&Matrix3::<f64>::zeros()), f64::INFINITY);
    }

    /// `refactor` writes the factors `new` gives, bit for bit, whatever the slot held before, and
    /// fails where `new` does.
    #[test]
    fn refactor_gives_the_factors_of_new_bit_for_bit() {
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut slot = Lu::<6>::identity();
        assert_eq!(slot.ipiv, [0, 1, 2, 3, 4, 5]);
        let b = nalgebra::SVector::<f64, 6>::from_fn(|i, _| i as f64 - 2.5);
        assert_eq!(slot.solve(&b), b);
        for case in 0..100 {
            let m = nalgebra::SMatrix::<f64, 6, 6>::from_fn(|_, _| next());
            let fresh = Lu::new(m).expect("a random matrix has nonzero pivots");
            assert!(slot.refactor(&m), "case {case}");
            let bits = |lu: &Lu<6>| lu.a.map(|c| c.map(f64::to_bits));
            assert_eq!(bits(&slot), bits(&fresh), "case {case}");
            assert_eq!(slot.ipiv, fresh.ipiv, "case {case}");
        }
        let mut singular = nalgebra::SMatrix::<f64, 6, 6>::from_fn(|_, _| next());
        singular.set_column(3, &(singular.column(1) * 2.0));
        singular.set_column(4, &nalgebra::SVector::<f64, 6>::zeros());
        assert!(Lu::new(singular).is_none());
        assert!(!slot.refactor(&singular));
        let mut nan = singular;
        nan[(0, 0)] = f64::NAN;
        assert!(Lu::new(nan).is_none() && !slot.refactor(&nan));
    }

    /// The scalar elimination `factor` replaced (the loops over the rows below the pivot only),
    /// kept as the reference of its bits.
    fn factor_scalar<const N: usize>(a: &mut [[f64; N]; N], ipiv: &mut [usize; N]) -> bool {
        for k in 0..N {
            let mut piv = k;
            let mut best = a[k][k].abs();
            for i in (k + 1)..N {
                let v = a[k][i].abs();
                if v > best {
                    best = v;
                    piv = i;
                }
            }
            if !(best > 0.0 && best.is_finite()) {
                return false;
            }
            ipiv[k] = piv;
            if piv != k {
                for col in a.iter_mut() {
                    col.swap(k, piv);
                }
            }
            let d = 1.0 / a[k][k];
            let (left, right) = a.split_at_mut(k + 1);
            let ck = &mut left[k];
            for i in (k + 1)..N {
                ck[i] *= d;
            }
            for col in right.iter_mut() {
                let f = col[k];
                if f != 0.0 {
                    for i in (k + 1)..N {
                        col[i] -= ck[i] * f;
                    }
                }
            }
        }
        true
    }

    /// `factor` gives the scalar elimination's factors and pivots bit for bit, and fails where it
    /// fails: random 6×6 and 9×9 matrices with exact zeros of both signs (zero multipliers, `−0`
    /// entries that `x − (−0)` would turn into `+0`), ties of pivot candidates, non-finite entries
    /// off the pivot column, and the singular and NaN pivots; and `inverse_norm1` on those factors
    /// is the norm of `inverse()`'s columns bit for bit.
    #[test]
    fn factor_is_the_scalar_elimination_bit_for_bit() {
        fn check<const N: usize>(seed: u64) {
            let mut x = seed;
            let mut next = move || {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                x
            };
            let (mut ok, mut failed) = (0, 0);
            for case in 0..2000 {
                let mut m = [[0.0f64; N]; N];
                for col in m.iter_mut() {
                    for v in col.iter_mut() {
                        let r = next();
                        *v = match r % 16 {
                            0 => 0.0,
                            1 => -0.0,
                            2 => 1.0,
                            3 => -1.0,
                            4 if case % 50 == 7 => f64::INFINITY,
                            5 if case % 50 == 9 => f64::NAN,
                            6 if case % 20 == 3 => 1e-300,
                            _ => ((r >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 4.0,
                        };
                    }
                }
                let mut reference = m;
                let mut ref_piv = [0usize; N];
                let ref_ok = factor_scalar(&mut reference, &mut ref_piv);
                let mut lu = Lu::<N> { a: m, ipiv: [0; N] };
                let got = lu.factor();
                assert_eq!(got, ref_ok, "case {case}");
                if got {
                    ok += 1;
                    let bits = |a: &[[f64; N]; N]| a.map(|c| c.map(f64::to_bits));
                    assert_eq!(bits(&lu.a), bits(&reference), "case {case}");
                    assert_eq!(lu.ipiv, ref_piv, "case {case}");
                    // The batched column solves of `inverse_norm1` on the same factors (zero
                    // and non-finite multipliers among them).
                    let (a, b) = (lu.inverse_norm1(), norm1(&lu.inverse()));
                    assert_eq!(a.to_bits(), b.to_bits(), "case {case}: {a} against {b}");
                } else {
                    failed += 1;
                }
            }
            // Both outcomes are exercised.
            assert!(ok > 1000 && failed > 10, "{ok} factored, {failed} failed");
        }
        check::<6>(0x2545_f491_4f6c_dd1d);
        check::<9>(0x9e37_79b9_7f4a_7c15);
        check::<2>(0xdead_beef_cafe_f00d);
        // A NaN below the first pivot with a zero multiplier in the other column: the factors
        // hold a NaN multiplier, and the unit column whose entry is zero must skip it (its
        // solve stays finite; `1 − NaN·0` would not).
        let lu = Lu::new(nalgebra::Matrix2::new(2.0, 0.0, f64::NAN, 3.0)).expect("pivots 2, 3");
        let b = norm1(&lu.inverse());
        assert_eq!(b, 1.0 / 3.0);
        assert_eq!(lu.inverse_norm1().to_bits(), b.to_bits());
    }

    /// `inverse_norm1` is `norm1(&inverse())` bit for bit, on well- and ill-conditioned 9×9 and
    /// 6×6 matrices (the sizes of the Panda's and the planar arm's costate systems).
    #[test]
    fn inverse_norm1_is_the_norm_of_the_inverse_bit_for_bit() {
        fn check<const N: usize>(seed: u64) {
            let mut x = seed;
            let mut next = move || {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            };
            for case in 0..200 {
                let mut m = nalgebra::SMatrix::<f64, N, N>::from_fn(|_, _| next());
                // Every fourth case nearly singular: one row almost a multiple of another.
                if case % 4 == 3 {
                    let r0 = m.row(0).into_owned();
                    m.set_row(1, &(r0 * 3.0 + r0.map(|_| next() * 1e-12)));
                }
                let lu = Lu::new(m).expect("a random matrix has nonzero pivots");
                let a = lu.inverse_norm1();
                let b = norm1(&lu.inverse());
                assert_eq!(a.to_bits(), b.to_bits(), "case {case}: {a} against {b}");
            }
        }
        check::<9>(0x9e37_79b9_7f4a_7c15);
        check::<6>(0xdead_beef_cafe_f00d);
    }
}
