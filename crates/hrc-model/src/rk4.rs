//! The classical fourth-order Runge–Kutta step, for every fixed-step integration of the workspace.
//!
//! ```text
//! k₁ = f(t, y),  k₂ = f(t + h/2, y + h/2 k₁),  k₃ = f(t + h/2, y + h/2 k₂),  k₄ = f(t + h, y + h k₃)
//! y(t + h) = y + h/6 (k₁ + 2k₂ + 2k₃ + k₄)
//! ```
//!
//! The operation order above is the one every caller's outputs are pinned to; do not reorder it.

use std::ops::{Add, Mul};

/// Stage time offsets `c_s` (as fractions of `h`) of the four stages.
pub const STAGE_OFFSETS: [f64; 4] = [0.0, 0.5, 0.5, 1.0];

/// One RK4 step of `ẏ = f(stage, y)` from `y` over `h` (s) for a `Copy` vector type (e.g. a
/// nalgebra `SVector`): `f` receives the stage index `s ∈ 0..4` (its time is
/// `t + STAGE_OFFSETS[s] · h`) and the stage state. No allocation for a `Copy` type.
#[inline(always)]
pub fn step<Y, F>(y: &Y, h: f64, mut f: F) -> Y
where
    Y: Copy + Add<Output = Y> + Mul<f64, Output = Y>,
    F: FnMut(usize, &Y) -> Y,
{
    let k1 = f(0, y);
    let y2 = *y + k1 * (0.5 * h);
    let k2 = f(1, &y2);
    let y3 = *y + k2 * (0.5 * h);
    let k3 = f(2, &y3);
    let y4 = *y + k3 * h;
    let k4 = f(3, &y4);
    *y + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_a_quartic_and_fourth_order_on_exp() {
        // ẏ = 4t³ from t = 0: y(h) = h⁴ exactly (RK4 integrates quartics in t exactly).
        let h = 0.3;
        let y = step(&0.0f64, h, |s, _| 4.0 * (STAGE_OFFSETS[s] * h).powi(3));
        assert!((y - h.powi(4)).abs() < 1e-15, "{y}");
        // ẏ = y: local error h⁵/120 to leading order.
        for h in [0.1, 0.05] {
            let y = step(&1.0f64, h, |_, y| *y);
            let err = (y - f64::exp(h)).abs();
            assert!((err / h.powi(5) - 1.0 / 120.0).abs() < 1e-3, "{h}: {err}");
        }
    }
}
