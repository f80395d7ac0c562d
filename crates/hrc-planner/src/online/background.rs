//! The background re-sweep: a worker thread owned by the planner solves into its own plan, and two
//! preallocated single-slot queues (`crossbeam_queue::ArrayQueue`, lock-free) hand the plan back and
//! forth, so the tick side never waits, never locks and never allocates: it pushes a boxed plan
//! (its boundary set) and, with [`BackgroundWake::Notify`], wakes the worker (`Thread::unpark`:
//! an atomic and, when the worker sleeps, one futex wake, a system call), or with
//! [`BackgroundWake::Poll`] leaves it to the worker to look (no system call on the tick side),
//! and later pops the finished plan when it is there. Ownership moves with the box: at any time
//! each of the two plans is either the planner's current one, the one idle on the tick side, or
//! the one in a queue or on the worker, never two places at once.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::{JoinHandle, Thread};
use std::time::{Duration, Instant};

use crossbeam_queue::ArrayQueue;

use crate::plan::Plan;
use crate::solve::solve_in_place;
use crate::{PlanError, RiccatiSettings};

/// How the background worker learns that the tick side handed it a re-sweep
/// ([`crate::OnlinePlanner::start_background`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BackgroundWake {
    /// The deciding tick wakes the worker: one futex wake (a system call: 5.7–9.4 µs at the median
    /// on this project's KVM machine, and once 2.9 ms; `examples/wake_cost.rs`), and the re-sweep
    /// starts at once.
    Notify,
    /// The worker looks for a request every period and the tick makes no system call; the re-sweep
    /// starts up to one period after the decision, and an idle worker wakes once a period.
    Poll(Duration),
}

/// A boxed plan (moved through the queues by pointer).
type Boxed<const N: usize, const M: usize> = Box<Plan<N, M>>;

/// The tick side of the background worker.
pub(super) struct Background<const N: usize, const M: usize> {
    /// The plan the tick side holds between re-sweeps (`None` while one is on the worker).
    idle: Option<Boxed<N, M>>,
    requests: Arc<ArrayQueue<Boxed<N, M>>>,
    results: Arc<ArrayQueue<Boxed<N, M>>>,
    shutdown: Arc<AtomicBool>,
    worker: Option<JoinHandle<()>>,
    thread: Thread,
    /// How the worker learns of a request (with `Notify`, `submit` wakes it).
    wake: BackgroundWake,
    /// A result will be dropped: an in-tick re-sweep made a newer plan meanwhile.
    stale: bool,
}

impl<const N: usize, const M: usize> Background<N, M> {
    /// Starts the worker with its own plan `plan` (its buffers reserved for `capacity` steps),
    /// woken as `wake` says.
    pub(super) fn spawn(
        plan: Plan<N, M>,
        settings: RiccatiSettings,
        capacity: usize,
        wake: BackgroundWake,
    ) -> Result<Self, PlanError> {
        let requests = Arc::new(ArrayQueue::<Boxed<N, M>>::new(1));
        let results = Arc::new(ArrayQueue::<Boxed<N, M>>::new(1));
        let shutdown = Arc::new(AtomicBool::new(false));
        let (rq, rs, sd) = (requests.clone(), results.clone(), shutdown.clone());
        const STACK: usize = 1 << 21;
        let worker = std::thread::Builder::new()
            .name("hrc-resweep".into())
            .stack_size(STACK)
            .spawn(move || worker_loop(&rq, &rs, &sd, &settings, capacity, wake))
            .map_err(|_| PlanError::OutOfMemory {
                what: "the background re-sweep thread".into(),
                bytes: STACK as u64,
            })?;
        let thread = worker.thread().clone();
        Ok(Self {
            idle: Some(Box::new(plan)),
            requests,
            results,
            shutdown,
            worker: Some(worker),
            thread,
            wake,
            stale: false,
        })
    }

    /// How the worker learns of a request.
    pub(super) fn wake(&self) -> BackgroundWake {
        self.wake
    }

    /// True while a re-sweep is on the worker (or its result not yet taken).
    pub(super) fn busy(&self) -> bool {
        self.idle.is_none()
    }

    /// The idle plan, to set its boundary before [`Background::submit`]; `None` while busy.
    pub(super) fn idle_plan(&mut self) -> Option<&mut Plan<N, M>> {
        self.idle.as_deref_mut()
    }

    /// Hands the idle plan to the worker and, with [`BackgroundWake::Notify`], wakes it.
    /// Allocates nothing, never waits.
    pub(super) fn submit(&mut self) {
        if let Some(p) = self.idle.take() {
            self.stale = false;
            if let Err(p) = self.requests.push(p) {
                // Unreachable (one plan in flight at a time); keep it rather than lose it.
                self.idle = Some(p);
                return;
            }
            if self.wake == BackgroundWake::Notify {
                self.thread.unpark();
            }
        }
    }

    /// The finished plan, when the worker is done, with whether it is stale (see
    /// [`Background::mark_stale`]); give it back with [`Background::give_back`]. Never waits.
    pub(super) fn poll(&mut self) -> Option<(Boxed<N, M>, bool)> {
        let p = self.results.pop()?;
        Some((p, std::mem::take(&mut self.stale)))
    }

    /// The plan the tick side keeps for the next re-sweep (the finished one, or the one it replaced).
    pub(super) fn give_back(&mut self, p: Boxed<N, M>) {
        self.idle = Some(p);
    }

    /// The result of the re-sweep in flight (if any) is to be dropped when it arrives.
    pub(super) fn mark_stale(&mut self) {
        if self.busy() {
            self.stale = true;
        }
    }
}

impl<const N: usize, const M: usize> Drop for Background<N, M> {
    /// Stops the worker (after the re-sweep it is running, if any) and joins it.
    fn drop(&mut self) {
        self.shutdown.store(true, Ordering::Release);
        self.thread.unpark();
        if let Some(w) = self.worker.take() {
            let _ = w.join();
        }
    }
}

/// The worker: solve each request into its reserved buffers, hand it back, sleep when idle (until
/// woken, or for one poll period).
fn worker_loop<const N: usize, const M: usize>(
    requests: &ArrayQueue<Boxed<N, M>>,
    results: &ArrayQueue<Boxed<N, M>>,
    shutdown: &AtomicBool,
    settings: &RiccatiSettings,
    capacity: usize,
    wake: BackgroundWake,
) {
    loop {
        if let Some(mut p) = requests.pop() {
            solve_in_place(&mut p, settings, Some(capacity), Instant::now());
            // One plan in flight: the result slot is free.
            let _ = results.push(p);
            continue;
        }
        if shutdown.load(Ordering::Acquire) {
            return;
        }
        // A wake-up between the pop and here leaves the token set: park returns at once (`Drop`
        // always unparks, so a polling worker stops at once too).
        match wake {
            BackgroundWake::Notify => std::thread::park(),
            BackgroundWake::Poll(period) => std::thread::park_timeout(period),
        }
    }
}
