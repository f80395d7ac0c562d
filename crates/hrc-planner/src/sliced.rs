//! A resumable solve of [`Method::Backward`](crate::Method::Backward) into an existing plan: the
//! backward Riccati sweep, the costate solve at `t0` and the costate integration, as a state machine
//! that advances by a bounded amount of work per call ([`SolveJob`]), counted in Riccati trial
//! steps: a trial step of the costate integration counts as [`COSTATE_TRIAL_COST`]`/`
//! [`SWEEP_TRIAL_COST`] of one, its cost relative to a Riccati trial step (Panda, `n_e = 3`:
//! about 71 600 and 14 900 instructions; docs/BENCHMARKS.md, "Worst-case tick"). The
//! online planner's time-sliced re-sweep runs one slice per control tick; [`crate::solve`] and the
//! in-tick re-sweep run the same job without a budget (the same code, so the same numbers, bit for
//! bit).

use std::time::Instant;

use nalgebra::SMatrix;

use crate::integrator::{Span, Stepper};
use crate::plan::{Plan, PlanStatus};
use crate::settings::RiccatiSettings;
use crate::sweep::{costate_rhs, solve_lambda, swap, CostatePair, SweepState};
use crate::work::{finish, invalidate, Outcome, Work};

/// The work units of one trial step of the Riccati sweep (6 right-hand sides of `Π̇, ν̇`).
pub(crate) const SWEEP_TRIAL_COST: usize = 5;
/// The work units of one trial step of the costate integration (6 right-hand sides of `ẇ, ẏ`,
/// each with one dense-output evaluation of the sweep).
pub(crate) const COSTATE_TRIAL_COST: usize = 1;

/// Where a [`SolveJob`] stands.
#[derive(Debug, Clone, Copy)]
enum Phase<const N: usize> {
    /// The backward sweep of `(Π, ν)` from `tf` to `t0`.
    Sweep(Stepper<SweepState<N>>),
    /// The costate integration from `t0` to `tf` along the finished sweep (`hint`: the sweep step
    /// of the last evaluation).
    Costate(Stepper<CostatePair<N>>, usize),
    /// Finished: status, statistics and cost are set.
    Done(PlanStatus),
}

/// A backward-method solve of a plan's own boundary and system into its buffers, advanced in
/// slices of at most a given number of integrator trial steps ([`SolveJob::advance`]). Holds no
/// reference to the plan: the caller passes the same plan, settings and capacity to every call.
/// Allocates nothing when the plan holds its buffers and a capacity is given.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SolveJob<const N: usize> {
    phase: Phase<N>,
    out: Outcome,
    /// Wall time spent inside the calls so far, s (for `PlanStats::solve_time_s`).
    busy_s: f64,
    /// Work units spent so far.
    units: usize,
}

impl<const N: usize> SolveJob<N> {
    /// Starts the solve of `plan` (its boundary and system already set and validated): sets its
    /// mask and method, drops a forward sweep and starts the backward one.
    pub(crate) fn begin<const M: usize>(
        plan: &mut Plan<N, M>,
        settings: &RiccatiSettings,
        capacity: Option<usize>,
    ) -> Self {
        let started = Instant::now();
        let system = plan.system.clone();
        let w = Work::of(plan, system.as_ref(), settings, capacity);
        plan.mask = w.mask;
        plan.method = crate::Method::Backward;
        plan.forward = None;
        let init = w.bwd_init();
        let span = Span {
            t_start: w.tf,
            direction: -1.0,
            length: w.tf - w.t0,
        };
        let sol = w.buffer(&mut plan.backward, &span, init);
        let st = Stepper::begin(sol, &span, init);
        Self {
            phase: Phase::Sweep(st),
            out: Outcome {
                status: PlanStatus::Converged,
                worst_cond: 0.0,
                forward_steps: None,
            },
            busy_s: started.elapsed().as_secs_f64(),
            units: 0,
        }
    }

    /// The work done so far, in Riccati trial steps (rounded up).
    pub(crate) fn trials(&self) -> usize {
        self.units.div_ceil(SWEEP_TRIAL_COST)
    }

    /// Advances the solve by at most the work of `max_trials` Riccati trial steps (a costate trial
    /// step counts as a fraction of one, see the module documentation), plus the constant work
    /// between the phases (the costate solve at `t0`, the statistics and the cost at the end);
    /// returns the plan's status when it finished (also on later calls), `None` while it is in
    /// progress. `max_trials = 0` does nothing.
    pub(crate) fn advance<const M: usize>(
        &mut self,
        plan: &mut Plan<N, M>,
        settings: &RiccatiSettings,
        capacity: Option<usize>,
        max_trials: usize,
    ) -> Option<PlanStatus> {
        if let Phase::Done(s) = self.phase {
            return Some(s);
        }
        let started = Instant::now();
        let system = plan.system.clone();
        let w = Work::of(plan, system.as_ref(), settings, capacity);
        let units = max_trials.saturating_mul(SWEEP_TRIAL_COST);
        let mut budget = units;
        loop {
            match &mut self.phase {
                Phase::Sweep(st) => {
                    let Some(sol) = plan.backward.as_mut() else {
                        unreachable!("begin created the sweep buffer")
                    };
                    let ham = &w.ham_b;
                    let done = st.advance(
                        sol,
                        ham.sweep_rhs(),
                        ham.system.breakpoints(),
                        &settings.step,
                        &w.limit(),
                        (&mut budget, SWEEP_TRIAL_COST),
                    );
                    if !done {
                        break;
                    }
                    self.out.note(sol.outcome);
                    self.phase = self.costate_start(plan, &w);
                }
                Phase::Costate(st, hint) => {
                    let (Some(sw), Some(sol)) = (plan.backward.as_ref(), plan.costate.as_mut())
                    else {
                        unreachable!("the costate phase has both buffers")
                    };
                    let ham = &w.ham_b;
                    let done = st.advance(
                        sol,
                        #[inline(always)]
                        |t, t_ref, z: &CostatePair<N>| {
                            let (s, h) = sw.eval_t(t, *hint);
                            *hint = h;
                            ham.with(
                                t,
                                t_ref,
                                #[inline(always)]
                                |hm, bl| costate_rhs(hm, bl, &s, z),
                            )
                        },
                        ham.system.breakpoints(),
                        &settings.step,
                        &w.limit(),
                        (&mut budget, COSTATE_TRIAL_COST),
                    );
                    if !done {
                        break;
                    }
                    self.out.note(sol.outcome);
                    self.phase = Phase::Done(finish(plan, &w, &self.out, settings));
                }
                Phase::Done(_) => break,
            }
        }
        self.units += units - budget;
        self.busy_s += started.elapsed().as_secs_f64();
        if let Phase::Done(s) = self.phase {
            plan.stats.solve_time_s = self.busy_s;
            Some(s)
        } else {
            None
        }
    }

    /// After the sweep: `λ(t0)` from `X0`, and the start of the costate integration (or, when that
    /// solve is ill-conditioned, the end).
    fn costate_start<const M: usize>(
        &mut self,
        plan: &mut Plan<N, M>,
        w: &Work<'_, N, M>,
    ) -> Phase<N> {
        let Some(sw) = plan.backward.as_ref() else {
            unreachable!("begin created the sweep buffer")
        };
        let end = sw.final_state();
        let solved = solve_lambda(&end.p, &end.v, &w.mask, &SMatrix::zeros(), &w.x0, true)
            .map(|(lam0, c)| (swap(&w.mask, &w.x0, &lam0).1, c));
        match solved {
            Some((w0, c)) => {
                self.out.worst_cond = c;
                let span = Span {
                    t_start: w.t0,
                    direction: 1.0,
                    length: w.tf - w.t0,
                };
                let z0 = CostatePair {
                    w: w0,
                    y: end.p * w0 + end.v,
                };
                let sol = w.buffer(&mut plan.costate, &span, z0);
                Phase::Costate(Stepper::begin(sol, &span, z0), 0)
            }
            None => {
                self.out.status = PlanStatus::IllConditioned;
                self.out.worst_cond = f64::INFINITY;
                invalidate(&mut plan.costate);
                Phase::Done(finish(plan, w, &self.out, w.settings))
            }
        }
    }
}
