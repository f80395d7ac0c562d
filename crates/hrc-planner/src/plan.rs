//! The planner: problem, solve, and the resulting [`Plan`].

use std::sync::Arc;

use hrc_model::linalg::{norm1, Lu};
use hrc_model::{Boundary, LtvSystem};
use nalgebra::{SMatrix, SVector};
use serde::Serialize;

use crate::integrator::DenseSolution;
use crate::settings::Method;
use crate::sweep::{
    feedback_matrix, lambda_rhs, solve_lambda, unswap, CostatePair, Hamiltonian, SweepState,
};
use crate::PlanError;

/// A fixed-end-point LQ problem on an LTV system with `N` states and `M` inputs: minimize
/// `E = ½∫_{t0}^{tf} (XᵀQX + 2XᵀSu + uᵀRu) dt` subject to `Ẋ = A(t)X + B(t)u`, `X(t0) = X0`, and
/// `X_i(tf) = Xf_i` for every component not listed as free.
#[derive(Clone)]
pub struct LtvProblem<const N: usize, const M: usize> {
    /// The system and cost.
    pub system: Arc<dyn LtvSystem<N, M>>,
    /// The boundary conditions.
    pub boundary: Boundary,
}

/// The numerical outcome of a solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlanStatus {
    /// Every integration completed and every solve was well conditioned.
    Converged,
    /// An integration hit `max_steps`.
    MaxStepsReached,
    /// The step size fell below the round-off limit (the problem is too stiff for the tolerance).
    StepTooSmall,
    /// A non-finite value appeared (e.g. a singular parameter matrix between knots).
    NonFinite,
    /// The costate solve was worse conditioned than `max_condition`: the goal is barely reachable.
    IllConditioned,
    /// An integration needed more steps than the buffer reserved for it holds (an allocation-free
    /// re-sweep, [`crate::solve_into`] with a capacity; see [`crate::OnlinePlanner::with_capacity`]).
    CapacityExceeded,
    /// The allocator refused the memory an integration's steps need (a `ulimit -v`, a cgroup
    /// limit): the solve stopped instead of aborting the process.
    OutOfMemory,
}

impl PlanStatus {
    /// True for [`PlanStatus::Converged`].
    pub fn is_ok(self) -> bool {
        self == PlanStatus::Converged
    }
}

/// A plan's time span `[t0, tf]` (s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Horizon {
    /// Start time `t0` (s).
    pub t0: f64,
    /// End time `tf` (s).
    pub tf: f64,
}

/// Solver statistics.
///
/// Serialized (as `plan.stats` of `summary.json`), only the solver's counters: the steps, the
/// right-hand-side evaluations and the worst condition number. The endpoint errors, the free
/// costate and the time are written at the summary's top level (the time there includes the
/// sampling).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct PlanStats {
    /// Accepted steps of the forward sweep (0 if not run).
    pub forward_steps: usize,
    /// Accepted steps of the backward sweep (0 if not run).
    pub backward_steps: usize,
    /// Accepted steps of the costate integration (0 for the two-sweep method).
    pub costate_steps: usize,
    /// Rejected steps, all integrations.
    pub rejected_steps: usize,
    /// Right-hand-side evaluations, all integrations.
    pub rhs_evals: usize,
    /// Worst 1-norm condition number of the costate solve met at the integration nodes.
    pub max_condition: f64,
    /// `max_i |X_i(t0) − X0_i|` of the solution.
    #[serde(skip_serializing)]
    pub endpoint_error_start: f64,
    /// `max |X_i(tf) − Xf_i|` over the fixed terminal components.
    #[serde(skip_serializing)]
    pub endpoint_error_goal: f64,
    /// `max |λ_i(tf)|` over the free terminal components (0 when none).
    #[serde(skip_serializing)]
    pub free_costate_max: f64,
    /// Wall time of the solve, s.
    #[serde(skip_serializing)]
    pub solve_time_s: f64,
}

/// One point of the optimal solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanPoint<const N: usize, const M: usize> {
    /// Time, s.
    pub t: f64,
    /// Optimal state `X*(t)`.
    pub x: SVector<f64, N>,
    /// Costate `λ(t)`.
    pub lambda: SVector<f64, N>,
    /// Optimal input `u*(t)`.
    pub u: SVector<f64, M>,
}

/// One point of the optimal solution together with the state derivative there
/// ([`Plan::eval_with_rate`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanPointWithRate<const N: usize, const M: usize> {
    /// The point `(t, X*, λ, u*)`.
    pub point: PlanPoint<N, M>,
    /// State derivative `Ẋ*(t) = A(t) X*(t) + B(t) u*(t)` (eq. `xdot`), in the state's units per
    /// second.
    pub x_dot: SVector<f64, N>,
}

/// Search hints for evaluating a plan at increasing (or nearby) times without bisection.
#[derive(Debug, Clone, Copy, Default)]
pub struct Cursor {
    /// Step index of the last hit in the forward sweep's dense solution.
    forward: usize,
    /// The same in the backward sweep's.
    backward: usize,
    /// The same in the costate solution's.
    costate: usize,
}

/// The optimal trajectory, evaluable at any `t ∈ [t0, tf]`, with its cost and statistics.
#[derive(Clone)]
pub struct Plan<const N: usize, const M: usize> {
    pub(crate) system: Arc<dyn LtvSystem<N, M>>,
    pub(crate) boundary: Boundary,
    pub(crate) mask: [bool; N],
    pub(crate) method: Method,
    pub(crate) forward: Option<DenseSolution<SweepState<N>>>,
    pub(crate) backward: Option<DenseSolution<SweepState<N>>>,
    pub(crate) costate: Option<DenseSolution<CostatePair<N>>>,
    pub(crate) ham_const: Option<Hamiltonian<N, M>>,
    pub(crate) status: PlanStatus,
    pub(crate) stats: PlanStats,
    pub(crate) cost: f64,
    /// World position of the task frame's origin (first `M` entries used), added to the positions
    /// by the [`crate::AnyPlan`] accessors only ([`crate::AnyPlan::with_origin`]).
    pub(crate) origin: [f64; 3],
}

impl<const N: usize, const M: usize> Plan<N, M> {
    /// Makes room for `capacity` steps in each integration buffer of the plan's method (creating an
    /// empty one where the plan has none, e.g. the costate of an ill-conditioned plan), so that a
    /// [`crate::solve_into`] with this capacity and method allocates nothing.
    pub(crate) fn reserve_steps(&mut self, capacity: usize) {
        fn room<S: crate::integrator::OdeState>(
            slot: &mut Option<DenseSolution<S>>,
            y0: S,
            capacity: usize,
        ) {
            let d = slot.get_or_insert_with(|| DenseSolution::with_capacity(y0, capacity));
            d.steps.reserve(capacity.saturating_sub(d.steps.len()));
        }
        let sweep0 = SweepState {
            p: SMatrix::zeros(),
            v: SVector::zeros(),
        };
        let nan = SVector::<f64, N>::from_element(f64::NAN);
        let z0 = CostatePair { w: nan, y: nan };
        if self.method != Method::Backward {
            room(&mut self.forward, sweep0, capacity);
        }
        if self.method != Method::Forward {
            room(&mut self.backward, sweep0, capacity);
        }
        if self.method != Method::TwoSweep {
            room(&mut self.costate, z0, capacity);
        }
    }

    /// The numerical outcome.
    pub fn status(&self) -> PlanStatus {
        self.status
    }

    /// Statistics.
    pub fn stats(&self) -> &PlanStats {
        &self.stats
    }

    /// The optimal cost `E = ½∫(XᵀQX + 2XᵀSu + uᵀRu) dt`, from the identity
    /// `E = ½ (λ(t0)ᵀX(t0) − λ(tf)ᵀX(tf))` (see `docs/DERIVATION.md` §5).
    pub fn cost(&self) -> f64 {
        self.cost
    }

    /// The boundary conditions.
    pub fn boundary(&self) -> &Boundary {
        &self.boundary
    }

    /// The method used.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The plan's time span `[t0, tf]`, s.
    pub fn horizon(&self) -> crate::Horizon {
        crate::Horizon {
            t0: self.boundary.t0,
            tf: self.boundary.tf,
        }
    }

    /// Calls `f` with the Hamiltonian data at `t` (no copy for time-invariant systems).
    #[inline(always)]
    fn with_ham<R>(&self, t: f64, f: impl FnOnce(&Hamiltonian<N, M>) -> R) -> R {
        match &self.ham_const {
            Some(h) => f(h),
            None => f(&Hamiltonian::new(&self.system.coefficients(t, t))),
        }
    }

    /// The solution at `t` (clamped to `[t0, tf]`). `cursor` speeds up evaluation at increasing times;
    /// any cursor gives the same result.
    pub fn eval(&self, t: f64, cursor: &mut Cursor) -> PlanPoint<N, M> {
        self.eval_inline(t, cursor)
    }

    /// [`Plan::eval`]'s body, inlined into the dispatched sampling loop ([`Plan::sample_into`]).
    #[inline(always)]
    fn eval_inline(&self, t: f64, cursor: &mut Cursor) -> PlanPoint<N, M> {
        let t = t.clamp(self.boundary.t0, self.boundary.tf);
        let nan = SVector::<f64, N>::from_element(f64::NAN);
        let (x, lambda) = match self.method {
            Method::TwoSweep => {
                let (f, b) = (
                    self.forward.as_ref().unwrap(),
                    self.backward.as_ref().unwrap(),
                );
                let (sf, hf) = f.eval_t(t, cursor.forward);
                let (sb, hb) = b.eval_t(t, cursor.backward);
                cursor.forward = hf;
                cursor.backward = hb;
                match solve_lambda(&sb.p, &sb.v, &self.mask, &sf.p, &sf.v, false) {
                    Some((l, _)) => (sf.p * l + sf.v, l),
                    None => (nan, nan),
                }
            }
            Method::Forward => match &self.costate {
                Some(c) => {
                    let (z, hc) = c.eval_t(t, cursor.costate);
                    cursor.costate = hc;
                    (z.y, z.w)
                }
                _ => (nan, nan),
            },
            Method::Backward => match &self.costate {
                Some(c) => {
                    let (z, hc) = c.eval_t(t, cursor.costate);
                    cursor.costate = hc;
                    unswap(&self.mask, &z.y, &z.w)
                }
                _ => (nan, nan),
            },
        };
        let u = self.with_ham(t, |h| h.input(&x, &lambda));
        PlanPoint { t, x, lambda, u }
    }

    /// The state derivative `Ẋ*(t) = A(t) X*(t) + B(t) u*(t)` together with the point (eq. `xdot`):
    /// for the interaction model this gives the task-space velocity and acceleration
    /// `ẋ_imp, ẍ_imp` and the force rate `ḟ_h` analytically, with no finite differences.
    pub fn eval_with_rate(&self, t: f64, cursor: &mut Cursor) -> PlanPointWithRate<N, M> {
        let p = self.eval(t, cursor);
        let c = self.system.coefficients(p.t, p.t);
        PlanPointWithRate {
            point: p,
            x_dot: c.A * p.x + c.B * p.u,
        }
    }

    /// Evaluates the plan at each time of `times` and appends one row `[X(N), u(M)]` per time to `out`.
    pub fn sample_into(&self, times: &[f64], out: &mut Vec<f64>) {
        out.reserve(times.len() * (N + M));
        self.sample_rows(times, out);
    }

    /// [`Plan::sample_into`] with the room for the rows reserved fallibly: an allocation the
    /// allocator refuses is [`PlanError::OutOfMemory`], not an abort.
    pub fn try_sample_into(&self, times: &[f64], out: &mut Vec<f64>) -> Result<(), PlanError> {
        crate::error::try_reserve(out, times.len() * (N + M), "plan samples")?;
        self.sample_rows(times, out);
        Ok(())
    }

    fn sample_rows(&self, times: &[f64], out: &mut Vec<f64>) {
        hrc_model::simd::dispatch(SampleRows {
            plan: self,
            times,
            out,
        })
    }

    /// One row `[X(N), u(M)]` at `t` written into `row` (length `N + M`): the row
    /// [`Plan::sample_into`] appends for `t`, bit for bit, without allocating.
    pub fn sample_row(&self, t: f64, cursor: &mut Cursor, row: &mut [f64]) {
        let p = self.eval(t, cursor);
        row[..N].copy_from_slice(p.x.as_slice());
        row[N..N + M].copy_from_slice(p.u.as_slice());
    }

    /// The state-feedback law of the backward convention,
    /// `u(t, X) = −R⁻¹ (Bᵀ λ + Sᵀ X)` with `λ` from `X = P_b(t) λ + V_b(t)` (eq. `X_optimal`), i.e.
    /// `u = −R⁻¹ Bᵀ P_b⁻¹ (X − V_b)` without cross term and free components.
    ///
    /// Available when the plan has a backward sweep (methods `TwoSweep` and `Backward`). Returns `None` when
    /// there is none, or when `P_b(t)` is too ill-conditioned to invert (`P_b → 0` as `t → tf`; the
    /// condition number grows like `(tf − t)^{-4}` for the three-integrator chain (DERIVATION §4)). `hint` speeds up
    /// lookups at increasing times. With `max_condition = f64::INFINITY` the condition number is not
    /// computed (a third of the cost). Allocation-free.
    pub fn feedback(
        &self,
        t: f64,
        x: &SVector<f64, N>,
        hint: &mut usize,
        max_condition: f64,
    ) -> Option<SVector<f64, M>> {
        let b = self.backward.as_ref()?;
        let (sb, h) = b.eval_t(t, *hint);
        *hint = h;
        let check = max_condition.is_finite();
        let (lambda, cond) = solve_lambda(&sb.p, &sb.v, &self.mask, &SMatrix::zeros(), x, check)?;
        if check && (cond.is_nan() || cond > max_condition) {
            return None;
        }
        Some(self.with_ham(t, |h| h.input(x, &lambda)))
    }

    /// [`Plan::feedback`] with the Hamiltonian data at `t` supplied by the caller (the online planner
    /// evaluates the coefficients once per stage time and shares them with the state equation).
    pub fn feedback_with(
        &self,
        t: f64,
        x: &SVector<f64, N>,
        hint: &mut usize,
        max_condition: f64,
        ham: &Hamiltonian<N, M>,
    ) -> Option<SVector<f64, M>> {
        self.feedback_law(t, hint, max_condition)?.input(x, ham)
    }

    /// The feedback law of [`Plan::feedback`] at `t`, for any number of states at that instant:
    /// `(P_b(t), V_b(t))` and the LU factors of its costate system (which does not depend on the
    /// state). `None` as [`Plan::feedback`]: no backward sweep, or a singular system or a condition
    /// number above `max_condition` (not computed for `f64::INFINITY`). Allocation-free.
    pub fn feedback_law(
        &self,
        t: f64,
        hint: &mut usize,
        max_condition: f64,
    ) -> Option<FeedbackLaw<N>> {
        let mut law = None;
        self.feedback_law_into(t, hint, max_condition, &mut law);
        law
    }

    /// [`Plan::feedback_law`] written into `out` (`None` where it gives `None`), so that a caller
    /// that keeps its law in place (the online planner's tick) does not copy it on return.
    #[inline(always)]
    pub fn feedback_law_into(
        &self,
        t: f64,
        hint: &mut usize,
        max_condition: f64,
        out: &mut Option<FeedbackLaw<N>>,
    ) {
        let Some(b) = self.backward.as_ref() else {
            *out = None;
            return;
        };
        let law = out.get_or_insert_with(|| FeedbackLaw {
            lu: Lu::identity(),
            sb: crate::dopri5::OdeState::zero(),
            mask: [false; N],
        });
        // The sweep state is evaluated in the slot's own (no law is moved into `out`). The matrix
        // is built once: its norm for the condition check (none when unchecked), then its factors.
        *hint = b.eval_t_into(t, *hint, &mut law.sb);
        let a = feedback_matrix(&law.sb.p, &self.mask);
        let a_norm1 = if max_condition.is_finite() {
            norm1(&a)
        } else {
            0.0
        };
        if !law.lu.refactor(&a) || !condition_within(a_norm1, &law.lu, max_condition) {
            *out = None;
            return;
        }
        law.mask = self.mask;
    }

    /// The cost by composite Simpson quadrature of the integrand on `2k` intervals (for checks).
    pub fn cost_quadrature(&self, k: usize) -> f64 {
        let crate::Horizon { t0, tf } = self.horizon();
        let n = 2 * k.max(1);
        let h = (tf - t0) / n as f64;
        let mut cur = Cursor::default();
        let mut s = 0.0;
        for i in 0..=n {
            let t = t0 + i as f64 * h;
            let p = self.eval(t, &mut cur);
            let l = self.with_ham(t, |hm| {
                p.x.dot(&(hm.Q * p.x)) + 2.0 * p.x.dot(&(hm.S * p.u)) + p.u.dot(&(hm.R * p.u))
            });
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            s += w * l;
        }
        0.5 * s * h / 3.0
    }
}

/// [`Plan::sample_into`]'s loop, for the runtime target-feature dispatch (`products.rs`): the
/// evaluation and the input are inlined into it (the same bits on every arch).
struct SampleRows<'a, const N: usize, const M: usize> {
    plan: &'a Plan<N, M>,
    times: &'a [f64],
    out: &'a mut Vec<f64>,
}

impl<const N: usize, const M: usize> pulp::WithSimd for SampleRows<'_, N, M> {
    type Output = ();
    #[inline(always)]
    fn with_simd<V: pulp::Simd>(self, _: V) {
        let mut cur = Cursor::default();
        for &t in self.times {
            let p = self.plan.eval_inline(t, &mut cur);
            self.out.extend_from_slice(p.x.as_slice());
            self.out.extend_from_slice(p.u.as_slice());
        }
    }
}

/// The feedback law of a plan at one instant ([`Plan::feedback_law`]): `X = P_b λ + V_b` solved
/// for the costate `λ` of any state `X` with the factors of its (state-independent) system.
#[derive(Debug, Clone, Copy)]
pub struct FeedbackLaw<const N: usize> {
    lu: Lu<N>,
    /// `(P_b, V_b)` at the law's instant.
    sb: SweepState<N>,
    mask: [bool; N],
}

impl<const N: usize> FeedbackLaw<N> {
    /// The law, or `None` when the 1-norm condition number of its system exceeds `max_condition`
    /// or is NaN (not computed for `f64::INFINITY`).
    #[inline]
    pub fn within(self, max_condition: f64) -> Option<Self> {
        self.is_within(max_condition).then_some(self)
    }

    /// False when [`FeedbackLaw::within`] gives `None`.
    #[inline(always)]
    pub fn is_within(&self, max_condition: f64) -> bool {
        if !max_condition.is_finite() {
            return true;
        }
        // Without a free component the matrix is `0 − P_b`, whose entries have the magnitudes of
        // `P_b`'s (`|0 − x| = |x|`, NaN for NaN): the same norm without building it.
        let a_norm1 = if self.mask.iter().any(|&m| m) {
            norm1(&feedback_matrix(&self.sb.p, &self.mask))
        } else {
            norm1(&self.sb.p)
        };
        condition_within(a_norm1, &self.lu, max_condition)
    }

    /// The optimal input `u = −R⁻¹(Bᵀλ + SᵀX)` at state `x` (the Hamiltonian data `ham` at the
    /// law's instant): bit for bit [`Plan::feedback_with`]. `None` when `λ` is not finite.
    #[inline(always)]
    pub fn input<const M: usize>(
        &self,
        x: &SVector<f64, N>,
        ham: &Hamiltonian<N, M>,
    ) -> Option<SVector<f64, M>> {
        let lambda = self
            .lu
            .solve(&lambda_rhs(&self.sb.p, &self.sb.v, &self.mask, x));
        lambda
            .as_slice()
            .iter()
            .all(|v| v.is_finite())
            .then(|| ham.input(x, &lambda))
    }
}

/// The check of [`FeedbackLaw::is_within`] for a matrix of 1-norm `a_norm1` factored as `lu`:
/// false when `‖A‖₁ ‖A⁻¹‖₁` is NaN or exceeds a finite `max_condition`.
#[inline(always)]
fn condition_within<const N: usize>(a_norm1: f64, lu: &Lu<N>, max_condition: f64) -> bool {
    if max_condition.is_finite() {
        let cond = a_norm1 * lu.inverse_norm1();
        if cond.is_nan() || cond > max_condition {
            return false;
        }
    }
    true
}

/// The sample times `t0, t0 + dt, …, tf` (the last one exactly `tf`; a last interval shorter than `dt`
/// is kept). `dt` must be finite and positive, and give at most 10⁸ samples.
pub fn time_grid(t0: f64, tf: f64, dt: f64) -> Result<Vec<f64>, PlanError> {
    let grid = crate::SampleGrid::new(t0, tf, dt)?;
    let mut ts: Vec<f64> = Vec::new();
    crate::error::try_reserve(&mut ts, grid.len(), "--dt: the sample times")?;
    ts.extend(grid.iter());
    Ok(ts)
}
