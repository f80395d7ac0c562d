//! The unified human–robot interaction model (paper Section III, eqs. `4`, `Human_timeD`,
//! `ImpState`, `xdot`).
//!
//! Human: `K_d(t) ḟ_h + K_p(t) f_h = k_e(t) x_d` (eq. `4`), with `x_d = x_imp` (the paper's `ξ = X_d`).
//! Robot impedance: `M_imp(t) ẍ_imp + B_imp(t) ẋ_imp + K_imp(t) x_imp = f_h` (eq. `impedance_model`).
//! With `X = [x_imp; ẋ_imp; f_h] ∈ ℝ^{3 n_e}` and the free input `u ∈ ℝ^{n_e}` these merge into
//!
//! ```text
//!        ⎡      0             I              0       ⎤       ⎡0⎤
//!   Ẋ =  ⎢ −M_imp⁻¹K_imp  −M_imp⁻¹B_imp      0       ⎥ X  +  ⎢I⎥ u        (eq. `xdot`)
//!        ⎣  K_d⁻¹ k_e         0          −K_d⁻¹ K_p  ⎦       ⎣0⎦
//! ```
//!
//! As in the paper, `u` is the optimized input and is left free (the paper's remark `u = M_imp⁻¹ f_h`
//! under eq. `ImpState` is not imposed); see `docs/DERIVATION.md`.

use nalgebra::{DMatrix, DVector, SMatrix};

use crate::bounded::{check_magnitudes, singular_values, symmetric_eigenvalues};
use crate::linalg::{cond1, try_inverse};
use crate::schedule::MatrixSchedule;
use crate::system::{Coefficients, LtvSystem};
use crate::ModelError;

mod regions;

/// Condition number above which a matrix that must be inverted is rejected.
pub const MAX_CONDITION: f64 = 1e12;

/// Robot impedance parameters (paper eq. `impedance_model`), each `n_e × n_e`.
#[derive(Debug, Clone, PartialEq)]
#[allow(non_snake_case)]
pub struct Impedance {
    /// Apparent mass `M_imp(t)` in kg; must be invertible (it need not be definite: the paper's is not).
    pub M: MatrixSchedule,
    /// Damping `B_imp(t)` in N·s/m.
    pub B: MatrixSchedule,
    /// Stiffness `K_imp(t)` in N/m.
    pub K: MatrixSchedule,
}

/// Human arm impedance parameters (paper eq. `4`), each `n_e × n_e`.
#[derive(Debug, Clone, PartialEq)]
#[allow(non_snake_case)]
pub struct Human {
    /// Human damping gain `K_d(t)` in s (multiplies `ḟ_h`); must be invertible.
    pub Kd: MatrixSchedule,
    /// Human stiffness gain `K_p(t)`, dimensionless (multiplies `f_h`).
    pub Kp: MatrixSchedule,
    /// Human control gain `k_e(t)` in N/m (multiplies `x_d`).
    pub ke: MatrixSchedule,
}

/// Cost weights of `E = ½ ∫ (XᵀQX + 2XᵀSu + uᵀRu) dt` (paper eq. `ZEqnNum481895`; `S` from the paper's
/// first arXiv version).
#[derive(Debug, Clone, PartialEq)]
#[allow(non_snake_case)]
pub struct Cost {
    /// `Q(t)`, `3n_e × 3n_e`, symmetric positive semidefinite.
    pub Q: MatrixSchedule,
    /// `R(t)`, `n_e × n_e`, symmetric positive definite.
    pub R: MatrixSchedule,
    /// Optional cross term `S(t)`, `3n_e × n_e`; `Q − S R⁻¹ Sᵀ` must be positive semidefinite.
    pub S: Option<MatrixSchedule>,
}

/// The unified interaction model for a task space of dimension `n_e ∈ {1, 2, 3}`.
#[derive(Debug, Clone, PartialEq)]
pub struct InteractionModel {
    n_e: usize,
    /// Robot impedance.
    pub impedance: Impedance,
    /// Human model.
    pub human: Human,
    /// Cost weights.
    pub cost: Cost,
}

fn check_shape(what: &str, s: &MatrixSchedule, rows: usize, cols: usize) -> Result<(), ModelError> {
    let (r, c) = s.shape();
    if (r, c) != (rows, cols) {
        return Err(ModelError::DimensionMismatch {
            what: what.into(),
            expected: format!("a {rows}×{cols} matrix"),
            found: format!("a {r}×{c} matrix"),
        });
    }
    for (k, v) in s.values().iter().enumerate() {
        for j in 0..c {
            for i in 0..r {
                let x = v[(i, j)];
                if !x.is_finite() {
                    let at = if s.is_constant() {
                        String::new()
                    } else {
                        format!("values[{k}], ")
                    };
                    return Err(ModelError::NonFinite {
                        what: what.into(),
                        value: x,
                        location: format!("{at}row {i}, column {j}"),
                    });
                }
            }
        }
    }
    check_magnitudes(what, s)
}

/// Smallest eigenvalue of the symmetric part of a matrix (NaN when the bounded decomposition does
/// not converge, which every definiteness test then rejects), and its largest asymmetry.
fn sym_check(m: &DMatrix<f64>) -> (f64, f64) {
    let asym = (m - m.transpose()).amax();
    let min = symmetric_eigenvalues(m)
        .map(|ev| ev.into_iter().fold(f64::INFINITY, f64::min))
        .unwrap_or(f64::NAN);
    (min, asym)
}

impl InteractionModel {
    /// Builds the model and checks shapes and finiteness (`n_e ∈ {1,2,3}`; impedance and human matrices
    /// `n_e×n_e`, `Q` `3n_e×3n_e`, `R` `n_e×n_e`, `S` `3n_e×n_e`). Definiteness and invertibility depend on
    /// the horizon and are checked by [`InteractionModel::validate`].
    pub fn new(
        n_e: usize,
        impedance: Impedance,
        human: Human,
        cost: Cost,
    ) -> Result<Self, ModelError> {
        if !(1..=3).contains(&n_e) {
            return Err(ModelError::InvalidValue {
                what: "task.dim".into(),
                expected: "1, 2 or 3".into(),
                found: n_e.to_string(),
            });
        }
        let n = 3 * n_e;
        check_shape("impedance.M", &impedance.M, n_e, n_e)?;
        check_shape("impedance.B", &impedance.B, n_e, n_e)?;
        check_shape("impedance.K", &impedance.K, n_e, n_e)?;
        check_shape("human.Kd", &human.Kd, n_e, n_e)?;
        check_shape("human.Kp", &human.Kp, n_e, n_e)?;
        check_shape("human.ke", &human.ke, n_e, n_e)?;
        check_shape("cost.Q", &cost.Q, n, n)?;
        check_shape("cost.R", &cost.R, n_e, n_e)?;
        if let Some(s) = &cost.S {
            check_shape("cost.S", s, n, n_e)?;
        }
        Ok(Self {
            n_e,
            impedance,
            human,
            cost,
        })
    }

    /// Task-space dimension `n_e`.
    pub fn task_dim(&self) -> usize {
        self.n_e
    }

    /// State dimension `3 n_e`.
    pub fn state_dim(&self) -> usize {
        3 * self.n_e
    }

    fn schedules(&self) -> Vec<(&'static str, &MatrixSchedule)> {
        let mut v = vec![
            ("impedance.M", &self.impedance.M),
            ("impedance.B", &self.impedance.B),
            ("impedance.K", &self.impedance.K),
            ("human.Kd", &self.human.Kd),
            ("human.Kp", &self.human.Kp),
            ("human.ke", &self.human.ke),
            ("cost.Q", &self.cost.Q),
            ("cost.R", &self.cost.R),
        ];
        if let Some(s) = &self.cost.S {
            v.push(("cost.S", s));
        }
        v
    }

    /// The knots of all time-varying parameters strictly inside `(t0, tf)`, sorted and deduplicated.
    pub fn breakpoints(&self, t0: f64, tf: f64) -> Vec<f64> {
        let mut b: Vec<f64> = self
            .schedules()
            .iter()
            .filter(|(_, s)| !s.is_constant())
            .flat_map(|(_, s)| s.knots().iter().copied())
            .filter(|&t| t > t0 && t < tf)
            .collect();
        b.sort_by(|a, c| a.total_cmp(c));
        b.dedup();
        b
    }

    /// Times at which definiteness and invertibility are checked: `t0`, `tf`, every knot inside, and
    /// eight points inside every piece (a linear blend of two invertible matrices can be singular).
    fn check_times(&self, t0: f64, tf: f64) -> Vec<f64> {
        let mut knots = vec![t0];
        knots.extend(self.breakpoints(t0, tf));
        knots.push(tf);
        let mut ts = Vec::new();
        for w in knots.windows(2) {
            for k in 0..8 {
                ts.push(w[0] + (w[1] - w[0]) * k as f64 / 8.0);
            }
        }
        ts.push(tf);
        ts
    }

    /// Checks everything that depends on the horizon `[t0, tf]`: `M_imp` and `K_d` invertible, `R`
    /// symmetric positive definite, `Q` symmetric positive semidefinite and, with `S`, `Q − S R⁻¹ Sᵀ`
    /// positive semidefinite, at every knot and inside every piece.
    pub fn validate(&self, t0: f64, tf: f64) -> Result<(), ModelError> {
        if !(t0.is_finite() && tf.is_finite()) || tf <= t0 {
            return Err(ModelError::InvalidHorizon { t0, tf });
        }
        // The fields are public: re-check the representable range before any decomposition.
        for (what, s) in self.schedules() {
            check_magnitudes(what, s)?;
        }
        for t in self.check_times(t0, tf) {
            for (what, s) in [
                ("impedance.M", &self.impedance.M),
                ("human.Kd", &self.human.Kd),
            ] {
                let m = s.eval_dyn(t);
                let c = cond_dyn(&m);
                if c > MAX_CONDITION {
                    return Err(ModelError::Singular {
                        what: what.into(),
                        t,
                        condition: c,
                    });
                }
            }
            let r = self.cost.R.eval_dyn(t);
            let (rmin, rasym) = sym_check(&r);
            let tol = 1e-12 * r.amax().max(1.0);
            if rasym > tol {
                return Err(ModelError::NotSymmetric {
                    what: "cost.R".into(),
                    t,
                    asymmetry: rasym,
                });
            }
            if rmin.is_nan() || rmin <= 1e-12 * r.amax() || rmin <= 0.0 {
                return Err(ModelError::NotDefinite {
                    what: "cost.R".into(),
                    expected: "positive definite",
                    t,
                    min_eigenvalue: rmin,
                });
            }
            let q = self.cost.Q.eval_dyn(t);
            let (qmin, qasym) = sym_check(&q);
            let tol = 1e-12 * q.amax().max(1.0);
            if qasym > tol {
                return Err(ModelError::NotSymmetric {
                    what: "cost.Q".into(),
                    t,
                    asymmetry: qasym,
                });
            }
            if qmin.is_nan() || qmin < -tol {
                return Err(ModelError::NotDefinite {
                    what: "cost.Q".into(),
                    expected: "positive semidefinite",
                    t,
                    min_eigenvalue: qmin,
                });
            }
            if let Some(s) = &self.cost.S {
                let s = s.eval_dyn(t);
                let rinv = r
                    .clone()
                    .try_inverse()
                    .unwrap_or_else(|| DMatrix::zeros(self.n_e, self.n_e));
                let qt = &q - &s * rinv * s.transpose();
                let (m, _) = sym_check(&qt);
                if m.is_nan() || m < -tol {
                    return Err(ModelError::NotDefinite {
                        what: "cost.S (Q − S R⁻¹ Sᵀ)".into(),
                        expected: "positive semidefinite",
                        t,
                        min_eigenvalue: m,
                    });
                }
            }
        }
        Ok(())
    }

    /// Checks that `(A(t0), B)` is controllable, unless every force component is left free at the
    /// goal.
    ///
    /// With `B = [0; I; 0]` the PBH test gives: `(A, B)` is uncontrollable iff some left eigenvector
    /// `w` of `K_d⁻¹K_p` has `wᵀ K_d⁻¹ k_e = 0` (the position and velocity blocks are always
    /// steerable). So an invertible `k_e` proves controllability with no decomposition at all, and
    /// only a (numerically) singular `k_e` — the only key that can cause the failure — goes through
    /// the Kalman rank test. That test normalizes each block `AⁱB` (the rank is unchanged, nothing
    /// overflows) and runs the SVD under an iteration bound.
    pub fn check_controllability(&self, t0: f64, free_terminal: &[bool]) -> Result<(), ModelError> {
        let n = self.state_dim();
        let n_e = self.n_e;
        if free_terminal.len() == n && free_terminal[2 * n_e..].iter().all(|&f| f) {
            return Ok(());
        }
        let ke = self.human.ke.eval_dyn(t0);
        if cond_dyn(&ke) <= MAX_CONDITION {
            return Ok(());
        }
        let a = self.a_matrix_dyn(t0, t0);
        let mut k = DMatrix::zeros(n, n * n_e);
        let mut blk = self.b_matrix_dyn();
        for i in 0..n {
            k.view_mut((0, i * n_e), (n, n_e)).copy_from(&blk);
            blk = &a * blk;
            let scale = blk.amax();
            if scale > 0.0 {
                blk /= scale;
            }
        }
        let hint = "human.ke must be invertible for the human force f_h to be steerable, or list \"fh\" in task.free_terminal";
        let Some(sv) = singular_values(&k) else {
            return Err(ModelError::Uncontrollable {
                t: t0,
                rank: 0,
                expected: n,
                hint: format!("{hint} (the rank test did not converge)"),
            });
        };
        let tol = sv.iter().fold(0.0, |m: f64, &s| m.max(s)) * 1e-10;
        let rank = sv.iter().filter(|&&s| s > tol).count();
        if rank < n {
            return Err(ModelError::Uncontrollable {
                t: t0,
                rank,
                expected: n,
                hint: hint.to_string(),
            });
        }
        Ok(())
    }

    /// `A(t)` as a dynamic matrix, evaluated on the parameter piece containing `t_ref`.
    pub fn a_matrix_dyn(&self, t: f64, t_ref: f64) -> DMatrix<f64> {
        match self.n_e {
            1 => dyn_of(&self.system_unchecked::<3, 1>().compute(t, t_ref).A),
            2 => dyn_of(&self.system_unchecked::<6, 2>().compute(t, t_ref).A),
            _ => dyn_of(&self.system_unchecked::<9, 3>().compute(t, t_ref).A),
        }
    }

    /// `B = [0; I; 0]` as a dynamic matrix.
    pub fn b_matrix_dyn(&self) -> DMatrix<f64> {
        let n_e = self.n_e;
        let mut b = DMatrix::zeros(3 * n_e, n_e);
        for i in 0..n_e {
            b[(n_e + i, i)] = 1.0;
        }
        b
    }

    fn system_unchecked<const N: usize, const M: usize>(&self) -> InteractionSystem<N, M> {
        let mut s = InteractionSystem {
            model: self.clone(),
            breakpoints: self.breakpoints(f64::NEG_INFINITY, f64::INFINITY),
            cached: None,
            cache: regions::RegionCache::default(),
        };
        let schedules: Vec<&MatrixSchedule> = self.schedules().iter().map(|(_, s)| *s).collect();
        if schedules.iter().all(|s| s.is_constant()) {
            s.cached = Some(s.compute(0.0, 0.0));
        } else {
            s.cache = regions::RegionCache::of(&s, &schedules);
        }
        s
    }

    /// The model as a fixed-size [`LtvSystem`] with `N = 3 n_e` states and `M = n_e` inputs.
    pub fn system<const N: usize, const M: usize>(
        &self,
    ) -> Result<InteractionSystem<N, M>, ModelError> {
        if N != 3 * self.n_e || M != self.n_e {
            return Err(ModelError::DimensionMismatch {
                what: "InteractionModel::system".into(),
                expected: format!("N = {} and M = {}", 3 * self.n_e, self.n_e),
                found: format!("N = {N} and M = {M}"),
            });
        }
        Ok(self.system_unchecked())
    }
}

fn cond_dyn(m: &DMatrix<f64>) -> f64 {
    match m.nrows() {
        1 => cond1(&SMatrix::<f64, 1, 1>::from_column_slice(m.as_slice())),
        2 => cond1(&SMatrix::<f64, 2, 2>::from_column_slice(m.as_slice())),
        3 => cond1(&SMatrix::<f64, 3, 3>::from_column_slice(m.as_slice())),
        _ => match m.clone().try_inverse() {
            Some(inv) => m.abs().row_sum().max() * inv.abs().row_sum().max(),
            None => f64::INFINITY,
        },
    }
}

fn dyn_of<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_column_slice(R, C, m.as_slice())
}

/// An [`InteractionModel`] bound to fixed sizes `N = 3 n_e`, `M = n_e`. For constant parameters the
/// coefficients are computed once; for time-varying ones, once per region where every schedule is
/// constant (`interaction/regions.rs`), with the same bits as computing them at every call.
#[derive(Debug, Clone)]
pub struct InteractionSystem<const N: usize, const M: usize> {
    model: InteractionModel,
    breakpoints: Vec<f64>,
    cached: Option<Coefficients<N, M>>,
    /// The coefficients of the regions where every schedule is constant (time-varying models).
    cache: regions::RegionCache<N, M>,
}

impl<const N: usize, const M: usize> InteractionSystem<N, M> {
    /// The underlying model.
    pub fn model(&self) -> &InteractionModel {
        &self.model
    }

    /// The coefficients this system holds at `(t, t_ref)`: its only ones when it is time-invariant,
    /// else those of a region the cache (module `regions`) holds; `None` where they are computed.
    #[inline]
    fn held(&self, t: f64, t_ref: f64) -> Option<&Coefficients<N, M>> {
        match &self.cached {
            Some(c) => Some(c),
            None => self.cache.get(t, t_ref),
        }
    }

    #[allow(non_snake_case)]
    fn compute(&self, t: f64, t_ref: f64) -> Coefficients<N, M> {
        let m = &self.model;
        let Mi: SMatrix<f64, M, M> = m.impedance.M.eval_on_piece(t, t_ref);
        let Bi: SMatrix<f64, M, M> = m.impedance.B.eval_on_piece(t, t_ref);
        let Ki: SMatrix<f64, M, M> = m.impedance.K.eval_on_piece(t, t_ref);
        let Kd: SMatrix<f64, M, M> = m.human.Kd.eval_on_piece(t, t_ref);
        let Kp: SMatrix<f64, M, M> = m.human.Kp.eval_on_piece(t, t_ref);
        let ke: SMatrix<f64, M, M> = m.human.ke.eval_on_piece(t, t_ref);
        // Validation guarantees invertibility; a NaN here would surface as a non-finite planner status.
        let Minv = try_inverse(&Mi).unwrap_or(SMatrix::from_element(f64::NAN));
        let Kdinv = try_inverse(&Kd).unwrap_or(SMatrix::from_element(f64::NAN));
        let a21 = -(Minv * Ki);
        let a22 = -(Minv * Bi);
        let a31 = Kdinv * ke;
        let a33 = -(Kdinv * Kp);
        let mut A = SMatrix::<f64, N, N>::zeros();
        let mut B = SMatrix::<f64, N, M>::zeros();
        for i in 0..M {
            A[(i, M + i)] = 1.0;
            B[(M + i, i)] = 1.0;
            for j in 0..M {
                A[(M + i, j)] = a21[(i, j)];
                A[(M + i, M + j)] = a22[(i, j)];
                A[(2 * M + i, j)] = a31[(i, j)];
                A[(2 * M + i, 2 * M + j)] = a33[(i, j)];
            }
        }
        let Q = m.cost.Q.eval_on_piece(t, t_ref);
        let R = m.cost.R.eval_on_piece(t, t_ref);
        let S = match &m.cost.S {
            Some(s) => s.eval_on_piece(t, t_ref),
            None => SMatrix::zeros(),
        };
        Coefficients { A, B, Q, R, S }
    }
}

impl<const N: usize, const M: usize> LtvSystem<N, M> for InteractionSystem<N, M> {
    #[inline]
    fn coefficients(&self, t: f64, t_ref: f64) -> Coefficients<N, M> {
        match self.held(t, t_ref) {
            Some(c) => *c,
            None => self.compute(t, t_ref),
        }
    }

    #[inline]
    fn coefficients_ref<'a>(
        &'a self,
        t: f64,
        t_ref: f64,
        scratch: &'a mut Coefficients<N, M>,
    ) -> &'a Coefficients<N, M> {
        match self.held(t, t_ref) {
            Some(c) => c,
            None => {
                *scratch = self.compute(t, t_ref);
                scratch
            }
        }
    }

    fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }

    fn is_time_invariant(&self) -> bool {
        self.cached.is_some()
    }
}

/// Which block of the state a component belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StateBlock {
    /// Impedance position `x_imp` (m).
    Position,
    /// Impedance velocity `ẋ_imp` (m/s).
    Velocity,
    /// Human force `f_h` (N).
    Force,
}

impl StateBlock {
    /// Parses the scenario names `"x"`, `"v"`, `"fh"`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "x" => Some(Self::Position),
            "v" => Some(Self::Velocity),
            "fh" => Some(Self::Force),
            _ => None,
        }
    }

    /// Offset of the block in `X`, in units of `n_e`.
    pub fn offset(self) -> usize {
        match self {
            Self::Position => 0,
            Self::Velocity => 1,
            Self::Force => 2,
        }
    }
}

/// Boundary conditions of the planning problem: `X(t0) = X0` and, for each component `i` of the state,
/// either `X_i(tf) = Xf_i` (fixed) or `λ_i(tf) = 0` (free).
#[derive(Debug, Clone, PartialEq)]
pub struct Boundary {
    /// Start time, s.
    pub t0: f64,
    /// End time, s.
    pub tf: f64,
    /// Start state `X0 = [x0; v0; fh0]`.
    pub x0: DVector<f64>,
    /// Goal state `Xf = [xf; vf; fhf]` (free components are ignored).
    pub xf: DVector<f64>,
    /// `free_terminal[i]` is true when component `i` is left free at `tf`.
    pub free_terminal: Vec<bool>,
}

impl Boundary {
    /// Checks the horizon, the sizes against `n = 3 n_e` and finiteness.
    pub fn validate(&self, n: usize) -> Result<(), ModelError> {
        if !(self.t0.is_finite() && self.tf.is_finite()) || self.tf <= self.t0 {
            return Err(ModelError::InvalidHorizon {
                t0: self.t0,
                tf: self.tf,
            });
        }
        for (what, v) in [("task.x0/v0/fh0", &self.x0), ("task.xf/vf/fhf", &self.xf)] {
            if v.len() != n {
                return Err(ModelError::DimensionMismatch {
                    what: what.into(),
                    expected: format!("a state of length {n}"),
                    found: format!("length {}", v.len()),
                });
            }
            if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(ModelError::NonFinite {
                    what: what.into(),
                    value: *x,
                    location: format!("component {i}"),
                });
            }
        }
        if self.free_terminal.len() != n {
            return Err(ModelError::DimensionMismatch {
                what: "task.free_terminal".into(),
                expected: format!("a mask of length {n}"),
                found: format!("length {}", self.free_terminal.len()),
            });
        }
        Ok(())
    }
}
