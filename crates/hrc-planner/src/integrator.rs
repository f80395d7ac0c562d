//! Dormand–Prince 5(4) Runge–Kutta integration with error control and 4th-order dense output
//! (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.5 and §II.6, code `DOPRI5`), on fixed-size states:
//! the step-size control and the segments between breakpoints (the step itself is in `dopri5.rs`).
//!
//! The integrator never steps across a parameter breakpoint: each segment between breakpoints is
//! integrated on its own, and the right-hand side receives the segment midpoint as `t_ref` so that a
//! parameter that jumps at a knot is evaluated from the correct side.

use crate::dopri5::trial;
pub use crate::dopri5::{DenseStep, OdeState};
use crate::settings::StepControl;

/// How an integration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntegrationOutcome {
    /// Reached the end.
    Completed,
    /// Stopped after the step budget.
    MaxSteps,
    /// The step size fell below the round-off limit.
    StepTooSmall,
    /// A non-finite value appeared.
    NonFinite,
    /// The fixed step buffer ([`StepLimit::capacity`]) was full.
    CapacityExceeded,
    /// Growing the step buffer failed: the allocator refused the memory (e.g. under `ulimit -v` or a
    /// cgroup limit).
    OutOfMemory,
}

/// A dense solution on `s ∈ [0, length]` (`length` of the [`Span`]), where `t = t_start + direction · s`.
#[derive(Debug, Clone)]
pub struct DenseSolution<S> {
    /// `t` at `s = 0`.
    pub t_start: f64,
    /// `+1` (forward in time) or `−1` (backward).
    pub direction: f64,
    /// Accepted steps, in increasing `s`.
    pub steps: Vec<DenseStep<S>>,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
    /// How it ended.
    pub outcome: IntegrationOutcome,
    /// The initial state.
    pub y0: S,
}

impl<S: OdeState> DenseSolution<S> {
    /// Index of the step containing `s`, starting the search from `hint`.
    #[inline]
    pub fn locate(&self, s: f64, hint: usize) -> usize {
        locate_span(self.steps.len(), hint, s, |i| {
            (self.steps[i].s0, self.steps[i].h)
        })
    }

    /// The state at time `t` (clamped to the covered interval), with a search hint; returns the step
    /// index used as the next hint.
    #[inline(always)]
    pub fn eval_t(&self, t: f64, hint: usize) -> (S, usize) {
        if self.steps.is_empty() {
            return (self.y0, 0);
        }
        let s = (self.direction * (t - self.t_start)).max(0.0);
        let i = self.locate(s, hint);
        let st = &self.steps[i];
        let theta = ((s - st.s0) / st.h).clamp(0.0, 1.0);
        (st.eval(theta), i)
    }

    /// [`DenseSolution::eval_t`] written into `out` (the same bits): the feedback law's state is
    /// evaluated in its own slot (a 42-number state is otherwise copied by a `memcpy` call).
    #[inline(always)]
    pub fn eval_t_into(&self, t: f64, hint: usize, out: &mut S) -> usize {
        if self.steps.is_empty() {
            *out = self.y0;
            return 0;
        }
        let s = (self.direction * (t - self.t_start)).max(0.0);
        let i = self.locate(s, hint);
        let st = &self.steps[i];
        let theta = ((s - st.s0) / st.h).clamp(0.0, 1.0);
        st.eval_into(theta, out);
        i
    }
    /// The state at the end of the covered interval.
    pub fn final_state(&self) -> S {
        self.steps.last().map(|s| s.end()).unwrap_or(self.y0)
    }
}

/// The interval of an integration: `t = t_start + direction · s`, `s ∈ [0, length]`.
#[derive(Debug, Clone, Copy)]
pub struct Span {
    /// `t` at `s = 0`, s.
    pub t_start: f64,
    /// `+1` (forward in time) or `−1` (backward).
    pub direction: f64,
    /// Length, s.
    pub length: f64,
}

/// How many accepted steps an integration may take and store.
#[derive(Debug, Clone, Copy)]
pub struct StepLimit {
    /// The settings' budget (`planner.max_steps`): reaching it ends with [`IntegrationOutcome::MaxSteps`].
    pub max_steps: usize,
    /// `Some(n)`: the step buffer holds at most `n` steps and never grows (reaching `n` below
    /// `max_steps` ends with [`IntegrationOutcome::CapacityExceeded`]); `None`: it grows as needed.
    pub capacity: Option<usize>,
}

impl<S: OdeState> DenseSolution<S> {
    /// An empty solution with room for `capacity` steps (allocates once).
    pub fn with_capacity(y0: S, capacity: usize) -> Self {
        let mut s = Self::try_with_capacity(y0, 0);
        s.steps.reserve_exact(capacity);
        s
    }

    /// An empty solution with room for up to `capacity` steps: when the allocator refuses that
    /// much, the buffer starts empty (it grows fallibly as the integration goes, and an integration
    /// whose steps do not fit ends with [`IntegrationOutcome::OutOfMemory`]).
    pub fn try_with_capacity(y0: S, capacity: usize) -> Self {
        let mut steps = Vec::new();
        let _ = steps.try_reserve_exact(capacity);
        Self {
            t_start: 0.0,
            direction: 1.0,
            steps,
            rejected: 0,
            rhs_evals: 0,
            outcome: IntegrationOutcome::Completed,
            y0,
        }
    }
}

/// The end of the segment after `after` (in `s`): the first breakpoint strictly inside
/// `(after, length)`, else `length`. Equivalent to walking the sorted list of breakpoints, without
/// building it.
fn next_cut(breakpoints: &[f64], span: &Span, after: f64) -> f64 {
    let mut cut = span.length;
    for &b in breakpoints {
        let s = span.direction * (b - span.t_start);
        if s > after && s > 0.0 && s < span.length && s < cut {
            cut = s;
        }
    }
    cut
}

/// The number of steps a growing step buffer reserves up front: one per 10 ms (adaptive, at most
/// 10⁵) or the fixed step count, plus one per segment, and never more than the step budget
/// `max_steps` (the integration stops there).
pub fn reserve_estimate(
    span: &Span,
    breakpoints: &[f64],
    control: &StepControl,
    max_steps: usize,
) -> usize {
    let n_cuts = 1 + breakpoints
        .iter()
        .map(|&b| span.direction * (b - span.t_start))
        .filter(|&s| s > 0.0 && s < span.length)
        .count();
    let est = match control {
        StepControl::Adaptive { .. } => (span.length / 1e-2).min(1e5) as usize,
        StepControl::Fixed { h } => ((span.length / h).ceil() as usize).min(1 << 22),
    };
    (est + n_cuts).min(max_steps)
}

/// Integrates `dy/dt = f(t, t_ref, y)` from `span.t_start` over `span.length` seconds in
/// `span.direction` (`±1`), stopping at every breakpoint (given in `t`), into `sol`, reusing its step
/// buffer (cleared first). With
/// `limit.capacity = Some(n)` nothing is allocated: the integration stops with
/// [`IntegrationOutcome::CapacityExceeded`] instead of storing step `n + 1`.
///
/// The same integration as a [`Stepper`] advanced without a trial budget (the same code, so the
/// same numbers as an integration advanced in slices).
pub fn integrate_into<S, F>(
    sol: &mut DenseSolution<S>,
    f: F,
    span: &Span,
    y0: S,
    breakpoints: &[f64],
    control: &StepControl,
    limit: &StepLimit,
) where
    S: OdeState,
    F: FnMut(f64, f64, &S) -> S,
{
    let mut st = Stepper::begin(sol, span, y0);
    let mut unlimited = usize::MAX;
    st.advance(sol, f, breakpoints, control, limit, (&mut unlimited, 1));
}

/// A resumable integration (the state of [`integrate_into`] between two calls): each
/// [`Stepper::advance`] takes at most a given number of trial steps (accepted or rejected, 6
/// right-hand-side evaluations each; a segment start adds 1 or 2), so the work of one call is
/// bounded. The accepted steps go into the caller's [`DenseSolution`], which must be the one given
/// to [`Stepper::begin`] and must not be touched in between. Allocates nothing itself.
#[derive(Debug, Clone, Copy)]
pub struct Stepper<S> {
    span: Span,
    at: Position<S>,
    cut: f64,
    seg: Option<Segment<S>>,
    finished: bool,
}

/// The step-size control state inside one segment between breakpoints.
#[derive(Debug, Clone, Copy)]
struct Segment<S> {
    s_end: f64,
    seg: f64,
    s_ref: f64,
    k1: S,
    h: f64,
    fixed: bool,
    rtol: f64,
    atol: f64,
    last_rejected: bool,
}

/// What one trial step did.
enum Trial {
    Continue,
    SegmentDone,
}

impl<S: OdeState> Stepper<S> {
    /// Starts an integration over `span` from `y0` into `sol` (cleared; its buffer kept).
    pub fn begin(sol: &mut DenseSolution<S>, span: &Span, y0: S) -> Self {
        sol.t_start = span.t_start;
        sol.direction = span.direction;
        sol.steps.clear();
        sol.rejected = 0;
        sol.rhs_evals = 0;
        sol.outcome = IntegrationOutcome::Completed;
        sol.y0 = y0;
        Self {
            span: *span,
            at: Position {
                s: 0.0,
                y: y0,
                h_prev: None,
            },
            cut: 0.0,
            seg: None,
            finished: false,
        }
    }

    /// Advances while `budget.0` holds the cost `budget.1` (≥ 1) of one more trial step, taking that
    /// cost from it per trial; returns true when the integration ended (then `sol.outcome` says
    /// how). `f`, `breakpoints`, `control` and `limit` must be the same at every call of one
    /// integration.
    pub fn advance<F>(
        &mut self,
        sol: &mut DenseSolution<S>,
        mut f: F,
        breakpoints: &[f64],
        control: &StepControl,
        limit: &StepLimit,
        (budget, cost): (&mut usize, usize),
    ) -> bool
    where
        F: FnMut(f64, f64, &S) -> S,
    {
        let Span {
            t_start, direction, ..
        } = self.span;
        // Each right-hand side runs through the runtime target-feature dispatch
        // (`hrc_model::simd`): `f` and the products it does inline into the AVX2 copy.
        let mut g = |s: f64, s_ref: f64, y: &S| -> S {
            hrc_model::simd::dispatch(Rhs {
                f: &mut f,
                t: t_start + direction * s,
                t_ref: t_start + direction * s_ref,
                y,
                negate: direction < 0.0,
            })
        };
        while !self.finished {
            if *budget < cost.max(1) {
                return false;
            }
            let Some(seg) = self.seg.as_mut() else {
                if self.cut >= self.span.length {
                    self.finished = true;
                    break;
                }
                self.cut = next_cut(breakpoints, &self.span, self.cut);
                if self.cut - self.at.s > 0.0 {
                    // At a breakpoint the right-hand side may jump: k1 is recomputed for the next
                    // segment.
                    self.seg = Some(start_segment(sol, &mut g, &self.at, self.cut, control));
                }
                continue;
            };
            *budget -= cost.max(1);
            match trial_step(sol, &mut g, &mut self.at, seg, limit) {
                Ok(Trial::Continue) => {}
                Ok(Trial::SegmentDone) => self.seg = None,
                Err(o) => {
                    sol.outcome = o;
                    self.finished = true;
                }
            }
        }
        true
    }
}

/// One right-hand side `f(t, t_ref, y)` (negated for a backward integration, in the integration
/// variable) as an operation of the runtime target-feature dispatch.
struct Rhs<'a, F, S> {
    f: &'a mut F,
    t: f64,
    t_ref: f64,
    y: &'a S,
    negate: bool,
}

impl<F, S> pulp::WithSimd for Rhs<'_, F, S>
where
    S: OdeState,
    F: FnMut(f64, f64, &S) -> S,
{
    type Output = S;
    #[inline(always)]
    fn with_simd<V: pulp::Simd>(self, _: V) -> S {
        let mut d = (self.f)(self.t, self.t_ref, self.y);
        if self.negate {
            let z = d;
            d = S::zero();
            d.axpy(-1.0, &z);
        }
        d
    }
}

/// Where an integration stands: `s`, the state, and the step size proposed for the next segment.
#[derive(Debug, Clone, Copy)]
struct Position<S> {
    s: f64,
    y: S,
    h_prev: Option<f64>,
}

/// The first step size of a segment of length `seg` (fixed: `seg` split evenly), and whether the
/// steps are fixed.
fn first_step<S, G>(
    g: &mut G,
    at: &Position<S>,
    s_ref: f64,
    k1: &S,
    seg: f64,
    control: &StepControl,
    evals: &mut usize,
) -> (f64, bool)
where
    S: OdeState,
    G: FnMut(f64, f64, &S) -> S,
{
    match control {
        StepControl::Fixed { h } => {
            let n = (seg / h).ceil().max(1.0);
            (seg / n, true)
        }
        StepControl::Adaptive { rtol, atol, .. } => {
            let h0 = match at.h_prev {
                Some(hp) => hp,
                None => initial_step(g, at.s, s_ref, &at.y, k1, seg, *rtol, *atol, evals),
            };
            (h0.min(seg), false)
        }
    }
}

/// Starts the segment `[at.s, s_end]` between breakpoints: its first right-hand side and step size.
fn start_segment<S, G>(
    sol: &mut DenseSolution<S>,
    g: &mut G,
    at: &Position<S>,
    s_end: f64,
    control: &StepControl,
) -> Segment<S>
where
    S: OdeState,
    G: FnMut(f64, f64, &S) -> S,
{
    let seg = s_end - at.s;
    let s_ref = at.s + 0.5 * seg;
    let k1 = g(at.s, s_ref, &at.y);
    sol.rhs_evals += 1;
    let (h, fixed) = first_step(g, at, s_ref, &k1, seg, control, &mut sol.rhs_evals);
    let (rtol, atol) = match control {
        StepControl::Adaptive { rtol, atol, .. } => (*rtol, *atol),
        StepControl::Fixed { .. } => (1.0, 1.0),
    };
    Segment {
        s_end,
        seg,
        s_ref,
        k1,
        h,
        fixed,
        rtol,
        atol,
        last_rejected: false,
    }
}

/// One trial step of the segment `sg`, appending it when accepted. `Err` is how the integration
/// ended early.
fn trial_step<S, G>(
    sol: &mut DenseSolution<S>,
    g: &mut G,
    at: &mut Position<S>,
    sg: &mut Segment<S>,
    limit: &StepLimit,
) -> Result<Trial, IntegrationOutcome>
where
    S: OdeState,
    G: FnMut(f64, f64, &S) -> S,
{
    const SAFETY: f64 = 0.9;
    const FAC_MIN: f64 = 0.2;
    const FAC_MAX: f64 = 10.0;
    let budget = limit
        .capacity
        .map_or(limit.max_steps, |c| c.min(limit.max_steps));
    if sol.steps.len() >= budget {
        return Err(if budget < limit.max_steps {
            IntegrationOutcome::CapacityExceeded
        } else {
            IntegrationOutcome::MaxSteps
        });
    }
    let (fixed, s_end) = (sg.fixed, sg.s_end);
    let s = at.s;
    let remaining = s_end - s;
    let mut is_last = false;
    let mut h = sg.h;
    if h >= remaining * (1.0 - 1e-12) {
        h = remaining;
        is_last = true;
    }
    if h <= 1e-14 * s.abs().max(1.0) {
        return Err(IntegrationOutcome::StepTooSmall);
    }
    let s_new = if is_last { s_end } else { s + h };
    let tr = trial(g, s, s_new, sg.s_ref, h, &at.y, &sg.k1);
    sol.rhs_evals += 6;
    let err = if fixed {
        0.0
    } else {
        tr.error(h, &at.y, &sg.k1, sg.atol, sg.rtol)
    };
    if !tr.y1.is_finite() || !err.is_finite() {
        if fixed || h < 1e-12 * sg.seg {
            return Err(IntegrationOutcome::NonFinite);
        }
        sg.h = h * 0.1;
        sol.rejected += 1;
        sg.last_rejected = true;
        return Ok(Trial::Continue);
    }
    if err <= 1.0 || fixed {
        if sol.steps.len() == sol.steps.capacity()
            && sol.steps.try_reserve(sol.steps.len().max(64)).is_err()
        {
            return Err(IntegrationOutcome::OutOfMemory);
        }
        sol.steps.push(tr.dense(s, s_new - s, h, &at.y, &sg.k1));
        at.y = tr.y1;
        sg.k1 = tr.k7;
        at.s = s_new;
        if !fixed {
            let mut fac = SAFETY * err.max(1e-10).powf(-0.2);
            fac = fac.clamp(FAC_MIN, if sg.last_rejected { 1.0 } else { FAC_MAX });
            at.h_prev = Some(h * fac);
            h *= fac;
        }
        sg.h = h;
        sg.last_rejected = false;
        if is_last {
            return Ok(Trial::SegmentDone);
        }
    } else {
        let fac = (SAFETY * err.powf(-0.2)).max(FAC_MIN);
        sg.h = h * fac;
        sol.rejected += 1;
        sg.last_rejected = true;
    }
    Ok(Trial::Continue)
}

/// Hairer's starting-step heuristic (`HINIT`).
fn initial_step<S, G>(
    g: &mut G,
    s: f64,
    s_ref: f64,
    y: &S,
    f0: &S,
    seg: f64,
    rtol: f64,
    atol: f64,
    evals: &mut usize,
) -> f64
where
    S: OdeState,
    G: FnMut(f64, f64, &S) -> S,
{
    let norm = |v: &S, y: &S| {
        let (sq, n) = S::err_sq(v, y, y, atol, rtol);
        (sq / n as f64).sqrt()
    };
    let d0 = norm(y, y);
    let d1 = norm(f0, y);
    let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h0 = h0.min(seg);
    let mut y1 = *y;
    y1.axpy(h0, f0);
    let f1 = g(s + h0, s_ref, &y1);
    *evals += 1;
    let mut df = f1;
    df.axpy(-1.0, f0);
    let d2 = norm(&df, y) / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(0.2)
    };
    (100.0 * h0).min(h1).min(seg)
}

/// Index of the step `[s0, s0 + h]` (`span(i)`, of `n` steps in order) containing `s`: a walk of a
/// few steps from `hint` (monotone sampling), else bisection; the first or last step outside the
/// covered interval, 0 when there are none. The one search of [`DenseSolution::locate`] and of the
/// checkpointed sweep (`crate::checkpoint`), so both find the same step.
#[inline]
pub(crate) fn locate_span(
    n: usize,
    hint: usize,
    s: f64,
    span: impl Fn(usize) -> (f64, f64),
) -> usize {
    if n == 0 {
        return 0;
    }
    let mut i = hint.min(n - 1);
    for _ in 0..4 {
        let (s0, h) = span(i);
        if s < s0 {
            if i == 0 {
                return 0;
            }
            i -= 1;
        } else if s > s0 + h {
            if i + 1 >= n {
                return n - 1;
            }
            i += 1;
        } else {
            return i;
        }
    }
    // The first step whose end is not before `s`.
    let (mut lo, mut hi) = (0, n);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        let (s0, h) = span(mid);
        if s0 + h < s {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    lo.min(n - 1)
}

#[cfg(test)]
mod tests;
