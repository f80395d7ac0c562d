//! Damped least squares: the one damping schedule and the closed-form 2×2 smallest singular value
//! shared by the redundancy resolution, the offline reference (`hrc-sim`) and the online mode.
//!
//! ```text
//! J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹,   λ² = λ_max² (1 − (σ_min/ε)²)  if σ_min < ε,   0 otherwise
//! ```
//!
//! (Nakamura & Hanafusa 1986): the damping ramps continuously from 0 at `σ_min = ε` to `λ_max²`
//! at a singularity. For general sizes use nalgebra's SVD (`singular_values`); the 2×2 closed form
//! here is cheaper, allocation-free and its rounding is pinned by the reference outputs.

use nalgebra::Matrix2;

/// The damping `λ²` (units of `σ²`, e.g. m²) of the damped pseudo-inverse for the smallest singular
/// value `sigma_min` of `J`: `max_damping² (1 − (σ_min/ε)²)` below `threshold` ε, else 0.
/// A NaN `sigma_min` gives 0 (no damping).
#[inline]
pub fn damping2(sigma_min: f64, threshold: f64, max_damping: f64) -> f64 {
    if sigma_min < threshold {
        max_damping * max_damping * (1.0 - (sigma_min / threshold).powi(2))
    } else {
        0.0
    }
}

/// The smallest singular value of a 2×2 matrix in closed form:
/// `σ_min = |det J| / σ_max`, `σ_max² = ½ (‖J‖_F² + √(‖J‖_F⁴ − 4 det²J))`; 0 for the zero matrix.
#[inline]
pub fn min_singular_value2(j: &Matrix2<f64>) -> f64 {
    let f2 = j.norm_squared();
    let det = j.determinant();
    let disc = (f2 * f2 - 4.0 * det * det).max(0.0).sqrt();
    let smax2 = 0.5 * (f2 + disc);
    if smax2 > 0.0 {
        det.abs() / smax2.sqrt()
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damping_ramps_from_zero_at_threshold_to_max_at_singularity() {
        assert_eq!(damping2(0.05, 0.05, 0.04), 0.0);
        assert_eq!(damping2(1.0, 0.05, 0.04), 0.0);
        assert_eq!(damping2(0.0, 0.05, 0.04), 0.04 * 0.04);
        let mid = damping2(0.025, 0.05, 0.04);
        assert!((mid - 0.75 * 0.04 * 0.04).abs() < 1e-18, "{mid}");
        assert_eq!(damping2(f64::NAN, 0.05, 0.04), 0.0);
    }

    #[test]
    fn closed_form_matches_svd() {
        for m in [
            Matrix2::new(1.0, 2.0, 3.0, 4.0),
            Matrix2::new(-0.3, 0.7, 0.2, 0.1),
            Matrix2::new(1.0, 2.0, 2.0, 4.0),
        ] {
            let svd = m.svd(false, false).singular_values.min();
            assert!((min_singular_value2(&m) - svd).abs() < 1e-12, "{m}");
        }
        assert_eq!(min_singular_value2(&Matrix2::zeros()), 0.0);
    }
}
