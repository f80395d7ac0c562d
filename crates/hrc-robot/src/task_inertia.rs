//! The inverse task-space inertia `Λ⁻¹(q) = J(q) M(q)⁻¹ J(q)ᵀ` of a frame (Khatib 1987: `Λ` is
//! the operational-space inertia): the effective mass of ISO/TS 15066's transient contact
//! (`hrc-safety`) and the task inertia of the task-space impedance law (`hrc-control`).
//!
//! One kinematics pass, shared by everything it returns:
//!
//! ```text
//! M = L Lᵀ          CRBA, then Cholesky (left-looking, in nalgebra's order: the same bits)
//! Y = L⁻¹ Jᵀ        forward substitution, n × n_e
//! Λ⁻¹ = Yᵀ Y        symmetric and positive semi-definite by construction
//! ```
//!
//! `YᵀY` needs one triangular solve per task row where `Jᵀ · (M⁻¹ Jᵀ)` needs two and a
//! symmetrisation; its numbers differ from that form's by rounding only (a few ulps,
//! `tests::agrees_with_the_explicit_inverse`). Allocation-free after [`InverseTaskInertia::new`].

use nalgebra::{DMatrix, Matrix6, Vector3, Vector6};

use crate::algorithms::{check_q, check_task_dim, crba_pass, jacobian_after_fk};
use crate::data::RobotData;
use crate::error::{Result, RobotError};
use crate::model::{FrameId, RobotModel};

/// `Λ⁻¹ = J M⁻¹ Jᵀ` of one frame and task dimension, with the buffers it is computed in.
///
/// [`InverseTaskInertia::update`] fills it at one configuration, and leaves `data.mass` (`M(q)`),
/// `data.jacobian` (the frame Jacobian, 6×n) and the kinematics of `q` in the [`RobotData`] it was
/// given, as [`crate::crba`] and [`crate::frame_jacobian`] would (bit for bit).
#[derive(Debug, Clone)]
pub struct InverseTaskInertia {
    frame: FrameId,
    n: usize,
    n_e: usize,
    /// `L` of `M = L Lᵀ` (n×n, column-major; the strict upper triangle holds garbage).
    l: Vec<f64>,
    /// `Y = L⁻¹ Jᵀ` (n×n_e, row by row: `y[i·n_e + c]`).
    y: Vec<f64>,
    /// Scratch of length n for [`InverseTaskInertia::task_image`].
    z: Vec<f64>,
    /// `Λ⁻¹` in the top-left n_e×n_e block, zero elsewhere.
    value: Matrix6<f64>,
    /// The frame's position `p_f(q)` (m, world).
    position: Vector3<f64>,
}

impl InverseTaskInertia {
    /// The buffers for `frame` of `model` and the first `n_e` rows of its Jacobian (`1..=6`: the
    /// linear velocity's `n_e ≤ 3` components, then the angular ones).
    pub fn new(model: &RobotModel, frame: FrameId, n_e: usize) -> Result<Self> {
        model.frame(frame)?;
        check_task_dim(n_e)?;
        let n = model.dof();
        Ok(Self {
            frame,
            n,
            n_e,
            l: vec![0.0; n * n],
            y: vec![0.0; n * n_e],
            z: vec![0.0; n],
            value: Matrix6::zeros(),
            position: Vector3::zeros(),
        })
    }

    /// Computes `Λ⁻¹` at `q` (and `M(q)`, the frame Jacobian and the kinematics in `data`).
    ///
    /// # Errors
    /// A `data` or `q` of the wrong size or a non-finite entry of `q` (named), a model of another
    /// size than [`Self::new`]'s, or [`RobotError::InvalidParameter`] naming `q` when `M(q)` is not
    /// positive definite (bodies that leave a joint without inertia at this `q`). After an error
    /// the results mean nothing until the next successful update.
    pub fn update(&mut self, model: &RobotModel, data: &mut RobotData, q: &[f64]) -> Result<()> {
        check_q(model, data, q)?;
        if model.dof() != self.n {
            return Err(RobotError::DimensionMismatch {
                what: "model (InverseTaskInertia from another model)",
                expected: self.n,
                found: model.dof(),
            });
        }
        crba_pass(model, data, q);
        self.position = jacobian_after_fk(model, data, self.frame);
        self.factor(&data.mass, q)?;
        match self.n_e {
            1 => self.project::<1>(data),
            2 => self.project::<2>(data),
            3 => self.project::<3>(data),
            4 => self.project::<4>(data),
            5 => self.project::<5>(data),
            _ => self.project::<6>(data),
        }
        Ok(())
    }

    /// `Y = L⁻¹ Jᵀ` and `Λ⁻¹ = Yᵀ Y` for `K = n_e` (a constant, so that the loops over the task
    /// rows unroll).
    fn project<const K: usize>(&mut self, data: &RobotData) {
        // Row i of Y = joint i: the first K entries of column i of the 6×n Jacobian.
        for (y, jcol) in self
            .y
            .chunks_exact_mut(K)
            .zip(data.jacobian.as_slice().chunks_exact(6))
        {
            y.copy_from_slice(&jcol[..K]);
        }
        forward_substitute_rows::<K>(&self.l, self.n, &mut self.y);
        // Λ⁻¹ = Yᵀ Y, each entry summed over the rows in order.
        let mut acc = [[0.0; K]; K];
        for y in self.y.chunks_exact(K) {
            for r in 0..K {
                for c in r..K {
                    acc[r][c] += y[r] * y[c];
                }
            }
        }
        for r in 0..K {
            for c in r..K {
                self.value[(r, c)] = acc[r][c];
                self.value[(c, r)] = acc[r][c];
            }
        }
    }

    /// `L` of `M = L Lᵀ`; the error names `q` (its largest entry) when `M` is not positive
    /// definite.
    fn factor(&mut self, mass: &DMatrix<f64>, q: &[f64]) -> Result<()> {
        self.l.copy_from_slice(mass.as_slice());
        if cholesky_lower(&mut self.l, self.n) {
            return Ok(());
        }
        Err(RobotError::InvalidParameter {
            name: "q",
            value: q.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            reason: "the mass matrix M(q) is not positive definite",
        })
    }

    /// `Λ⁻¹` (1/kg for the linear rows) in the top-left `n_e × n_e` block; the rest is zero.
    pub fn matrix(&self) -> &Matrix6<f64> {
        &self.value
    }

    /// The frame's position `p_f(q)` (m, world) at the last [`Self::update`].
    pub fn position(&self) -> Vector3<f64> {
        self.position
    }

    /// The task dimension `n_e`.
    pub fn task_dim(&self) -> usize {
        self.n_e
    }

    /// `J M⁻¹ b` (the first `n_e` components; the rest zero) at the last [`Self::update`] (which
    /// must have succeeded for the value to mean anything; it never panics), for a
    /// joint-space `b` of length n (a torque: the task acceleration it causes), as `Yᵀ (L⁻¹ b)`.
    ///
    /// # Errors
    /// A `b` whose length is not n.
    pub fn task_image(&mut self, b: &[f64]) -> Result<Vector6<f64>> {
        crate::error::check_len("b", b, self.n)?;
        self.z.copy_from_slice(b);
        forward_substitute_rows::<1>(&self.l, self.n, &mut self.z);
        let mut out = Vector6::zeros();
        for (y, z) in self.y.chunks_exact(self.n_e).zip(&self.z) {
            for (o, yc) in out.iter_mut().zip(y) {
                *o += yc * z;
            }
        }
        Ok(out)
    }
}

/// `M = L Lᵀ` in place (n×n column-major, only the lower triangle read), left-looking as
/// nalgebra's `Cholesky::new` computes it (the same operations in the same order, so the same
/// bits: `tests::the_factor_is_nalgebras_bit_for_bit`). False where a pivot is not `> 0` (nalgebra's
/// `None`); the buffer then holds garbage.
fn cholesky_lower(l: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let (done, rest) = l.split_at_mut(j * n);
        let col_j = &mut rest[j..n];
        for col_k in done.chunks_exact(n) {
            let below = &col_k[j..];
            let factor = -below[0];
            for (x, y) in col_j.iter_mut().zip(below) {
                *x += factor * y;
            }
        }
        let Some((diag, below)) = col_j.split_first_mut() else {
            return false;
        };
        // nalgebra's `None`: a zero, negative or NaN pivot.
        let positive = *diag > 0.0;
        if !positive {
            return false;
        }
        let denom = diag.sqrt();
        *diag = denom;
        for x in below {
            *x /= denom;
        }
    }
    true
}

/// `B ← L⁻¹ B` for the n×K matrix `B` stored row by row (`b[i·K + c]`): column by column the
/// operations of nalgebra's `solve_lower_triangular` in its order (so its bits), the K columns
/// interleaved.
fn forward_substitute_rows<const K: usize>(l: &[f64], n: usize, b: &mut [f64]) {
    if n == 0 {
        return;
    }
    for (i, col) in l.chunks_exact(n).enumerate() {
        let (head, tail) = b.split_at_mut((i + 1) * K);
        let bi = &mut head[i * K..];
        for x in bi.iter_mut() {
            *x /= col[i];
        }
        for (row, lr) in tail.chunks_exact_mut(K).zip(&col[i + 1..]) {
            for (x, c) in row.iter_mut().zip(bi.iter()) {
                *x += -c * lr;
            }
        }
    }
}

#[cfg(test)]
#[path = "task_inertia_tests.rs"]
mod tests;
