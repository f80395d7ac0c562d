//! Re-sweeps that never block a tick: time-sliced (the spare plan solved by a resumable
//! [`SolveJob`], a bounded slice per call of [`OnlinePlanner::advance_resweep`]) or on a background
//! worker thread ([`OnlinePlanner::start_background`]). Either way the new plan solves the problem
//! from the state and time given at the start, covers `[t_start, tf]`, and replaces the current plan
//! in the call of [`OnlinePlanner::advance_resweep`] that finds it finished and converged (with the
//! input blend of [`OnlinePlanner::tick`]); the feedback law of the new plan then acts on the
//! state measured at that later time.

use std::sync::Arc;

use hrc_model::{Boundary, LtvSystem};
use nalgebra::SVector;

use super::background::{Background, BackgroundWake};
use super::{start_at, target, target_to, OnlinePlanner};
use crate::plan::PlanStatus;
use crate::sliced::SolveJob;
use crate::PlanError;

/// What one [`OnlinePlanner::advance_resweep`] found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResweepProgress {
    /// No re-sweep in progress.
    Idle,
    /// A re-sweep is in progress.
    Running,
    /// The re-sweep finished in this call with this status; when it converged, its plan is now the
    /// current one (else the current plan stayed).
    Finished(PlanStatus),
    /// A background re-sweep finished but an in-tick re-sweep ([`OnlinePlanner::resweep`]) made a
    /// newer plan meanwhile: its result was dropped.
    Discarded,
}

impl<const N: usize, const M: usize> OnlinePlanner<N, M> {
    /// Starts a re-sweep to the goal `xf` from `(t_now, x_now)` like [`OnlinePlanner::resweep_to`],
    /// without solving it yet: [`OnlinePlanner::advance_resweep`] does the work. Time-sliced (the
    /// default) it replaces a time-sliced re-sweep in progress; on a background worker it returns
    /// `Ok(false)` and starts nothing while one is in progress. Allocates nothing. Bad boundary
    /// values are an error (nothing started).
    pub fn begin_resweep_to(
        &mut self,
        t_now: f64,
        x_now: &SVector<f64, N>,
        xf: &SVector<f64, N>,
    ) -> Result<bool, PlanError> {
        let system = self.system.clone();
        if let Some(bg) = self.bg.as_mut() {
            let Some(p) = bg.idle_plan() else {
                return Ok(false);
            };
            target_to(p, &self.plan, xf, system);
            start_at(p, t_now, x_now)?;
            bg.submit();
            return Ok(true);
        }
        self.job = None;
        target_to(&mut self.spare, &self.plan, xf, system);
        start_at(&mut self.spare, t_now, x_now)?;
        self.job = Some(SolveJob::begin(
            &mut self.spare,
            &self.settings,
            Some(self.capacity),
        ));
        Ok(true)
    }

    /// [`OnlinePlanner::begin_resweep_to`] for a new boundary and/or system, like
    /// [`OnlinePlanner::resweep`].
    pub fn begin_resweep(
        &mut self,
        t_now: f64,
        x_now: &SVector<f64, N>,
        boundary: &Boundary,
        system: Option<Arc<dyn LtvSystem<N, M>>>,
    ) -> Result<bool, PlanError> {
        boundary.validate(N)?;
        let system = system.unwrap_or_else(|| self.system.clone());
        if let Some(bg) = self.bg.as_mut() {
            let Some(p) = bg.idle_plan() else {
                return Ok(false);
            };
            target(p, boundary, system);
            start_at(p, t_now, x_now)?;
            bg.submit();
            return Ok(true);
        }
        self.job = None;
        target(&mut self.spare, boundary, system);
        start_at(&mut self.spare, t_now, x_now)?;
        self.job = Some(SolveJob::begin(
            &mut self.spare,
            &self.settings,
            Some(self.capacity),
        ));
        Ok(true)
    }

    /// Advances the re-sweep in progress: time-sliced, by at most the work of `max_trials` trial
    /// steps of the Riccati sweep (6 evaluations of its right-hand side each; a trial step of the
    /// costate integration counts as 1/5 of one, its measured relative cost; the constant work
    /// between the phases comes on top); on a background worker, only a look whether it finished
    /// (`max_trials` unused). A finished, converged plan replaces the current one here. Allocates
    /// nothing, never waits.
    pub fn advance_resweep(&mut self, max_trials: usize) -> ResweepProgress {
        if let Some(bg) = self.bg.as_mut() {
            let Some((mut p, stale)) = bg.poll() else {
                return if bg.busy() {
                    ResweepProgress::Running
                } else {
                    ResweepProgress::Idle
                };
            };
            let status = p.status();
            if stale {
                bg.give_back(p);
                return ResweepProgress::Discarded;
            }
            if status.is_ok() {
                std::mem::swap(&mut self.plan, &mut *p);
                bg.give_back(p);
                self.installed();
            } else {
                bg.give_back(p);
            }
            return ResweepProgress::Finished(status);
        }
        let Some(job) = self.job.as_mut() else {
            return ResweepProgress::Idle;
        };
        match job.advance(
            &mut self.spare,
            &self.settings,
            Some(self.capacity),
            max_trials,
        ) {
            None => ResweepProgress::Running,
            Some(status) => {
                self.job = None;
                if status.is_ok() {
                    std::mem::swap(&mut self.plan, &mut self.spare);
                    self.installed();
                }
                ResweepProgress::Finished(status)
            }
        }
    }

    /// True while a re-sweep started by [`OnlinePlanner::begin_resweep_to`] (or `begin_resweep`) has
    /// not been taken by [`OnlinePlanner::advance_resweep`].
    pub fn resweep_in_progress(&self) -> bool {
        match &self.bg {
            Some(bg) => bg.busy(),
            None => self.job.is_some(),
        }
    }

    /// The work the time-sliced re-sweep in progress has done, in Riccati trial steps (rounded up; 0
    /// when none).
    pub fn resweep_trials(&self) -> usize {
        self.job.as_ref().map_or(0, |j| j.trials())
    }

    /// Drops a time-sliced re-sweep in progress (the current plan stays); a background one's result
    /// will be discarded.
    pub fn cancel_resweep(&mut self) {
        self.job = None;
        if let Some(bg) = self.bg.as_mut() {
            bg.mark_stale();
        }
    }

    /// Moves the re-sweeps started by `begin_resweep*` onto a worker thread owned by the planner
    /// (stopped and joined when the planner is dropped), with its own plan of the same capacity
    /// (allocates it and spawns the thread: call it at setup, outside the real-time loop; on Linux
    /// the thread inherits the calling thread's scheduling policy, so call it from an ordinary
    /// thread). The worker learns of each request as `wake` says. Drops a time-sliced re-sweep in
    /// progress. Idempotent while the worker's `wake` is the same; another `wake` restarts it.
    pub fn start_background(&mut self, wake: BackgroundWake) -> Result<(), PlanError> {
        if self.bg.as_ref().is_some_and(|b| b.wake() != wake) {
            self.bg = None;
        }
        if self.bg.is_none() {
            self.job = None;
            let mut plan = self.spare.clone();
            plan.reserve_steps(self.capacity);
            self.bg = Some(Background::spawn(plan, self.settings, self.capacity, wake)?);
        }
        Ok(())
    }

    /// Back to time-sliced re-sweeps: stops the background worker, if any, after the re-sweep it is
    /// running, and joins it (waits: call it outside the real-time loop).
    pub fn stop_background(&mut self) {
        self.bg = None;
    }

    /// True when re-sweeps run on the background worker.
    pub fn is_background(&self) -> bool {
        self.bg.is_some()
    }
}
