//! Online re-optimization from measured state (paper Section III, backward convention): the
//! allocation-free feedback law of a backward sweep, with a re-sweep when the goal or the parameters
//! change mid-task.
//!
//! Each tick takes the measured interaction state `X = [x_imp; ẋ_imp; f_h]` (the measured human force
//! enters `X`) and returns the optimal input `u(t, X) = −R⁻¹(Bᵀλ + SᵀX)` with `X = P_b(t)λ + V_b(t)`
//! (eq. `X_optimal`), and the next reference state from one RK4 step of `Ẋ = A X + B u` (eq. `xdot`).
//! Cost per tick: four evaluations of the feedback law (one per RK4 stage), each a dense-output
//! evaluation of `(P_b, V_b)` (42 numbers for `n_e = 2`) and one `3n_e × 3n_e` LU solve with its
//! condition number. Near `tf` the law is singular (`P_b → 0`) and the open-loop `u*(t)` is used.
//!
//! A re-sweep solves into a second plan whose buffers were reserved at creation
//! ([`OnlinePlanner::with_capacity`]) and swaps it in when it converged: it allocates nothing.

use std::sync::Arc;
use std::time::Instant;

use hrc_model::{Boundary, LtvSystem};
use nalgebra::SVector;

use crate::plan::{Cursor, FeedbackLaw, LtvProblem, Plan, PlanStatus};
use crate::sliced::SolveJob;
use crate::solve::{solve, solve_in_place};
use crate::sweep::Hamiltonian;
use crate::{Method, PlanError, RiccatiSettings};

mod background;
mod resume;
mod stages;
pub use background::BackgroundWake;
pub use resume::ResweepProgress;
use stages::StageData;

/// How the input of a tick was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TickMode {
    /// The optimal state feedback of the backward sweep.
    Feedback,
    /// Too close to the goal for the feedback law (`P_b → 0`): the open-loop optimal input `u*(t)` of the
    /// current plan is used instead, and the reference follows the plan.
    OpenLoop,
}

/// The result of one online tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick<const N: usize, const M: usize> {
    /// The input `u` for the acceleration feed-forward: the optimal input, blended for
    /// `resweep_blend_s` after a re-sweep ([`OnlinePlanner::tick`]).
    pub u: SVector<f64, M>,
    /// The optimal input `u(t, X)` of the current plan (equal to `u` outside a blend).
    pub u_plan: SVector<f64, M>,
    /// Reference state at `t + dt`.
    pub next: SVector<f64, N>,
    /// How `u` was obtained.
    pub mode: TickMode,
}

/// The default re-sweep capacity factor of [`OnlinePlanner::new`]: each integration of a re-sweep may
/// take up to twice the accepted steps its counterpart in the initial plan took.
pub const DEFAULT_RESWEEP_CAPACITY: f64 = 2.0;

/// An online planner: a backward-sweep plan queried as a feedback law every control tick, and a
/// second plan of the same capacity that re-sweeps solve into (double buffering).
pub struct OnlinePlanner<const N: usize, const M: usize> {
    plan: Plan<N, M>,
    spare: Plan<N, M>,
    capacity: usize,
    settings: RiccatiSettings,
    system: Arc<dyn LtvSystem<N, M>>,
    hint: usize,
    cursor: Cursor,
    stages: Box<StageData<N, M>>,
    /// The tick's feedback law, evaluated in place at each stage time; after a tick, the law at its
    /// last stage time `t + dt`: the next tick's first law when its `t` has the bits `law_time`
    /// (the same plan: cleared when a re-sweep swaps it).
    law: Option<FeedbackLaw<N>>,
    /// The bits of the time of `law` when it is carried to the next tick.
    law_time: Option<u64>,
    /// Largest condition number of the feedback solve accepted before falling back to open loop.
    pub max_condition: f64,
    /// Duration `T_b` of the input blend after a re-sweep, s (0 = none, the default; see
    /// [`OnlinePlanner::tick`]).
    pub resweep_blend_s: f64,
    last_u: Option<SVector<f64, M>>,
    blend: Option<InputBlend<M>>,
    blend_pending: bool,
    /// The time-sliced re-sweep in progress into `spare` ([`OnlinePlanner::begin_resweep_to`]).
    job: Option<SolveJob<N>>,
    /// The background worker, when [`OnlinePlanner::start_background`] made one.
    bg: Option<background::Background<N, M>>,
}

/// The input offset `δ = u_prev − u_plan(t_s)` of a re-sweep at `t_s`, faded out over `T_b`.
#[derive(Debug, Clone, Copy)]
struct InputBlend<const M: usize> {
    delta: SVector<f64, M>,
    t_start: f64,
}

/// [`OnlinePlanner::tick`] as an operation of the runtime target-feature dispatch.
struct TickOp<'a, const N: usize, const M: usize> {
    planner: &'a mut OnlinePlanner<N, M>,
    t: f64,
    x: &'a SVector<f64, N>,
    dt: f64,
}

impl<const N: usize, const M: usize> pulp::WithSimd for TickOp<'_, N, M> {
    type Output = Tick<N, M>;
    #[inline(always)]
    fn with_simd<V: pulp::Simd>(self, _: V) -> Tick<N, M> {
        self.planner.tick_body(self.t, self.x, self.dt)
    }
}

impl<const N: usize, const M: usize> OnlinePlanner<N, M> {
    /// Plans `problem` with the backward convention (the method in `settings` is overridden), with
    /// the re-sweep capacity factor [`DEFAULT_RESWEEP_CAPACITY`] (see [`OnlinePlanner::with_capacity`]).
    pub fn new(problem: &LtvProblem<N, M>, settings: &RiccatiSettings) -> Result<Self, PlanError> {
        Self::with_capacity(problem, settings, DEFAULT_RESWEEP_CAPACITY)
    }

    /// Plans `problem` with the backward convention and reserves the re-sweep workspace: each of the
    /// two integrations of a re-sweep (the backward sweep and the costate) may store up to
    /// `capacity = ⌈factor · n₀⌉` dense-output steps, `n₀` the larger step count of the two in this
    /// initial plan; both plans reserve that much (memory: `2 · capacity` steps of each kind, e.g.
    /// `(5·90 + 5·18)·8 B ≈ 4.3 kB` per step pair for `n_e = 3`). A re-sweep that would need more
    /// stops, keeps the current plan and reports [`PlanStatus::CapacityExceeded`]. `factor` must be
    /// finite and at least 1 (error naming `resweep_capacity` otherwise).
    pub fn with_capacity(
        problem: &LtvProblem<N, M>,
        settings: &RiccatiSettings,
        factor: f64,
    ) -> Result<Self, PlanError> {
        if !(factor.is_finite() && factor >= 1.0) {
            return Err(PlanError::InvalidSetting {
                what: "resweep_capacity".into(),
                expected: "a finite factor >= 1".into(),
                found: factor.to_string(),
            });
        }
        let settings = RiccatiSettings {
            method: Method::Backward,
            ..*settings
        };
        let mut plan = solve(problem, &settings)?;
        let st = plan.stats();
        let n0 = st.backward_steps.max(st.costate_steps).max(1);
        let capacity = (factor * n0 as f64).ceil() as usize;
        plan.reserve_steps(capacity);
        let mut spare = plan.clone();
        spare.reserve_steps(capacity);
        Ok(Self {
            plan,
            spare,
            capacity,
            settings,
            system: problem.system.clone(),
            hint: 0,
            cursor: Cursor::default(),
            stages: StageData::empty(),
            law: None,
            law_time: None,
            max_condition: 1e10,
            resweep_blend_s: 0.0,
            last_u: None,
            blend: None,
            blend_pending: false,
            job: None,
            bg: None,
        })
    }

    /// The step capacity of each re-sweep integration (see [`OnlinePlanner::with_capacity`]).
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// The current plan.
    pub fn plan(&self) -> &Plan<N, M> {
        &self.plan
    }

    /// Status of the current plan.
    pub fn status(&self) -> PlanStatus {
        self.plan.status()
    }

    /// The feedback law at `t` (`None` at or after `tf`, or see [`Plan::feedback_law`]). The
    /// conditioning is checked against `max_condition` at the start of a tick; the stages inside the
    /// tick pass `f64::INFINITY` (no check) and inherit the tick's decision.
    #[inline(always)]
    fn law_at(
        plan: &Plan<N, M>,
        hint: &mut usize,
        t: f64,
        max_condition: f64,
        out: &mut Option<FeedbackLaw<N>>,
    ) {
        if t < plan.horizon().tf {
            plan.feedback_law_into(t, hint, max_condition, out);
        } else {
            *out = None;
        }
    }

    /// The optimal input at `(t, x)`: the feedback law `law` at `t`, or the open-loop `u*(t)` near
    /// the goal.
    #[inline(always)]
    fn input(
        plan: &Plan<N, M>,
        cursor: &mut Cursor,
        (t, x): (f64, &SVector<f64, N>),
        law: Option<&FeedbackLaw<N>>,
        ham: &Hamiltonian<N, M>,
    ) -> (SVector<f64, M>, TickMode) {
        match law.and_then(
            #[inline(always)]
            |l| l.input(x, ham),
        ) {
            Some(u) => (u, TickMode::Feedback),
            None => (plan.eval(t, cursor).u, TickMode::OpenLoop),
        }
    }

    /// One control tick at time `t` (s) with the measured state `x`: the optimal input now, and the
    /// reference `dt` seconds later from one RK4 step of `Ẋ = A X + B u(t, X)`, with the feedback law
    /// re-evaluated at every stage (the continuously re-optimized flow; with no disturbance it reproduces
    /// the offline plan to the RK4 error, `O(dt⁴)`). The coefficients are evaluated once per distinct
    /// stage time (`t`, `t + dt/2`, `t + dt`). Allocation-free.
    ///
    /// After a re-sweep the new plan's input differs from the last one applied (a new goal asks for
    /// a new acceleration at once), and with inverse-dynamics feed-forward the torque would jump.
    /// With `resweep_blend_s = T_b > 0`, the first tick after the re-sweep (at `t_s`) takes
    /// `δ = u_prev − u_plan(t_s)` and returns `u = u_plan + δ (1 − σ((t − t_s)/T_b))` (σ the quintic
    /// smoothstep) for the next `T_b` seconds: `u` is continuous across the re-sweep and changes by at
    /// most about `1.9 |δ| dt / T_b` per tick more than the plan's own. Only the feed-forward is
    /// blended: `next` is the re-optimized flow of the new plan, so the reference still ends at the
    /// goal exactly.
    ///
    /// The tick runs through the runtime target-feature dispatch (`hrc_model::simd`; the same
    /// bits on every arch): the laws, their factors and the stage updates inline into its AVX2 copy.
    pub fn tick(&mut self, t: f64, x: &SVector<f64, N>, dt: f64) -> Tick<N, M> {
        hrc_model::simd::dispatch(TickOp {
            planner: self,
            t,
            x,
            dt,
        })
    }

    /// [`OnlinePlanner::tick`]'s body, compiled into each copy of the dispatch.
    #[inline(always)]
    fn tick_body(&mut self, t: f64, x: &SVector<f64, N>, dt: f64) -> Tick<N, M> {
        let crate::Horizon { t0, tf } = self.plan.horizon();
        let t = t.clamp(t0, tf);
        let t_ref = t + 0.5 * dt;
        let st = &mut self.stages;
        let sys = &*self.system;
        st.update(0, sys, t, t_ref);
        st.update(1, sys, t + 0.5 * dt, t_ref);
        st.update(2, sys, t + dt, t_ref);
        let (cs, hs) = (
            [&st.c[0], &st.c[1], &st.c[1], &st.c[2]],
            [&st.h[0], &st.h[1], &st.h[1], &st.h[2]],
        );
        let (plan, hint, cursor) = (&self.plan, &mut self.hint, &mut self.cursor);
        let law = &mut self.law;
        if self.law_time.take() == Some(t.to_bits()) && law.is_some() {
            if !law.as_ref().is_some_and(
                #[inline(always)]
                |l| l.is_within(self.max_condition),
            ) {
                *law = None;
            }
        } else {
            Self::law_at(plan, hint, t, self.max_condition, law);
        }
        let (u_plan, mode) = Self::input(plan, cursor, (t, x), law.as_ref(), hs[0]);
        let stage_cond = if mode == TickMode::Feedback {
            f64::INFINITY
        } else {
            0.0
        };
        // Stages 1 and 2 are both at t + dt/2: one law (one evaluation of (P_b, V_b) and one LU)
        // serves both. The law at t is no longer needed: each stage's law replaces it in place.
        let next = hrc_model::rk4::step(
            x,
            dt,
            #[inline(always)]
            |s, y| {
                let us = if s == 0 {
                    u_plan
                } else {
                    let ts = t + hrc_model::rk4::STAGE_OFFSETS[s] * dt;
                    if s != 2 {
                        Self::law_at(plan, hint, ts, stage_cond, law);
                    }
                    Self::input(plan, cursor, (ts, y), law.as_ref(), hs[s]).0
                };
                cs[s].A * y + cs[s].B * us
            },
        );
        let t3 = t + hrc_model::rk4::STAGE_OFFSETS[3] * dt;
        self.law_time = law.is_some().then_some(t3.to_bits());
        Tick {
            u: self.blend(t, dt, &u_plan),
            u_plan,
            next,
            mode,
        }
    }

    /// The blended feed-forward input at `t` (see [`OnlinePlanner::tick`]): starts a blend in the
    /// first tick after a re-sweep, ends it after `resweep_blend_s`, and remembers the input.
    fn blend(&mut self, t: f64, dt: f64, u_plan: &SVector<f64, M>) -> SVector<f64, M> {
        if std::mem::take(&mut self.blend_pending) {
            self.blend = match self.last_u {
                Some(prev) if self.resweep_blend_s > 0.0 => Some(InputBlend {
                    delta: prev - u_plan,
                    t_start: t,
                }),
                _ => None,
            };
        }
        let u = match &self.blend {
            Some(b) => {
                let r = ((t - b.t_start) / self.resweep_blend_s).clamp(0.0, 1.0);
                let u = u_plan + b.delta * (1.0 - hrc_model::Interp::Smooth.weight(r));
                if t + dt >= b.t_start + self.resweep_blend_s {
                    self.blend = None;
                }
                u
            }
            None => *u_plan,
        };
        self.last_u = Some(u);
        u
    }

    /// Re-plans from time `t_now` and measured state `x_now` to a new boundary (goal) and/or a new
    /// system (parameters): one backward sweep over `[t_now, tf]` plus the costate integration, into
    /// the spare plan's reserved buffers. **Allocates nothing** (the boundary's values are copied).
    /// The new plan replaces the current one only when it converged; otherwise the current plan (and
    /// system) stay and the returned status says why ([`PlanStatus::CapacityExceeded`] when the
    /// reserved capacity was too small). The new plan is bit-identical to
    /// `solve(&LtvProblem { system, boundary: {t0: t_now, x0: x_now, ..boundary} }, settings)`.
    pub fn resweep(
        &mut self,
        t_now: f64,
        x_now: &SVector<f64, N>,
        boundary: &Boundary,
        system: Option<Arc<dyn LtvSystem<N, M>>>,
    ) -> Result<PlanStatus, PlanError> {
        let started = Instant::now();
        boundary.validate(N)?;
        let system = system.unwrap_or_else(|| self.system.clone());
        target(&mut self.spare, boundary, system);
        self.resweep_spare(t_now, x_now, started)
    }

    /// [`OnlinePlanner::resweep`] to the goal state `xf`, keeping the current plan's end time, free
    /// terminal components and system. Allocates nothing.
    pub fn resweep_to(
        &mut self,
        t_now: f64,
        x_now: &SVector<f64, N>,
        xf: &SVector<f64, N>,
    ) -> Result<PlanStatus, PlanError> {
        let started = Instant::now();
        target_to(&mut self.spare, &self.plan, xf, self.system.clone());
        self.resweep_spare(t_now, x_now, started)
    }

    /// Solves the spare plan from `(t_now, x_now)` (its goal and system already set) and swaps it in
    /// when it converged. Replaces a time-sliced re-sweep in progress (it used the spare plan), and
    /// a background one's result will be dropped (this plan is newer).
    fn resweep_spare(
        &mut self,
        t_now: f64,
        x_now: &SVector<f64, N>,
        started: Instant,
    ) -> Result<PlanStatus, PlanError> {
        self.job = None;
        if let Some(bg) = self.bg.as_mut() {
            bg.mark_stale();
        }
        start_at(&mut self.spare, t_now, x_now)?;
        let status = solve_in_place(
            &mut self.spare,
            &self.settings,
            Some(self.capacity),
            started,
        );
        if status.is_ok() {
            std::mem::swap(&mut self.plan, &mut self.spare);
            self.installed();
        }
        Ok(status)
    }

    /// The bookkeeping after a new plan replaced `self.plan`: its system, a fresh search position,
    /// no carried law, and the input blend armed.
    fn installed(&mut self) {
        self.law = None;
        self.law_time = None;
        self.system = self.plan.system.clone();
        self.stages.forget_sources();
        self.hint = 0;
        self.cursor = Cursor::default();
        self.blend_pending = true;
    }
}

/// Sets `plan`'s goal, end time, free components and system to those of `boundary` and `system`
/// (copies the values: allocates nothing).
fn target<const N: usize, const M: usize>(
    plan: &mut Plan<N, M>,
    boundary: &Boundary,
    system: Arc<dyn LtvSystem<N, M>>,
) {
    let bd = &mut plan.boundary;
    bd.tf = boundary.tf;
    bd.xf.copy_from(&boundary.xf);
    bd.free_terminal.copy_from_slice(&boundary.free_terminal);
    plan.system = system;
}

/// Sets `plan`'s goal to `xf`, with the end time and free components of `current` and `system`.
fn target_to<const N: usize, const M: usize>(
    plan: &mut Plan<N, M>,
    current: &Plan<N, M>,
    xf: &SVector<f64, N>,
    system: Arc<dyn LtvSystem<N, M>>,
) {
    let (cur, bd) = (&current.boundary, &mut plan.boundary);
    bd.tf = cur.tf;
    bd.xf.copy_from_slice(xf.as_slice());
    bd.free_terminal.copy_from_slice(&cur.free_terminal);
    plan.system = system;
}

/// Sets `plan`'s start to `(t_now, x_now)` and validates its boundary.
fn start_at<const N: usize, const M: usize>(
    plan: &mut Plan<N, M>,
    t_now: f64,
    x_now: &SVector<f64, N>,
) -> Result<(), PlanError> {
    let bd = &mut plan.boundary;
    bd.t0 = t_now;
    bd.x0.copy_from_slice(x_now.as_slice());
    Ok(bd.validate(N)?)
}

#[cfg(test)]
mod tests;
