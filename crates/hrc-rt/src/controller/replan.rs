//! The controller side of a re-plan that does not block the tick (`online.replan_mode`,
//! `crate::ReplanMode`): start a time-sliced or background re-sweep in the deciding tick, advance
//! it in each following tick, and switch the goal in the tick where the new plan takes effect.

use hrc_planner::ResweepProgress;
use nalgebra::SVector;

use super::{OnlineCore, V};
use crate::error::OnlineError;
use crate::replan::ReplanMode;
use crate::system::TaskSystem;

/// A re-plan started but not yet in effect.
#[derive(Debug, Clone, Copy)]
pub(super) struct Pending<const NE: usize> {
    /// The goal it plans to, m (world).
    goal: V<NE>,
    /// The deciding tick's time (the plan's start), s.
    t: f64,
    /// Ticks that advanced it so far (the deciding one included).
    ticks: usize,
}

impl<const NX: usize, const NE: usize, S: TaskSystem<NX, NE>> OnlineCore<NX, NE, S> {
    /// Starts a re-sweep from `x0` (goal-centred, at `t`) to the goal `g_new` without solving it:
    /// [`OnlineCore::advance_replan`] does the work in this tick and the next ones.
    pub(super) fn begin_replan(
        &mut self,
        t: f64,
        g_new: &V<NE>,
        x0: &SVector<f64, NX>,
        xf: &SVector<f64, NX>,
    ) {
        match self.planner.begin_resweep_to(t, x0, xf) {
            Ok(true) => {
                self.pending = Some(Pending {
                    goal: *g_new,
                    t,
                    ticks: 0,
                })
            }
            _ => self.stats.failed_replans += 1,
        }
    }

    /// One tick of the re-plan in progress (if any): a slice of `online.resweep_slice_steps`
    /// integrator steps (time-sliced) or a look at the worker (background). When the new plan is
    /// finished and converged it is in effect from this tick on: the goal switches with it, and
    /// the input blend (`online.replan_blend`) starts. Allocates nothing.
    pub(super) fn advance_replan(&mut self) {
        let Some(p) = self.pending.as_mut() else {
            return;
        };
        p.ticks += 1;
        let slice = crate::replan::resweep_slice_steps(self.cfg.online.resweep_slice_steps, NX);
        match self.planner.advance_resweep(slice) {
            ResweepProgress::Running => {}
            ResweepProgress::Finished(st) if st.is_ok() => {
                let p = *p;
                self.pending = None;
                self.goal = p.goal;
                self.goal_ramp = None;
                self.stats.replans += 1;
                // The wall time of its slices together (the sliced solve's own clock).
                let busy = self.planner.plan().stats().solve_time_s;
                self.stats.max_replan_time_s = self.stats.max_replan_time_s.max(busy);
                self.stats.max_latency_ticks = self.stats.max_latency_ticks.max(p.ticks - 1);
                if self.stats.replan_times.len() < self.stats.replan_times.capacity() {
                    self.stats.replan_times.push(p.t);
                }
            }
            ResweepProgress::Finished(_) => {
                self.pending = None;
                self.stats.failed_replans += 1;
            }
            // Superseded by an in-tick re-sweep (a runtime parameter change).
            ResweepProgress::Idle | ResweepProgress::Discarded => self.pending = None,
        }
    }

    /// True while a re-plan has been started and is not yet in effect.
    pub fn replan_in_progress(&self) -> bool {
        self.pending.is_some()
    }

    /// How re-plans run from now on (`online.replan_mode`). Switching to `Background` starts the
    /// worker thread (allocates: call it at setup, from an ordinary thread); leaving it stops and
    /// joins the worker. A re-plan in progress is dropped.
    pub fn set_replan_mode(&mut self, mode: ReplanMode) -> Result<(), OnlineError> {
        self.pending = None;
        self.planner.cancel_resweep();
        if mode == ReplanMode::Background {
            self.planner
                .start_background(crate::replan::background_wake(
                    self.cfg.online.background_poll_period,
                ))?;
        } else {
            self.planner.stop_background();
        }
        self.cfg.online.replan_mode = mode;
        Ok(())
    }
}

impl super::OnlineController {
    /// True while a re-plan has been started and is not yet in effect (time-sliced or background).
    pub fn replan_in_progress(&self) -> bool {
        match self {
            Self::Planar(c) => c.replan_in_progress(),
            Self::Spatial(c) => c.replan_in_progress(),
        }
    }

    /// How re-plans run from now on (see [`OnlineCore::set_replan_mode`]).
    pub fn set_replan_mode(&mut self, mode: ReplanMode) -> Result<(), OnlineError> {
        match self {
            Self::Planar(c) => c.set_replan_mode(mode),
            Self::Spatial(c) => c.set_replan_mode(mode),
        }
    }
}
