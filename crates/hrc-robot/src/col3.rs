//! The 3×3 products of the dynamics passes in column form, on `[f64; 4]` lanes (one column of a
//! `Matrix3` per lane group, the fourth lane unused), which the compiler turns into packed
//! SSE2/AVX operations.
//!
//! Each lane computes the products and sums of nalgebra's own `Matrix3 * Matrix3` and
//! `Matrix3 * Vector3` (`gemm` → `gemv` column by column: `((a₀ x₀ + a₁ x₁) + a₂ x₂)`), in the same
//! order and without fused multiply-adds, so the results are bit for bit nalgebra's; only the
//! instruction count changes (callgrind, `scripts/instructions.sh`). The unit tests compare
//! bit patterns against nalgebra on random matrices.

use nalgebra::{Matrix3, Vector3};

type L = [f64; 4];

#[inline(always)]
fn col(m: &Matrix3<f64>, j: usize) -> L {
    let s = m.as_slice();
    [s[3 * j], s[3 * j + 1], s[3 * j + 2], 0.0]
}

/// `(a x + b y) + c z`, lane by lane.
#[inline(always)]
fn lin3(a: &L, x: f64, b: &L, y: f64, c: &L, z: f64) -> L {
    std::array::from_fn(|i| a[i] * x + b[i] * y + c[i] * z)
}

#[inline(always)]
fn cols(m: &Matrix3<f64>) -> [L; 3] {
    [col(m, 0), col(m, 1), col(m, 2)]
}

#[inline(always)]
fn mat(c: &[L; 3]) -> Matrix3<f64> {
    Matrix3::from_column_slice(&[
        c[0][0], c[0][1], c[0][2], c[1][0], c[1][1], c[1][2], c[2][0], c[2][1], c[2][2],
    ])
}

/// The columns of `a b`.
#[inline(always)]
fn mul_cols(a: &[L; 3], b: &Matrix3<f64>) -> [L; 3] {
    std::array::from_fn(|j| lin3(&a[0], b[(0, j)], &a[1], b[(1, j)], &a[2], b[(2, j)]))
}

/// `a b`, bit for bit nalgebra's `a * b`.
#[inline(always)]
pub(crate) fn mat3_mul(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Matrix3<f64> {
    mat(&mul_cols(&cols(a), b))
}

/// `a v + t`, bit for bit nalgebra's `a * v + t`.
#[inline(always)]
pub(crate) fn mat3_vec_add(a: &Matrix3<f64>, v: &Vector3<f64>, t: &Vector3<f64>) -> Vector3<f64> {
    let c = cols(a);
    let r = lin3(&c[0], v.x, &c[1], v.y, &c[2], v.z);
    Vector3::new(r[0] + t.x, r[1] + t.y, r[2] + t.z)
}

/// The upper-triangle columns `V_j[i] = Σ_k (r m)[i, k] r[j, k]` (`i ≤ j` meaningful) of
/// `r m rᵀ`, the sums in `sym_sandwich`'s order.
#[inline(always)]
fn sandwich_cols(r: &Matrix3<f64>, m: &Matrix3<f64>) -> [L; 3] {
    let t = mul_cols(&cols(r), m);
    std::array::from_fn(|j| lin3(&t[0], r[(j, 0)], &t[1], r[(j, 1)], &t[2], r[(j, 2)]))
}

/// The symmetric matrix whose upper triangle is that of the columns `v`.
#[inline(always)]
fn sym_from_upper(v: &[L; 3]) -> [L; 3] {
    [
        [v[0][0], v[1][0], v[2][0], 0.0],
        [v[1][0], v[1][1], v[2][1], 0.0],
        [v[2][0], v[2][1], v[2][2], 0.0],
    ]
}

/// `r m rᵀ` for a symmetric `m`, symmetric by construction: bit for bit
/// `crate::spatial::sym_sandwich_scalar`'s loop (the test's reference of [`origin_form`]'s part).
#[cfg(test)]
pub(crate) fn sym_sandwich(r: &Matrix3<f64>, m: &Matrix3<f64>) -> Matrix3<f64> {
    mat(&sym_from_upper(&sandwich_cols(r, m)))
}

/// The world (origin-form) rotational inertia and first moment of a body with mass `mass`,
/// centre of mass `com` and inertia about it `inertia` (body frame), placed at `(rot, trans)`:
/// `c = R com + p`, `I_o = R I Rᵀ + m (|c|² 1 − c cᵀ)`, `m c`; the operations and their order
/// those of `Inertia::to_origin_form_in`'s scalar form (diagonal terms added first, then
/// `(m cᵢ) cⱼ` subtracted from every entry).
#[inline(always)]
pub(crate) fn origin_form(
    rot: &Matrix3<f64>,
    trans: &Vector3<f64>,
    com: &Vector3<f64>,
    mass: f64,
    inertia: &Matrix3<f64>,
) -> (Vector3<f64>, Matrix3<f64>) {
    let c = mat3_vec_add(rot, com, trans);
    let mut io = sym_from_upper(&sandwich_cols(rot, inertia));
    let c2 = c.norm_squared();
    let mc: L = std::array::from_fn(|i| if i < 3 { mass * c[i] } else { 0.0 });
    for (j, colj) in io.iter_mut().enumerate() {
        colj[j] += mass * c2;
        let cj = c[j];
        *colj = std::array::from_fn(|i| colj[i] - mc[i] * cj);
    }
    (c * mass, mat(&io))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rnd(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }

    fn bits(m: &Matrix3<f64>) -> Vec<u64> {
        m.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn the_lane_forms_give_nalgebras_bits() {
        let mut seed = 11u64;
        for k in 0..2000 {
            let mut a = Matrix3::from_fn(|_, _| rnd(&mut seed) * 3.0);
            let b = Matrix3::from_fn(|_, _| rnd(&mut seed));
            if k % 5 == 0 {
                a[(1, 2)] = 0.0; // exact zeros and negative zeros too
                a[(0, 0)] = -0.0;
            }
            let l = Matrix3::from_fn(|_, _| rnd(&mut seed));
            let sym = l * l.transpose();
            let v = Vector3::new(rnd(&mut seed), rnd(&mut seed), rnd(&mut seed));
            let t = Vector3::new(rnd(&mut seed), rnd(&mut seed), rnd(&mut seed));
            assert_eq!(bits(&mat3_mul(&a, &b)), bits(&(a * b)));
            let mv = mat3_vec_add(&a, &v, &t);
            let want = a * v + t;
            assert!(mv
                .iter()
                .zip(want.iter())
                .all(|(x, y)| x.to_bits() == y.to_bits()));
            let rot = *nalgebra::Rotation3::from_euler_angles(
                6.0 * rnd(&mut seed),
                6.0 * rnd(&mut seed),
                6.0 * rnd(&mut seed),
            )
            .matrix();
            assert_eq!(
                bits(&sym_sandwich(&rot, &sym)),
                bits(&crate::spatial::sym_sandwich_scalar(&rot, &sym))
            );
            let body = crate::spatial::Inertia::new(1.0 + rnd(&mut seed), v, sym);
            let x = crate::spatial::Se3::new(rot, t);
            let (mc, io) = origin_form(&rot, &t, &body.com, body.mass, &body.inertia);
            let want = crate::spatial::to_origin_form_scalar(&body, &x);
            assert_eq!(bits(&io), bits(&want.io));
            assert!(mc
                .iter()
                .zip(want.mc.iter())
                .all(|(x, y)| x.to_bits() == y.to_bits()));
        }
    }
}
