//! The planner: problem, solve, and the resulting [`Plan`].

use std::sync::Arc;
use std::time::Instant;

use hrc_model::{Boundary, LtvSystem};
use nalgebra::{SMatrix, SVector};
use serde::Serialize;

use crate::integrator::{integrate, DenseSolution, IntegrationOutcome};
use crate::settings::{Method, RiccatiSettings};
use crate::sweep::{
    costate_rhs, lambda_condition, solve_lambda, swap, sweep_rhs, unswap, CostatePair, Hamiltonian,
    SweepState,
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
}

impl PlanStatus {
    /// True for [`PlanStatus::Converged`].
    pub fn is_ok(self) -> bool {
        self == PlanStatus::Converged
    }
}

/// Solver statistics.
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
    pub endpoint_error_start: f64,
    /// `max |X_i(tf) − Xf_i|` over the fixed terminal components.
    pub endpoint_error_goal: f64,
    /// `max |λ_i(tf)|` over the free terminal components (0 when none).
    pub free_costate_max: f64,
    /// Wall time of the solve, s.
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

/// Search hints for evaluating a plan at increasing (or nearby) times without bisection.
#[derive(Debug, Clone, Copy, Default)]
pub struct Cursor {
    f: usize,
    b: usize,
    c: usize,
}

/// The optimal trajectory, evaluable at any `t ∈ [t0, tf]`, with its cost and statistics.
#[derive(Clone)]
pub struct Plan<const N: usize, const M: usize> {
    system: Arc<dyn LtvSystem<N, M>>,
    boundary: Boundary,
    mask: [bool; N],
    method: Method,
    forward: Option<DenseSolution<SweepState<N>>>,
    backward: Option<DenseSolution<SweepState<N>>>,
    costate: Option<DenseSolution<CostatePair<N>>>,
    ham_const: Option<Hamiltonian<N, M>>,
    status: PlanStatus,
    stats: PlanStats,
    cost: f64,
    /// World position of the task frame's origin (first `M` entries used), added to the positions
    /// by the [`crate::AnyPlan`] accessors only ([`crate::AnyPlan::with_origin`]).
    pub(crate) origin: [f64; 3],
}

/// Evaluates the Hamiltonian data, once for time-invariant systems.
struct HamEval<'a, const N: usize, const M: usize> {
    system: &'a dyn LtvSystem<N, M>,
    constant: Option<(Hamiltonian<N, M>, Option<[SMatrix<f64, N, N>; 4]>)>,
    mask: [bool; N],
    any_free: bool,
}

impl<'a, const N: usize, const M: usize> HamEval<'a, N, M> {
    fn new(system: &'a dyn LtvSystem<N, M>, mask: [bool; N]) -> Self {
        let any_free = mask.iter().any(|&m| m);
        let mut e = Self {
            system,
            constant: None,
            mask,
            any_free,
        };
        if system.is_time_invariant() {
            e.constant = Some(e.compute(0.0, 0.0));
        }
        e
    }
    fn compute(&self, t: f64, t_ref: f64) -> (Hamiltonian<N, M>, Option<[SMatrix<f64, N, N>; 4]>) {
        let h = Hamiltonian::new(&self.system.coefficients(t, t_ref));
        let b = if self.any_free {
            Some(h.blocks(&self.mask))
        } else {
            None
        };
        (h, b)
    }
    /// Calls `f` with the Hamiltonian data at `t` (no copy for time-invariant systems).
    #[inline]
    fn with<R>(
        &self,
        t: f64,
        t_ref: f64,
        f: impl FnOnce(&Hamiltonian<N, M>, Option<&[SMatrix<f64, N, N>; 4]>) -> R,
    ) -> R {
        match &self.constant {
            Some((h, b)) => f(h, b.as_ref()),
            None => {
                // Built in place (no tuple return): these structs are kilobytes and this runs at every
                // Runge–Kutta stage of a time-varying system.
                let h = Hamiltonian::new(&self.system.coefficients(t, t_ref));
                if self.any_free {
                    let b = h.blocks(&self.mask);
                    f(&h, Some(&b))
                } else {
                    f(&h, None)
                }
            }
        }
    }
}

fn outcome_status(o: IntegrationOutcome) -> PlanStatus {
    match o {
        IntegrationOutcome::Completed => PlanStatus::Converged,
        IntegrationOutcome::MaxSteps => PlanStatus::MaxStepsReached,
        IntegrationOutcome::StepTooSmall => PlanStatus::StepTooSmall,
        IntegrationOutcome::NonFinite => PlanStatus::NonFinite,
    }
}

fn sweep<const N: usize, const M: usize>(
    ham: &HamEval<'_, N, M>,
    t_start: f64,
    direction: f64,
    length: f64,
    y0: SweepState<N>,
    settings: &RiccatiSettings,
) -> DenseSolution<SweepState<N>> {
    integrate(
        |t, t_ref, st: &SweepState<N>| ham.with(t, t_ref, |h, b| sweep_rhs(h, b, st)),
        t_start,
        direction,
        length,
        y0,
        ham.system.breakpoints(),
        &settings.step,
        settings.max_steps,
    )
}

/// Integrates the costate-like variable `w` (with the state quadrature `y`) along a finished sweep,
/// from the sweep's unpinned end `t_start` in `direction`, starting from `w0`.
fn costate_along<const N: usize, const M: usize>(
    sweep: &DenseSolution<SweepState<N>>,
    ham: &HamEval<'_, N, M>,
    t_start: f64,
    direction: f64,
    length: f64,
    w0: SVector<f64, N>,
    settings: &RiccatiSettings,
) -> DenseSolution<CostatePair<N>> {
    let end = sweep.final_state();
    let mut hint = 0usize;
    integrate(
        |t, t_ref, z: &CostatePair<N>| {
            let (st, h) = sweep.eval_t(t, hint);
            hint = h;
            ham.with(t, t_ref, |hm, bl| costate_rhs(hm, bl, &st, z))
        },
        t_start,
        direction,
        length,
        CostatePair {
            w: w0,
            y: end.p * w0 + end.v,
        },
        ham.system.breakpoints(),
        &settings.step,
        settings.max_steps,
    )
}

/// Solves the problem with the given settings.
///
/// Returns an error for invalid input (sizes, horizon, settings). A numerical failure is not an error: the
/// returned plan's [`Plan::status`] says what happened.
pub fn solve<const N: usize, const M: usize>(
    problem: &LtvProblem<N, M>,
    settings: &RiccatiSettings,
) -> Result<Plan<N, M>, PlanError> {
    let started = Instant::now();
    settings.validate()?;
    let bd = &problem.boundary;
    bd.validate(N)?;
    let x0 = SVector::<f64, N>::from_column_slice(bd.x0.as_slice());
    let xf = SVector::<f64, N>::from_column_slice(bd.xf.as_slice());
    let mut mask = [false; N];
    mask.copy_from_slice(&bd.free_terminal);
    let (t0, tf) = (bd.t0, bd.tf);
    let len = tf - t0;
    let system = problem.system.as_ref();
    let fixed_mask = [false; N];
    let ham_f = HamEval::new(system, fixed_mask);
    let ham_b = HamEval::new(system, mask);

    let mut stats = PlanStats::default();
    let mut status = PlanStatus::Converged;
    let mut forward = None;
    let mut backward = None;
    let mut costate = None;
    let mut worst_cond = 0.0f64;

    let fwd_init = SweepState {
        p: SMatrix::zeros(),
        v: x0,
    };
    let (nu_tf, _) = swap(&mask, &xf, &SVector::zeros());
    let bwd_init = SweepState {
        p: SMatrix::zeros(),
        v: nu_tf,
    };

    match settings.method {
        Method::TwoSweep => {
            let f = sweep(&ham_f, t0, 1.0, len, fwd_init, settings);
            let b = sweep(&ham_b, tf, -1.0, len, bwd_init, settings);
            for o in [f.outcome, b.outcome] {
                if o != IntegrationOutcome::Completed {
                    status = outcome_status(o);
                }
            }
            // Conditioning at every node of the forward sweep (and at tf).
            let mut hint = b.steps.len();
            for st in f
                .steps
                .iter()
                .map(|s| (t0 + s.s0, s.eval(0.0)))
                .chain([(tf, f.final_state())])
            {
                let (sb, h) = b.eval_t(st.0, hint);
                hint = h;
                worst_cond = worst_cond.max(lambda_condition(&sb.p, &mask, &st.1.p));
            }
            forward = Some(f);
            backward = Some(b);
        }
        Method::Forward => {
            let f = sweep(&ham_f, t0, 1.0, len, fwd_init, settings);
            if f.outcome != IntegrationOutcome::Completed {
                status = outcome_status(f.outcome);
            }
            let end = f.final_state();
            match solve_lambda(&SMatrix::zeros(), &nu_tf, &mask, &end.p, &end.v, true) {
                Some((lam_tf, c)) => {
                    worst_cond = c;
                    let c = costate_along(&f, &ham_f, tf, -1.0, len, lam_tf, settings);
                    if c.outcome != IntegrationOutcome::Completed {
                        status = outcome_status(c.outcome);
                    }
                    costate = Some(c);
                }
                None => {
                    status = PlanStatus::IllConditioned;
                    worst_cond = f64::INFINITY;
                }
            }
            forward = Some(f);
        }
        Method::Backward => {
            let b = sweep(&ham_b, tf, -1.0, len, bwd_init, settings);
            if b.outcome != IntegrationOutcome::Completed {
                status = outcome_status(b.outcome);
            }
            let start = b.final_state();
            match solve_lambda(&start.p, &start.v, &mask, &SMatrix::zeros(), &x0, true) {
                Some((lam0, c)) => {
                    worst_cond = c;
                    let (_, w0) = swap(&mask, &x0, &lam0);
                    let c = costate_along(&b, &ham_b, t0, 1.0, len, w0, settings);
                    if c.outcome != IntegrationOutcome::Completed {
                        status = outcome_status(c.outcome);
                    }
                    costate = Some(c);
                }
                None => {
                    status = PlanStatus::IllConditioned;
                    worst_cond = f64::INFINITY;
                }
            }
            backward = Some(b);
        }
    }
    for d in [&forward, &backward].into_iter().flatten() {
        stats.rejected_steps += d.rejected;
        stats.rhs_evals += d.rhs_evals;
    }
    if let Some(c) = &costate {
        stats.rejected_steps += c.rejected;
        stats.rhs_evals += c.rhs_evals;
        stats.costate_steps = c.steps.len();
    }
    stats.forward_steps = forward.as_ref().map_or(0, |d| d.steps.len());
    stats.backward_steps = backward.as_ref().map_or(0, |d| d.steps.len());
    stats.max_condition = worst_cond;
    if status.is_ok() && (worst_cond.is_nan() || worst_cond > settings.max_condition) {
        status = PlanStatus::IllConditioned;
    }

    let ham_const = if system.is_time_invariant() {
        Some(Hamiltonian::new(&system.coefficients(t0, t0)))
    } else {
        None
    };
    let mut plan = Plan {
        system: problem.system.clone(),
        boundary: bd.clone(),
        mask,
        method: settings.method,
        forward,
        backward,
        costate,
        ham_const,
        status,
        stats,
        cost: f64::NAN,
        origin: [0.0; 3],
    };
    // Endpoint errors and the cost E = ½ (λ(t0)ᵀ X(t0) − λ(tf)ᵀ X(tf)).
    let mut cur = Cursor::default();
    let p0 = plan.eval(t0, &mut cur);
    let pf = plan.eval(tf, &mut cur);
    plan.stats.endpoint_error_start = (p0.x - x0).amax();
    let mut goal = 0.0f64;
    let mut free = 0.0f64;
    for i in 0..N {
        if mask[i] {
            free = free.max(pf.lambda[i].abs());
        } else {
            goal = goal.max((pf.x[i] - xf[i]).abs());
        }
    }
    plan.stats.endpoint_error_goal = goal;
    plan.stats.free_costate_max = free;
    plan.cost = 0.5 * (p0.lambda.dot(&p0.x) - pf.lambda.dot(&pf.x));
    if plan.status.is_ok()
        && !(plan.cost.is_finite()
            && goal.is_finite()
            && plan.stats.endpoint_error_start.is_finite())
    {
        plan.status = PlanStatus::NonFinite;
    }
    plan.stats.solve_time_s = started.elapsed().as_secs_f64();
    Ok(plan)
}

impl<const N: usize, const M: usize> Plan<N, M> {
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

    /// Start and end time `(t0, tf)`, s.
    pub fn horizon(&self) -> (f64, f64) {
        (self.boundary.t0, self.boundary.tf)
    }

    /// Calls `f` with the Hamiltonian data at `t` (no copy for time-invariant systems).
    #[inline]
    fn with_ham<R>(&self, t: f64, f: impl FnOnce(&Hamiltonian<N, M>) -> R) -> R {
        match &self.ham_const {
            Some(h) => f(h),
            None => f(&Hamiltonian::new(&self.system.coefficients(t, t))),
        }
    }

    /// The solution at `t` (clamped to `[t0, tf]`). `cursor` speeds up evaluation at increasing times;
    /// any cursor gives the same result.
    pub fn eval(&self, t: f64, cursor: &mut Cursor) -> PlanPoint<N, M> {
        let t = t.clamp(self.boundary.t0, self.boundary.tf);
        let nan = SVector::<f64, N>::from_element(f64::NAN);
        let (x, lambda) = match self.method {
            Method::TwoSweep => {
                let (f, b) = (
                    self.forward.as_ref().unwrap(),
                    self.backward.as_ref().unwrap(),
                );
                let (sf, hf) = f.eval_t(t, cursor.f);
                let (sb, hb) = b.eval_t(t, cursor.b);
                cursor.f = hf;
                cursor.b = hb;
                match solve_lambda(&sb.p, &sb.v, &self.mask, &sf.p, &sf.v, false) {
                    Some((l, _)) => (sf.p * l + sf.v, l),
                    None => (nan, nan),
                }
            }
            Method::Forward => match &self.costate {
                Some(c) => {
                    let (z, hc) = c.eval_t(t, cursor.c);
                    cursor.c = hc;
                    (z.y, z.w)
                }
                _ => (nan, nan),
            },
            Method::Backward => match &self.costate {
                Some(c) => {
                    let (z, hc) = c.eval_t(t, cursor.c);
                    cursor.c = hc;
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
    pub fn eval_with_rate(
        &self,
        t: f64,
        cursor: &mut Cursor,
    ) -> (PlanPoint<N, M>, SVector<f64, N>) {
        let p = self.eval(t, cursor);
        let c = self.system.coefficients(p.t, p.t);
        (p, c.A * p.x + c.B * p.u)
    }

    /// Evaluates the plan at each time of `times` and appends one row `[X(N), u(M)]` per time to `out`.
    pub fn sample_into(&self, times: &[f64], out: &mut Vec<f64>) {
        out.reserve(times.len() * (N + M));
        let mut cur = Cursor::default();
        for &t in times {
            let p = self.eval(t, &mut cur);
            out.extend_from_slice(p.x.as_slice());
            out.extend_from_slice(p.u.as_slice());
        }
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
        let b = self.backward.as_ref()?;
        let (sb, h) = b.eval_t(t, *hint);
        *hint = h;
        let check = max_condition.is_finite();
        let (lambda, cond) = solve_lambda(&sb.p, &sb.v, &self.mask, &SMatrix::zeros(), x, check)?;
        if check && (cond.is_nan() || cond > max_condition) {
            return None;
        }
        Some(ham.input(x, &lambda))
    }

    /// The cost by composite Simpson quadrature of the integrand on `2k` intervals (for checks).
    pub fn cost_quadrature(&self, k: usize) -> f64 {
        let (t0, tf) = self.horizon();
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

/// The sample times `t0, t0 + dt, …, tf` (the last one exactly `tf`; a last interval shorter than `dt`
/// is kept). `dt` must be finite and positive, and give at most 10⁸ samples.
pub fn time_grid(t0: f64, tf: f64, dt: f64) -> Result<Vec<f64>, PlanError> {
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(PlanError::InvalidSampling {
            what: "--dt".into(),
            expected: "a finite sample period > 0 s".into(),
            found: dt.to_string(),
        });
    }
    let span = tf - t0;
    let n = (span / dt * (1.0 + 1e-12)).floor();
    if n > 1e8 {
        return Err(PlanError::InvalidSampling {
            what: "--dt".into(),
            expected: format!("at most 1e8 samples over {span} s"),
            found: format!("{dt} s ({n:.0} samples)"),
        });
    }
    let n = n as usize;
    let mut ts: Vec<f64> = (0..=n).map(|k| t0 + k as f64 * dt).collect();
    let last = *ts.last().unwrap_or(&t0);
    if tf - last > 1e-9 * dt {
        ts.push(tf);
    } else if let Some(l) = ts.last_mut() {
        *l = tf;
    }
    Ok(ts)
}
