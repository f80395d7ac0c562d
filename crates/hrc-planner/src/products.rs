//! The sweep's small dense products, written out so that they inline into the integrator's
//! right-hand sides (issue #29 item 4): nalgebra's generic `Mul` of two fixed-size matrices stays
//! an out-of-line call of its own (29 % of the paper plan's instructions), on slices it cannot
//! keep in registers.
//!
//! Each function does nalgebra's own sums in nalgebra's order, so the bits are the same: a product
//! `A B` (and `A x`) is `gemv` column by column, i.e. column `j` of the result is
//! `A₀ b₀ⱼ + A₁ b₁ⱼ + … + A_{N−1} b_{N−1,j}` added left to right, the first term not added to a
//! zero (that would turn a `−0` into `+0`). `tests::the_products_are_nalgebras_bit_for_bit`
//! compares bit patterns.

use nalgebra::{SMatrix, SVector};

/// `a b` for an `N×N` `a` and an `N×C` `b`.
#[inline(always)]
pub(crate) fn mul<const N: usize, const C: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SMatrix<f64, N, C>,
) -> SMatrix<f64, N, C> {
    // Above 6 states (the spatial task, 9) the unrolled product would multiply the compile time
    // of every function it is inlined into; it stays a call there (the same arithmetic).
    if N > 6 {
        return mul_outlined(a, b);
    }
    mul_body(a, b)
}

#[inline(never)]
fn mul_outlined<const N: usize, const C: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SMatrix<f64, N, C>,
) -> SMatrix<f64, N, C> {
    mul_body(a, b)
}

#[inline(always)]
fn mul_body<const N: usize, const C: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SMatrix<f64, N, C>,
) -> SMatrix<f64, N, C> {
    let mut out = SMatrix::<f64, N, C>::zeros();
    for j in 0..C {
        let col = mul_vec_into(a, |k| b[(k, j)]);
        out.set_column(j, &col);
    }
    out
}

/// `a x`.
#[inline(always)]
pub(crate) fn mul_vec<const N: usize>(
    a: &SMatrix<f64, N, N>,
    x: &SVector<f64, N>,
) -> SVector<f64, N> {
    mul_vec_into(a, |k| x[k])
}

/// `aᵀ x` (nalgebra's `tr_mul`: one dot product per column). For `N` in `5..8` nalgebra's `dot`
/// is `((0 + a₀x₀) + a₁x₁) + …`; other sizes take nalgebra's own (special forms below 5, eight
/// accumulators from 8).
#[inline(always)]
pub(crate) fn tr_mul_vec<const N: usize>(
    a: &SMatrix<f64, N, N>,
    x: &SVector<f64, N>,
) -> SVector<f64, N> {
    if !(5..8).contains(&N) {
        return a.tr_mul(x);
    }
    let s = a.as_slice();
    let mut out = [0.0; N];
    for (j, o) in out.iter_mut().enumerate() {
        let col = &s[j * N..(j + 1) * N];
        let mut r = 0.0;
        for k in 0..N {
            r += col[k] * x[k];
        }
        *o = r;
    }
    SVector::from(out)
}

/// `Σ_k a.col(k) x(k)`, added in `k` order from the first term.
#[inline(always)]
fn mul_vec_into<const N: usize>(
    a: &SMatrix<f64, N, N>,
    x: impl Fn(usize) -> f64,
) -> SVector<f64, N> {
    let s = a.as_slice();
    let x0 = x(0);
    // (`std::array::from_fn` would stay out of line.)
    let mut acc = [0.0; N];
    for r in 0..N {
        acc[r] = s[r] * x0;
    }
    for k in 1..N {
        let xk = x(k);
        let col = &s[k * N..(k + 1) * N];
        for r in 0..N {
            acc[r] += col[r] * xk;
        }
    }
    SVector::from(acc)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::{costate_rhs, sweep_rhs, CostatePair, Hamiltonian, SweepState};
    use hrc_model::Coefficients;

    fn rnd(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }

    /// Random entries over 40 binades, with exact zeros of both signs and tiny values mixed in (a
    /// `−0` product is where "the first term not added to zero" shows).
    fn entry(seed: &mut u64) -> f64 {
        let r = rnd(seed);
        match (rnd(seed) * 16.0 + 8.0) as u32 {
            0 => 0.0,
            1 => -0.0,
            2 => r * 1e-300,
            _ => r * 2f64.powi((rnd(seed) * 40.0) as i32),
        }
    }

    fn bits<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Vec<u64> {
        m.iter().map(|v| v.to_bits()).collect()
    }

    fn check<const N: usize>(seed: &mut u64) {
        let a = SMatrix::<f64, N, N>::from_fn(|_, _| entry(seed));
        let b = SMatrix::<f64, N, N>::from_fn(|_, _| entry(seed));
        let x = SVector::<f64, N>::from_fn(|_, _| entry(seed));
        assert_eq!(bits(&mul(&a, &b)), bits(&(a * b)), "{a} {b}");
        assert_eq!(bits(&mul_vec(&a, &x)), bits(&(a * x)), "{a} {x}");
        assert_eq!(bits(&tr_mul_vec(&a, &x)), bits(&a.tr_mul(&x)), "{a} {x}");
        let c = SMatrix::<f64, N, 2>::from_fn(|_, _| entry(seed));
        assert_eq!(bits(&mul(&a, &c)), bits(&(a * c)));
    }

    #[test]
    fn the_products_are_nalgebras_bit_for_bit() {
        let mut seed = 29;
        for _ in 0..2000 {
            check::<6>(&mut seed);
            check::<2>(&mut seed);
            check::<9>(&mut seed);
            check::<5>(&mut seed);
            check::<7>(&mut seed);
        }
        // A column whose products are all −0: nalgebra keeps the sign, and so must `mul`.
        let a = SMatrix::<f64, 2, 2>::new(-0.0, 1.0, 0.0, 1.0);
        let b = SMatrix::<f64, 2, 2>::new(1.0, 0.0, -0.0, 0.0);
        let (m, n) = (mul(&a, &b), a * b);
        assert_eq!(bits(&m), bits(&n));
        assert!(n[(0, 0)].is_sign_negative(), "{n}");
        // NaN and infinity propagate as they do in nalgebra.
        let a = SMatrix::<f64, 2, 2>::new(f64::NAN, f64::INFINITY, 1.0, -1.0);
        assert_eq!(bits(&mul(&a, &b)), bits(&(a * b)));
    }

    /// Random Hamiltonian data, sweep and costate states of `N` states and `M` inputs.
    fn random_case<const N: usize, const M: usize>(
        seed: &mut u64,
    ) -> (Hamiltonian<N, M>, SweepState<N>, CostatePair<N>, [bool; N]) {
        let m = |seed: &mut u64| SMatrix::<f64, N, N>::from_fn(|_, _| rnd(seed));
        let q = m(seed);
        let coefficients = Coefficients {
            A: m(seed),
            B: SMatrix::<f64, N, M>::from_fn(|_, _| rnd(seed)),
            Q: q * q.transpose(),
            R: SMatrix::<f64, M, M>::from_fn(
                |r, c| if r == c { 1.0 + rnd(seed).abs() } else { 0.0 },
            ),
            S: SMatrix::<f64, N, M>::from_fn(|_, _| if rnd(seed) > 0.0 { rnd(seed) } else { 0.0 }),
        };
        let p = m(seed);
        let st = SweepState {
            p: p + p.transpose(),
            v: SVector::from_fn(|_, _| entry(seed)),
        };
        let z = CostatePair {
            w: SVector::from_fn(|_, _| entry(seed)),
            y: SVector::from_fn(|_, _| entry(seed)),
        };
        let mask = std::array::from_fn(|_| rnd(seed) > 0.2);
        (Hamiltonian::new(&coefficients), st, z, mask)
    }

    /// Both right-hand sides, with and without the swapped blocks, as one dispatched operation.
    struct Rhs<'a, const N: usize, const M: usize> {
        h: &'a Hamiltonian<N, M>,
        blocks: &'a [SMatrix<f64, N, N>; 4],
        st: &'a SweepState<N>,
        z: &'a CostatePair<N>,
    }

    type RhsOut<const N: usize> = [(SweepState<N>, CostatePair<N>); 2];

    impl<const N: usize, const M: usize> pulp::WithSimd for Rhs<'_, N, M> {
        type Output = RhsOut<N>;
        #[inline(always)]
        fn with_simd<V: pulp::Simd>(self, _: V) -> RhsOut<N> {
            [None, Some(self.blocks)].map(|b| {
                (
                    sweep_rhs(self.h, b, self.st),
                    costate_rhs(self.h, b, self.st, self.z),
                )
            })
        }
    }

    /// The right-hand sides as they were written with nalgebra's operators (before `products.rs`).
    fn operator_forms<const N: usize, const M: usize>(
        h: &Hamiltonian<N, M>,
        [hyy, hyw, hwy, hww]: &[SMatrix<f64, N, N>; 4],
        st: &SweepState<N>,
        z: &CostatePair<N>,
    ) -> RhsOut<N> {
        let ap = h.At * st.p;
        let pq = st.p * h.Qt;
        let plain = SweepState {
            p: ap + ap.transpose() + pq * st.p - h.G,
            v: h.At * st.v + pq * st.v,
        };
        let phwy = st.p * hwy;
        let swapped = SweepState {
            p: hyy * st.p + hyw - phwy * st.p - st.p * hww,
            v: hyy * st.v - phwy * st.v,
        };
        let yhat = st.p * z.w + st.v;
        let costate = CostatePair {
            w: -(h.Qt * yhat) - h.At.tr_mul(&z.w),
            y: h.At * yhat - h.G * z.w,
        };
        let costate_swapped = CostatePair {
            w: hwy * yhat + hww * z.w,
            y: hyy * yhat + hyw * z.w,
        };
        [(plain, costate), (swapped, costate_swapped)]
    }

    fn rhs_bits<const N: usize>(out: &RhsOut<N>) -> Vec<u64> {
        out.iter()
            .flat_map(|(s, c)| s.p.iter().chain(&s.v).chain(&c.w).chain(&c.y))
            .map(|v| v.to_bits())
            .collect()
    }

    fn check_rhs<const N: usize, const M: usize>(seed: &mut u64) {
        let (h, st, z, mask) = random_case::<N, M>(seed);
        let blocks = h.blocks(&mask);
        let op = || Rhs {
            h: &h,
            blocks: &blocks,
            st: &st,
            z: &z,
        };
        let want = rhs_bits(&operator_forms(&h, &blocks, &st, &z));
        assert_eq!(rhs_bits(&hrc_model::simd::dispatch(op())), want);
        #[cfg(target_arch = "x86_64")]
        {
            use hrc_model::simd::dispatch_with;
            assert_eq!(rhs_bits(&dispatch_with(None, op())), want, "baseline copy");
            if let Some(v3) = pulp::x86::V3::try_new() {
                assert_eq!(rhs_bits(&dispatch_with(Some(v3), op())), want, "AVX2 copy");
            }
        }
    }

    /// The sweep's and the costate's right-hand sides give the bits of their nalgebra operator
    /// forms, in the AVX2 copy of the dispatch and in the baseline one, for the three state sizes
    /// of `hrc_planner::plan_interaction` (the 9-state one takes the out-of-line product).
    #[test]
    fn the_right_hand_sides_are_the_operator_forms_bit_for_bit_in_both_copies() {
        let mut seed = 4;
        for _ in 0..300 {
            check_rhs::<3, 1>(&mut seed);
            check_rhs::<6, 2>(&mut seed);
            check_rhs::<9, 3>(&mut seed);
        }
    }
}
