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
        let mut a = m.data.0;
        let mut ipiv = [0usize; N];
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
                return None;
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
        Some(Self { a, ipiv })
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
    #[inline]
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
}

/// Induced 1-norm (largest absolute column sum).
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
        Some(lu) => norm1(a) * norm1(&lu.inverse()),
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
}
