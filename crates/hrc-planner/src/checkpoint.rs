//! The forward Riccati sweep of [`crate::Method::Forward`] without its dense steps held: the
//! costate integration runs back along the sweep, but a plan of that method is evaluated from the
//! costate alone, so the sweep's steps (1.7 kB each for `n_e = 2`, ~3 per second of horizon at the
//! default tolerances) are only needed while the costate is integrated. They are kept as
//! checkpoints instead: the integrator's state every [`CHUNK`] accepted steps and the span
//! `(s0, h)` of every step (16 bytes); a chunk of steps is recomputed from its checkpoint when the
//! costate integration reaches it (two chunks cached). The recomputed steps are the same steps, bit
//! for bit (the same integrator from the same state), and a step is located by the same search as
//! [`DenseSolution::eval_t`], so the costate, and the plan, are those of the stored sweep.

use crate::integrator::{
    DenseSolution, DenseStep, IntegrationOutcome, OdeState, Span, StepLimit, Stepper,
};
use crate::settings::StepControl;

/// Accepted steps between two checkpoints.
pub(crate) const CHUNK: usize = 256;

/// Bytes of one checkpoint ([`Checkpointed`] keeps one per [`CHUNK`] steps) and of one step's span
/// (one per step) of a forward sweep with `N` states (the memory estimate, `memory.rs`).
pub(crate) fn sizes<const N: usize>() -> (usize, usize) {
    (
        std::mem::size_of::<Mark<crate::sweep::SweepState<N>>>(),
        std::mem::size_of::<StepSpan>(),
    )
}

/// The span of one accepted step.
#[derive(Debug, Clone, Copy)]
struct StepSpan {
    s0: f64,
    h: f64,
}

/// The integrator's state before the first step of a chunk.
struct Mark<S> {
    stepper: Stepper<S>,
    limit: StepLimit,
}

/// A cached chunk: its index and its steps.
struct Chunk<S> {
    index: usize,
    steps: DenseSolution<S>,
}

/// A finished integration stored as checkpoints ([`Checkpointed::integrate`]), evaluable like its
/// [`DenseSolution`] ([`Checkpointed::eval_t`]).
pub(crate) struct Checkpointed<S> {
    /// The integration's header: counters, outcome, start and direction, and no steps.
    pub(crate) header: DenseSolution<S>,
    spans: Vec<StepSpan>,
    marks: Vec<Mark<S>>,
    last: Option<DenseStep<S>>,
    cache: [Chunk<S>; 2],
    older: usize,
}

/// Advances `st` one trial at a time until `sol` holds `until` steps or the integration ends;
/// true when it ended. (A trial budget of one at every call: the numbers of an unbudgeted
/// integration, see [`Stepper`].)
fn advance_to<S: OdeState>(
    st: &mut Stepper<S>,
    sol: &mut DenseSolution<S>,
    f: &mut impl FnMut(f64, f64, &S) -> S,
    breakpoints: &[f64],
    control: &StepControl,
    limit: &StepLimit,
    until: usize,
) -> bool {
    loop {
        let mut one = 1usize;
        if st.advance(sol, &mut *f, breakpoints, control, limit, (&mut one, 1)) {
            return true;
        }
        if sol.steps.len() >= until {
            return false;
        }
    }
}

impl<S: OdeState> Checkpointed<S> {
    /// Integrates `f` over `span` from `y0` as [`crate::integrator::integrate_into`] would (the
    /// same steps and outcome; growing buffers), keeping checkpoints instead of the steps. `f` must
    /// be given again, the same, to [`Checkpointed::eval_t`].
    pub(crate) fn integrate(
        f: &mut impl FnMut(f64, f64, &S) -> S,
        span: &Span,
        y0: S,
        breakpoints: &[f64],
        control: &StepControl,
        max_steps: usize,
    ) -> Self {
        let mut sol = DenseSolution::with_capacity(y0, CHUNK + 1);
        let mut st = Stepper::begin(&mut sol, span, y0);
        let (mut spans, mut marks) = (Vec::new(), Vec::new());
        let mut last = None;
        loop {
            // The step budget of the chunk: what the whole integration has left.
            let limit = StepLimit {
                max_steps: max_steps.saturating_sub(spans.len()),
                capacity: None,
            };
            // Fallible growth, as the stored steps' (an allocation refused is the outcome).
            if marks.try_reserve(1).is_err() || spans.try_reserve(CHUNK).is_err() {
                sol.outcome = IntegrationOutcome::OutOfMemory;
                break;
            }
            marks.push(Mark { stepper: st, limit });
            let ended = advance_to(&mut st, &mut sol, f, breakpoints, control, &limit, CHUNK);
            spans.extend(sol.steps.iter().map(|d| StepSpan { s0: d.s0, h: d.h }));
            last = sol.steps.last().copied().or(last);
            sol.steps.clear();
            if ended {
                break;
            }
        }
        sol.steps = Vec::new();
        let empty = |sol: &DenseSolution<S>| Chunk {
            index: usize::MAX,
            steps: DenseSolution {
                steps: Vec::new(),
                ..sol.clone()
            },
        };
        Self {
            cache: [empty(&sol), empty(&sol)],
            header: sol,
            spans,
            marks,
            last,
            older: 0,
        }
    }

    /// Accepted steps of the integration.
    pub(crate) fn steps(&self) -> usize {
        self.spans.len()
    }

    /// The state at the end of the covered interval ([`DenseSolution::final_state`]).
    pub(crate) fn final_state(&self) -> S {
        self.last.map(|s| s.end()).unwrap_or(self.header.y0)
    }

    /// Index of the step containing `s`, from `hint`: [`DenseSolution::locate`] on the spans.
    fn locate(&self, s: f64, hint: usize) -> usize {
        let spans = &self.spans;
        crate::integrator::locate_span(spans.len(), hint, s, |i| (spans[i].s0, spans[i].h))
    }

    /// Step `i`, recomputing its chunk from the checkpoint when neither cached chunk holds it.
    fn step(
        &mut self,
        i: usize,
        f: &mut impl FnMut(f64, f64, &S) -> S,
        breakpoints: &[f64],
        control: &StepControl,
    ) -> DenseStep<S> {
        let c = i / CHUNK;
        if let Some(ch) = self.cache.iter().find(|ch| ch.index == c) {
            return ch.steps.steps[i % CHUNK];
        }
        let slot = self.older;
        self.older = 1 - slot;
        let mark = &self.marks[c];
        let mut st = mark.stepper;
        let ch = &mut self.cache[slot];
        ch.steps.steps.clear();
        if ch.steps.steps.capacity() < CHUNK + 1 {
            ch.steps.steps.reserve_exact(CHUNK + 1);
        }
        advance_to(
            &mut st,
            &mut ch.steps,
            f,
            breakpoints,
            control,
            &mark.limit,
            CHUNK,
        );
        ch.index = c;
        ch.steps.steps[i % CHUNK]
    }

    /// The state at time `t` (clamped to the covered interval) and the step used, from a search
    /// hint: [`DenseSolution::eval_t`] of the stored integration, bit for bit. `f`, `breakpoints`
    /// and `control` are those of [`Checkpointed::integrate`].
    pub(crate) fn eval_t(
        &mut self,
        t: f64,
        hint: usize,
        f: &mut impl FnMut(f64, f64, &S) -> S,
        breakpoints: &[f64],
        control: &StepControl,
    ) -> (S, usize) {
        if self.spans.is_empty() {
            return (self.header.y0, 0);
        }
        let s = (self.header.direction * (t - self.header.t_start)).max(0.0);
        let i = self.locate(s, hint);
        let st = self.step(i, f, breakpoints, control);
        let theta = ((s - st.s0) / st.h).clamp(0.0, 1.0);
        (st.eval(theta), i)
    }
}
