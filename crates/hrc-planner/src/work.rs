//! The parts every solve shares, below both the one-shot entries (`solve`) and the resumable job
//! (`sliced`): the Hamiltonian evaluators, the work of one solve and its sweeps, the outcome, and
//! the end of every solve (statistics, conditioning check, endpoint errors, cost).

use nalgebra::{SMatrix, SVector};

use crate::checkpoint::Checkpointed;
use crate::integrator::{
    integrate_into, reserve_estimate, DenseSolution, IntegrationOutcome, Span, StepLimit,
};
use crate::plan::{Cursor, Plan, PlanStats, PlanStatus};
use crate::settings::RiccatiSettings;
use crate::sweep::{
    costate_rhs, lambda_condition, solve_lambda, swap, sweep_rhs, CostatePair, Hamiltonian,
    SweepState,
};
use hrc_model::LtvSystem;

/// Evaluates the Hamiltonian data, once for time-invariant systems.
pub(crate) struct HamEval<'a, const N: usize, const M: usize> {
    pub(crate) system: &'a dyn LtvSystem<N, M>,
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
    /// The sweep's right-hand side `(t, t_ref, (Π, ν)) ↦ (Π̇, ν̇)` on this data, as a closure that
    /// inlines into the runtime dispatch's copies (the one used by every sweep integration).
    #[inline(always)]
    pub(crate) fn sweep_rhs(&self) -> impl FnMut(f64, f64, &SweepState<N>) -> SweepState<N> + '_ {
        hot(
            #[inline(always)]
            move |t, t_ref, st: &SweepState<N>| {
                self.with(
                    t,
                    t_ref,
                    #[inline(always)]
                    |h, b| sweep_rhs(h, b, st),
                )
            },
        )
    }

    /// Calls `f` with the Hamiltonian data at `t` (no copy for time-invariant systems).
    #[inline(always)]
    pub(crate) fn with<R>(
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
        IntegrationOutcome::CapacityExceeded => PlanStatus::CapacityExceeded,
        IntegrationOutcome::OutOfMemory => PlanStatus::OutOfMemory,
    }
}

/// What one solve works with: the boundary in fixed-size form, the Hamiltonian evaluators of the
/// forward (all components pinned) and backward (free components as given) sweeps, the settings and
/// the step capacity of each integration (`None`: the buffers grow).
pub(crate) struct Work<'a, const N: usize, const M: usize> {
    pub(crate) t0: f64,
    pub(crate) tf: f64,
    pub(crate) x0: SVector<f64, N>,
    pub(crate) xf: SVector<f64, N>,
    pub(crate) mask: [bool; N],
    pub(crate) ham_f: HamEval<'a, N, M>,
    pub(crate) ham_b: HamEval<'a, N, M>,
    pub(crate) settings: &'a RiccatiSettings,
    pub(crate) capacity: Option<usize>,
}

/// The status and the worst condition number of the costate solve met by one method.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Outcome {
    pub(crate) status: PlanStatus,
    pub(crate) worst_cond: f64,
    /// Accepted steps of a forward sweep kept as checkpoints (its plan holds no steps of it).
    pub(crate) forward_steps: Option<usize>,
}

impl Outcome {
    /// Records a non-completed integration (the last one wins, as the status reports one cause).
    pub(crate) fn note(&mut self, o: IntegrationOutcome) {
        if o != IntegrationOutcome::Completed {
            self.status = outcome_status(o);
        }
    }
}

impl<'a, const N: usize, const M: usize> Work<'a, N, M> {
    /// The work of solving `plan`'s own boundary (validated by the caller) on `system` (the plan's).
    pub(crate) fn of(
        plan: &Plan<N, M>,
        system: &'a dyn LtvSystem<N, M>,
        settings: &'a RiccatiSettings,
        capacity: Option<usize>,
    ) -> Self {
        let bd = &plan.boundary;
        let mut mask = [false; N];
        mask.copy_from_slice(&bd.free_terminal);
        Work {
            t0: bd.t0,
            tf: bd.tf,
            x0: SVector::<f64, N>::from_column_slice(bd.x0.as_slice()),
            xf: SVector::<f64, N>::from_column_slice(bd.xf.as_slice()),
            mask,
            ham_f: HamEval::new(system, [false; N]),
            ham_b: HamEval::new(system, mask),
            settings,
            capacity,
        }
    }

    pub(crate) fn limit(&self) -> StepLimit {
        StepLimit {
            max_steps: self.settings.max_steps,
            capacity: self.capacity,
        }
    }

    /// The solution buffer of `slot`, created (allocating) when the plan has none yet.
    pub(crate) fn buffer<'s, S: crate::integrator::OdeState>(
        &self,
        slot: &'s mut Option<DenseSolution<S>>,
        span: &Span,
        y0: S,
    ) -> &'s mut DenseSolution<S> {
        slot.get_or_insert_with(|| {
            let bps = self.ham_f.system.breakpoints();
            match self.capacity {
                Some(cap) => DenseSolution::with_capacity(y0, cap),
                // Fallible: a refused reservation starts empty and grows (or ends out-of-memory).
                None => DenseSolution::try_with_capacity(
                    y0,
                    reserve_estimate(span, bps, &self.settings.step, self.settings.max_steps),
                ),
            }
        })
    }

    /// A Riccati sweep of `(Π, ν)` from `t_start` in `direction` over the horizon, into `slot`.
    fn sweep(
        &self,
        slot: &mut Option<DenseSolution<SweepState<N>>>,
        backward: bool,
        y0: SweepState<N>,
    ) -> IntegrationOutcome {
        let (ham, t_start, direction) = if backward {
            (&self.ham_b, self.tf, -1.0)
        } else {
            (&self.ham_f, self.t0, 1.0)
        };
        let span = Span {
            t_start,
            direction,
            length: self.tf - self.t0,
        };
        let sol = self.buffer(slot, &span, y0);
        integrate_into(
            sol,
            ham.sweep_rhs(),
            &span,
            y0,
            ham.system.breakpoints(),
            &self.settings.step,
            &self.limit(),
        );
        sol.outcome
    }

    /// Integrates the costate-like variable `w` (with the state quadrature `y`) along a finished
    /// forward sweep (evaluated by `sweep`, ending at `end`), from `tf` backward, starting from
    /// `w0`, into `slot`.
    fn costate_along(
        &self,
        slot: &mut Option<DenseSolution<CostatePair<N>>>,
        mut sweep: impl FnMut(f64, usize) -> (SweepState<N>, usize),
        end: SweepState<N>,
        w0: SVector<f64, N>,
    ) -> IntegrationOutcome {
        let (ham, t_start, direction) = (&self.ham_f, self.tf, -1.0);
        let span = Span {
            t_start,
            direction,
            length: self.tf - self.t0,
        };
        let z0 = CostatePair {
            w: w0,
            y: end.p * w0 + end.v,
        };
        let sol = self.buffer(slot, &span, z0);
        let mut hint = 0usize;
        integrate_into(
            sol,
            #[inline(always)]
            |t, t_ref, z: &CostatePair<N>| {
                let (st, h) = sweep(t, hint);
                hint = h;
                ham.with(
                    t,
                    t_ref,
                    #[inline(always)]
                    |hm, bl| costate_rhs(hm, bl, &st, z),
                )
            },
            &span,
            z0,
            ham.system.breakpoints(),
            &self.settings.step,
            &self.limit(),
        );
        sol.outcome
    }

    fn fwd_init(&self) -> SweepState<N> {
        SweepState {
            p: SMatrix::zeros(),
            v: self.x0,
        }
    }

    /// `ν(tf)`: the goal with the free components swapped for their (zero) costates.
    fn nu_tf(&self) -> SVector<f64, N> {
        swap(&self.mask, &self.xf, &SVector::zeros()).0
    }

    pub(crate) fn bwd_init(&self) -> SweepState<N> {
        SweepState {
            p: SMatrix::zeros(),
            v: self.nu_tf(),
        }
    }

    /// [`Method::TwoSweep`]: both sweeps, and the conditioning at every node of the forward sweep
    /// (and at `tf`).
    pub(crate) fn two_sweep(&self, plan: &mut Plan<N, M>) -> Outcome {
        let mut out = Outcome {
            status: PlanStatus::Converged,
            worst_cond: 0.0,
            forward_steps: None,
        };
        out.note(self.sweep(&mut plan.forward, false, self.fwd_init()));
        out.note(self.sweep(&mut plan.backward, true, self.bwd_init()));
        let (Some(f), Some(b)) = (&plan.forward, &plan.backward) else {
            return out;
        };
        let mut hint = b.steps.len();
        for st in f
            .steps
            .iter()
            .map(|s| (self.t0 + s.s0, s.eval(0.0)))
            .chain([(self.tf, f.final_state())])
        {
            let (sb, h) = b.eval_t(st.0, hint);
            hint = h;
            out.worst_cond = out
                .worst_cond
                .max(lambda_condition(&sb.p, &self.mask, &st.1.p));
        }
        out
    }

    /// [`Method::Forward`]: the forward sweep (the goal enters through `λ(tf)`), the costate solve
    /// at `tf` and the costate integration back along it. ([`Method::Backward`] is the resumable
    /// `crate::sliced::SolveJob`.)
    pub(crate) fn forward_sweep(&self, plan: &mut Plan<N, M>) -> Outcome {
        if self.capacity.is_none() {
            let steps = crate::memory::estimated_steps(
                self.settings,
                self.tf - self.t0,
                self.ham_f.system.breakpoints().len(),
            );
            let step_bytes = std::mem::size_of::<crate::dopri5::DenseStep<SweepState<N>>>();
            if !crate::memory::holds_forward_sweep(steps, step_bytes) {
                return self.forward_checkpointed(plan);
            }
        }
        let mut out = Outcome {
            status: PlanStatus::Converged,
            worst_cond: 0.0,
            forward_steps: None,
        };
        let mut sweep = plan.forward.take();
        out.note(self.sweep(&mut sweep, false, self.fwd_init()));
        let Some(sw) = &sweep else { return out };
        let end = sw.final_state();
        match self.goal_costate(&end) {
            Some((w0, c)) => {
                out.worst_cond = c;
                out.note(self.costate_along(
                    &mut plan.costate,
                    #[inline(always)]
                    |t, h| sw.eval_t(t, h),
                    end,
                    w0,
                ));
            }
            None => {
                out.status = PlanStatus::IllConditioned;
                out.worst_cond = f64::INFINITY;
                invalidate(&mut plan.costate);
            }
        }
        plan.forward = sweep;
        out
    }

    /// The costate at `tf` from the end of the forward sweep, and the condition number.
    fn goal_costate(&self, end: &SweepState<N>) -> Option<(SVector<f64, N>, f64)> {
        solve_lambda(
            &SMatrix::zeros(),
            &self.nu_tf(),
            &self.mask,
            &end.p,
            &end.v,
            true,
        )
    }

    /// [`Work::forward_sweep`] with growing buffers: the same numbers, bit for bit, with the forward
    /// sweep kept as checkpoints while the costate is integrated along it (recomputed a chunk at a
    /// time, [`Checkpointed`]) and dropped after, so that a plan's memory is its costate's steps.
    /// The plan keeps the sweep's header (counters, outcome) without steps.
    fn forward_checkpointed(&self, plan: &mut Plan<N, M>) -> Outcome {
        let mut out = Outcome {
            status: PlanStatus::Converged,
            worst_cond: 0.0,
            forward_steps: None,
        };
        let ham = &self.ham_f;
        let mut f = ham.sweep_rhs();
        let span = Span {
            t_start: self.t0,
            direction: 1.0,
            length: self.tf - self.t0,
        };
        let (bps, control) = (ham.system.breakpoints(), &self.settings.step);
        let mut sw = Checkpointed::integrate(
            &mut f,
            &span,
            self.fwd_init(),
            bps,
            control,
            self.settings.max_steps,
        );
        out.note(sw.header.outcome);
        out.forward_steps = Some(sw.steps());
        let end = sw.final_state();
        match self.goal_costate(&end) {
            Some((w0, c)) => {
                out.worst_cond = c;
                let eval = hot(
                    #[inline(always)]
                    |t, h| sw.eval_t(t, h, &mut f, bps, control),
                );
                out.note(self.costate_along(&mut plan.costate, eval, end, w0));
            }
            None => {
                out.status = PlanStatus::IllConditioned;
                out.worst_cond = f64::INFINITY;
                invalidate(&mut plan.costate);
            }
        }
        plan.forward = Some(sw.header);
        out
    }
}

/// Marks a costate buffer as absent without freeing it: no steps, a NaN start (evaluates to NaN).
pub(crate) fn invalidate<const N: usize>(slot: &mut Option<DenseSolution<CostatePair<N>>>) {
    if let Some(c) = slot {
        c.steps.clear();
        c.rejected = 0;
        c.rhs_evals = 0;
        c.outcome = IntegrationOutcome::Completed;
        let nan = SVector::<f64, N>::from_element(f64::NAN);
        c.y0 = CostatePair { w: nan, y: nan };
    }
}

/// The end of every solve: the step statistics, the status (with the conditioning check), the
/// constant Hamiltonian of a time-invariant system, the endpoint errors and the cost; returns the
/// status.
pub(crate) fn finish<const N: usize, const M: usize>(
    plan: &mut Plan<N, M>,
    w: &Work<'_, N, M>,
    out: &Outcome,
    settings: &RiccatiSettings,
) -> PlanStatus {
    let system = w.ham_f.system;
    plan.stats = step_stats(plan);
    if let Some(n) = out.forward_steps {
        plan.stats.forward_steps = n;
    }
    plan.stats.max_condition = out.worst_cond;
    plan.status = out.status;
    if plan.status.is_ok() && (out.worst_cond.is_nan() || out.worst_cond > settings.max_condition) {
        plan.status = PlanStatus::IllConditioned;
    }
    plan.ham_const = if system.is_time_invariant() {
        Some(Hamiltonian::new(&system.coefficients(w.t0, w.t0)))
    } else {
        None
    };
    endpoints_and_cost(plan, &w.x0, &w.xf);
    plan.status
}

/// The step counts of the plan's integrations.
fn step_stats<const N: usize, const M: usize>(plan: &Plan<N, M>) -> PlanStats {
    let mut stats = PlanStats::default();
    for d in [&plan.forward, &plan.backward].into_iter().flatten() {
        stats.rejected_steps += d.rejected;
        stats.rhs_evals += d.rhs_evals;
    }
    if let Some(c) = &plan.costate {
        stats.rejected_steps += c.rejected;
        stats.rhs_evals += c.rhs_evals;
        stats.costate_steps = c.steps.len();
    }
    stats.forward_steps = plan.forward.as_ref().map_or(0, |d| d.steps.len());
    stats.backward_steps = plan.backward.as_ref().map_or(0, |d| d.steps.len());
    stats
}

/// Endpoint errors and the cost `E = ½ (λ(t0)ᵀ X(t0) − λ(tf)ᵀ X(tf))`; a non-finite one turns a
/// converged status into [`PlanStatus::NonFinite`].
fn endpoints_and_cost<const N: usize, const M: usize>(
    plan: &mut Plan<N, M>,
    x0: &SVector<f64, N>,
    xf: &SVector<f64, N>,
) {
    let crate::Horizon { t0, tf } = plan.horizon();
    let mut cur = Cursor::default();
    let p0 = plan.eval(t0, &mut cur);
    let pf = plan.eval(tf, &mut cur);
    plan.stats.endpoint_error_start = (p0.x - x0).amax();
    let mut goal = 0.0f64;
    let mut free = 0.0f64;
    for i in 0..N {
        if plan.mask[i] {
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
}

/// `f` itself: lets a closure bound by `let` carry `#[inline(always)]` (an attribute on a closure
/// is accepted in argument position only), so that it inlines into the function of
/// `hrc_model::simd::dispatch` that calls it.
#[inline(always)]
fn hot<F>(f: F) -> F {
    f
}
