//! The classical fourth-order Runge–Kutta step, for every fixed-step integration of the workspace.
//!
//! ```text
//! k₁ = f(t, y),  k₂ = f(t + h/2, y + h/2 k₁),  k₃ = f(t + h/2, y + h/2 k₂),  k₄ = f(t + h, y + h k₃)
//! y(t + h) = y + h/6 (k₁ + 2k₂ + 2k₃ + k₄)
//! ```
//!
//! The operation order above is the one every caller's outputs are pinned to; do not reorder it.

use std::ops::{Add, Mul};

use nalgebra::DVector;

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

/// Work buffers of [`step_in_place`] for a state of length `len`: the four stage rates and the
/// stage state, allocated once so that a step allocates nothing.
#[derive(Debug, Clone)]
pub struct Scratch {
    k: [DVector<f64>; 4],
    ys: DVector<f64>,
}

impl Scratch {
    /// Buffers for a state of `len` components.
    pub fn new(len: usize) -> Self {
        Self {
            k: std::array::from_fn(|_| DVector::zeros(len)),
            ys: DVector::zeros(len),
        }
    }

    /// The state length these buffers serve.
    pub fn len(&self) -> usize {
        self.ys.len()
    }

    /// True for a zero-length state.
    pub fn is_empty(&self) -> bool {
        self.ys.is_empty()
    }

    /// The rate `k_{s+1}` of stage `s ∈ 0..4` of the last step (stage 0 only when the step
    /// evaluated it: [`step_in_place`]).
    pub fn rate(&self, stage: usize) -> &DVector<f64> {
        &self.k[stage]
    }
}

/// [`step`] in place for a dynamically sized state `y` (length [`Scratch::len`]): `f(s, y_s, k)`
/// writes the rate `k = ẏ` at stage `s ∈ 0..4` (time `t + STAGE_OFFSETS[s] · h`) and stage state
/// `y_s`; the first stage is evaluated at `y` itself. Same operation order as [`step`], so a state
/// kept in a vector integrates bit for bit as the `Copy` form. An error from `f` stops the step and
/// leaves `y` unchanged. No allocation.
#[inline]
pub fn step_in_place<E, F>(y: &mut DVector<f64>, h: f64, w: &mut Scratch, mut f: F) -> Result<(), E>
where
    F: FnMut(usize, &DVector<f64>, &mut DVector<f64>) -> Result<(), E>,
{
    let [k1, k2, k3, k4] = &mut w.k;
    f(0, y, k1)?;
    later_stages(y, h, k1, [k2, k3, k4], &mut w.ys, f)
}

/// [`step_in_place`] with the first stage's rate `k1 = f(0, y)` already known (a caller that
/// evaluates the rate at the step's start for its own use); `f` is called for stages 1–3 only.
#[inline]
pub fn step_in_place_given_first<E, F>(
    y: &mut DVector<f64>,
    h: f64,
    k1: &DVector<f64>,
    w: &mut Scratch,
    f: F,
) -> Result<(), E>
where
    F: FnMut(usize, &DVector<f64>, &mut DVector<f64>) -> Result<(), E>,
{
    let [_, k2, k3, k4] = &mut w.k;
    later_stages(y, h, k1, [k2, k3, k4], &mut w.ys, f)
}

/// Stages 1–3 from `k1`, then `y ← y + h/6 (k₁ + 2k₂ + 2k₃ + k₄)`.
#[inline(always)]
fn later_stages<E, F>(
    y: &mut DVector<f64>,
    h: f64,
    k1: &DVector<f64>,
    [k2, k3, k4]: [&mut DVector<f64>; 3],
    ys: &mut DVector<f64>,
    mut f: F,
) -> Result<(), E>
where
    F: FnMut(usize, &DVector<f64>, &mut DVector<f64>) -> Result<(), E>,
{
    debug_assert_eq!(y.len(), ys.len(), "rk4 scratch size");
    // ys = y + c k, by iterators (no bounds checks in the loop).
    let stage = |ys: &mut DVector<f64>, y: &DVector<f64>, k: &DVector<f64>, c: f64| {
        let (y, k) = (y.as_slice(), k.as_slice());
        for ((s, y), k) in ys.as_mut_slice().iter_mut().zip(y).zip(k) {
            *s = y + k * c;
        }
    };
    stage(ys, y, k1, 0.5 * h);
    f(1, ys, k2)?;
    stage(ys, y, k2, 0.5 * h);
    f(2, ys, k3)?;
    stage(ys, y, k3, h);
    f(3, ys, k4)?;
    let w6 = h / 6.0;
    let ks = (k1.as_slice().iter())
        .zip(k2.as_slice())
        .zip(k3.as_slice())
        .zip(k4.as_slice());
    for (y, (((a, b), c), d)) in y.as_mut_slice().iter_mut().zip(ks) {
        *y += (a + b * 2.0 + c * 2.0 + d) * w6;
    }
    Ok(())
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

    #[test]
    fn the_slice_form_is_the_copy_form_bit_for_bit() {
        // A damped pendulum q̈ = −sin q − 0.3 q̇ with a stage-dependent forcing, as [q, q̇].
        let rate = |s: usize, q: f64, v: f64| [v, -q.sin() - 0.3 * v + 0.1 * STAGE_OFFSETS[s]];
        let h = 0.013;
        let mut y = DVector::from_vec(vec![0.7, -0.2]);
        let mut w = Scratch::new(2);
        let mut yc = nalgebra::Vector2::new(0.7, -0.2);
        for _ in 0..200 {
            let start = y.clone();
            step_in_place::<(), _>(&mut y, h, &mut w, |s, ys, k| {
                k.copy_from_slice(&rate(s, ys[0], ys[1]));
                Ok(())
            })
            .unwrap();
            yc = step(&yc, h, |s, y| nalgebra::Vector2::from(rate(s, y[0], y[1])));
            assert_eq!(y[0].to_bits(), yc[0].to_bits());
            assert_eq!(y[1].to_bits(), yc[1].to_bits());
            assert_eq!(w.rate(0).as_slice(), rate(0, start[0], start[1]));
            // Given the first stage, the same step.
            let mut y2 = start.clone();
            let k1 = w.rate(0).clone();
            step_in_place_given_first::<(), _>(&mut y2, h, &k1, &mut w, |s, ys, k| {
                assert!(s > 0);
                k.copy_from_slice(&rate(s, ys[0], ys[1]));
                Ok(())
            })
            .unwrap();
            assert_eq!(y2, y);
        }
        // An error from a stage leaves the state as it was.
        let before = y.clone();
        let r = step_in_place(&mut y, h, &mut w, |s, _, k| {
            k.fill(1.0);
            if s == 2 {
                Err("stage 2")
            } else {
                Ok(())
            }
        });
        assert_eq!(r, Err("stage 2"));
        assert_eq!(y, before);
    }
}
