//! Time-varying parameter matrices (`M_imp(t)`, `K_d(t)`, …) given at knots.

use nalgebra::{DMatrix, SMatrix};
use serde::{Deserialize, Serialize};

use crate::ModelError;

/// How a [`MatrixSchedule`] moves between its knots `t_i < t_{i+1}`.
///
/// With `s = (t − t_i)/(t_{i+1} − t_i) ∈ [0, 1]` and values `V_i`:
/// - `Linear`: `V(t) = V_i + s (V_{i+1} − V_i)`, continuous, with kinks at the knots.
/// - `Hold`: `V(t) = V_i` on `[t_i, t_{i+1})`, a zero-order hold that jumps at the knots.
/// - `Smooth`: `V(t) = V_i + σ(s) (V_{i+1} − V_i)` with the quintic smoothstep
///   `σ(s) = 6s⁵ − 15s⁴ + 10s³`, which is C² with zero first and second derivatives at every knot, so
///   that nothing driven by the parameters (torques, forces) jumps when a phase changes.
///
/// Before the first knot and after the last one, the end values are held.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Interp {
    /// Piecewise linear.
    #[default]
    Linear,
    /// Zero-order hold.
    Hold,
    /// Quintic smoothstep (C²).
    Smooth,
}

impl Interp {
    /// The blending weight `σ(s)` for `s ∈ [0, 1]`.
    #[inline]
    pub fn weight(self, s: f64) -> f64 {
        match self {
            Interp::Linear => s,
            Interp::Hold => 0.0,
            Interp::Smooth => s * s * s * (10.0 + s * (-15.0 + 6.0 * s)),
        }
    }
}

/// A matrix-valued function of time, either constant or given by values at knots with an [`Interp`]
/// rule. All values share one shape; they are stored column-major in one flat buffer so that
/// evaluation allocates nothing.
#[derive(Debug, Clone, PartialEq)]
pub struct MatrixSchedule {
    rows: usize,
    cols: usize,
    times: Vec<f64>,
    values: Vec<f64>,
    interp: Interp,
}

impl MatrixSchedule {
    /// A constant matrix.
    pub fn constant(m: DMatrix<f64>) -> Self {
        Self {
            rows: m.nrows(),
            cols: m.ncols(),
            times: vec![0.0],
            values: m.as_slice().to_vec(),
            interp: Interp::Hold,
        }
    }

    /// A time-varying matrix with `values[i]` at `times[i]`.
    ///
    /// `what` is the key path used in errors (e.g. `impedance.K`). The times must be finite and strictly
    /// increasing, there must be as many values as times (at least one), and all values must have the same
    /// shape.
    pub fn new(
        what: &str,
        times: Vec<f64>,
        values: Vec<DMatrix<f64>>,
        interp: Interp,
    ) -> Result<Self, ModelError> {
        if times.is_empty() {
            return Err(ModelError::InvalidSchedule {
                what: what.into(),
                reason: "expected at least one knot in `times`, found none".into(),
            });
        }
        if times.len() != values.len() {
            return Err(ModelError::InvalidSchedule {
                what: what.into(),
                reason: format!(
                    "expected as many `values` as `times` ({}), found {}",
                    times.len(),
                    values.len()
                ),
            });
        }
        for (i, t) in times.iter().enumerate() {
            if !t.is_finite() {
                return Err(ModelError::NonFinite {
                    what: format!("{what}.times"),
                    value: *t,
                    location: format!("index {i}"),
                });
            }
        }
        for (i, w) in times.windows(2).enumerate() {
            if w[1] <= w[0] {
                return Err(ModelError::InvalidSchedule {
                    what: what.into(),
                    reason: format!(
                        "`times` must be strictly increasing, but times[{}] = {} follows times[{}] = {}",
                        i + 1,
                        w[1],
                        i,
                        w[0]
                    ),
                });
            }
        }
        let (rows, cols) = values[0].shape();
        let mut flat = Vec::with_capacity(rows * cols * values.len());
        for (i, v) in values.iter().enumerate() {
            if v.shape() != (rows, cols) {
                return Err(ModelError::DimensionMismatch {
                    what: format!("{what}.values[{i}]"),
                    expected: format!("a {rows}×{cols} matrix like values[0]"),
                    found: format!("a {}×{} matrix", v.nrows(), v.ncols()),
                });
            }
            flat.extend_from_slice(v.as_slice());
        }
        Ok(Self {
            rows,
            cols,
            times,
            values: flat,
            interp,
        })
    }

    /// `(rows, columns)` of every value.
    pub fn shape(&self) -> (usize, usize) {
        (self.rows, self.cols)
    }

    /// The knot times, in seconds.
    pub fn knots(&self) -> &[f64] {
        &self.times
    }

    /// The interpolation rule.
    pub fn interp(&self) -> Interp {
        self.interp
    }

    /// True when the schedule has a single value.
    pub fn is_constant(&self) -> bool {
        self.times.len() == 1
    }

    /// The stored values, one `DMatrix` per knot.
    pub fn values(&self) -> Vec<DMatrix<f64>> {
        let n = self.rows * self.cols;
        self.values
            .chunks(n)
            .map(|c| DMatrix::from_column_slice(self.rows, self.cols, c))
            .collect()
    }

    /// Index of the piece that contains `t_ref`: `0` before the first knot, `i + 1` on
    /// `[t_i, t_{i+1})`, and `knots().len()` after the last knot.
    #[inline]
    pub fn piece(&self, t_ref: f64) -> usize {
        self.times.partition_point(|&k| k <= t_ref)
    }

    /// True when [`MatrixSchedule::eval_on_piece`] gives the same bits for every `t` that is not
    /// NaN and every `t_ref` of the piece `p` (`p = piece(t_ref)`): before the first knot or after
    /// the last (the held end values), or an interior piece whose two knot values have the same
    /// bits, are finite and hold no `−0.0`, so that `a + w (b − a)` is `a + w · 0 = a` exactly
    /// (`w ≥ 0`; `−0.0 + 0.0` would be `+0.0`).
    pub fn is_constant_on_piece(&self, p: usize) -> bool {
        let k = self.times.len();
        if p == 0 || p >= k {
            return true;
        }
        let n = self.rows * self.cols;
        let a = &self.values[(p - 1) * n..p * n];
        let b = &self.values[p * n..(p + 1) * n];
        a.iter().zip(b).all(|(x, y)| {
            x.to_bits() == y.to_bits() && x.is_finite() && x.to_bits() != (-0.0f64).to_bits()
        })
    }

    /// The value at `t`, using the interpolation formula of the piece that contains `t_ref`. Integrators
    /// pass the midpoint of the current step as `t_ref`, so that a jump of a `Hold` schedule at a knot is
    /// never seen from the wrong side.
    #[inline]
    pub fn eval_on_piece<const R: usize, const C: usize>(
        &self,
        t: f64,
        t_ref: f64,
    ) -> SMatrix<f64, R, C> {
        debug_assert_eq!((R, C), (self.rows, self.cols));
        let n = R * C;
        let k = self.times.len();
        let p = self.piece(t_ref);
        if p == 0 || p >= k {
            let i = if p == 0 { 0 } else { k - 1 };
            return SMatrix::<f64, R, C>::from_column_slice(&self.values[i * n..(i + 1) * n]);
        }
        let i = p - 1;
        let (t_a, t_b) = (self.times[i], self.times[i + 1]);
        let s = ((t - t_a) / (t_b - t_a)).clamp(0.0, 1.0);
        let w = self.interp.weight(s);
        let a = &self.values[i * n..(i + 1) * n];
        let b = &self.values[(i + 1) * n..(i + 2) * n];
        SMatrix::<f64, R, C>::from_fn(|r, c| {
            let j = r + c * R;
            a[j] + w * (b[j] - a[j])
        })
    }

    /// The value at `t` (with the piece chosen by `t` itself: right-continuous at knots).
    #[inline]
    pub fn eval<const R: usize, const C: usize>(&self, t: f64) -> SMatrix<f64, R, C> {
        self.eval_on_piece(t, t)
    }

    /// The value at `t` as a dynamically sized matrix.
    pub fn eval_dyn(&self, t: f64) -> DMatrix<f64> {
        let n = self.rows * self.cols;
        let k = self.times.len();
        let p = self.piece(t);
        if p == 0 || p >= k {
            let i = if p == 0 { 0 } else { k - 1 };
            return DMatrix::from_column_slice(
                self.rows,
                self.cols,
                &self.values[i * n..(i + 1) * n],
            );
        }
        let i = p - 1;
        let s = ((t - self.times[i]) / (self.times[i + 1] - self.times[i])).clamp(0.0, 1.0);
        let w = self.interp.weight(s);
        let a = &self.values[i * n..(i + 1) * n];
        let b = &self.values[(i + 1) * n..(i + 2) * n];
        DMatrix::from_iterator(
            self.rows,
            self.cols,
            a.iter().zip(b).map(|(x, y)| x + w * (y - x)),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix1;

    fn sched(interp: Interp) -> MatrixSchedule {
        MatrixSchedule::new(
            "k",
            vec![1.0, 3.0],
            vec![
                DMatrix::from_element(1, 1, 2.0),
                DMatrix::from_element(1, 1, 6.0),
            ],
            interp,
        )
        .unwrap()
    }

    #[test]
    fn interpolation_rules() {
        let l = sched(Interp::Linear);
        assert_eq!(l.eval::<1, 1>(0.0), Matrix1::new(2.0));
        assert_eq!(l.eval::<1, 1>(2.0), Matrix1::new(4.0));
        assert_eq!(l.eval::<1, 1>(5.0), Matrix1::new(6.0));
        let h = sched(Interp::Hold);
        assert_eq!(h.eval::<1, 1>(2.9), Matrix1::new(2.0));
        assert_eq!(h.eval::<1, 1>(3.0), Matrix1::new(6.0));
        // Evaluated at the knot but on the piece before it: the left limit.
        assert_eq!(h.eval_on_piece::<1, 1>(3.0, 2.5), Matrix1::new(2.0));
        let s = sched(Interp::Smooth);
        assert_eq!(s.eval::<1, 1>(2.0), Matrix1::new(4.0));
        assert!(s.eval::<1, 1>(1.1)[0] < l.eval::<1, 1>(1.1)[0]);
        assert_eq!(s.eval_dyn(2.0)[(0, 0)], 4.0);
    }

    #[test]
    fn bad_schedules_are_errors() {
        let one = DMatrix::from_element(1, 1, 1.0);
        let e = MatrixSchedule::new(
            "impedance.K",
            vec![1.0, 1.0],
            vec![one.clone(), one.clone()],
            Interp::Linear,
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("impedance.K") && e.to_string().contains("strictly increasing")
        );
        let e = MatrixSchedule::new(
            "impedance.K",
            vec![0.0],
            vec![one.clone(), one.clone()],
            Interp::Linear,
        )
        .unwrap_err();
        assert!(e.to_string().contains("as many `values` as `times`"));
        let e = MatrixSchedule::new(
            "impedance.K",
            vec![0.0, 1.0],
            vec![one, DMatrix::zeros(2, 2)],
            Interp::Linear,
        )
        .unwrap_err();
        assert!(e.to_string().contains("values[1]"));
    }
}
