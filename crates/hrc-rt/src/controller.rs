//! The controller side of the online loop, with no plant: measured state and force in, torque out
//! (project issue #15). [`OnlineCore::tick`] runs observe → re-plan (rarely) → feedback tick →
//! joint reference (planar IK, or the redundancy resolution of a redundant arm) → joint controller →
//! torque-rate limiter, for a task dimension `NE` (2 planar, 3 spatial; `NX = 3 NE`); or, with
//! `online.inner_loop = "task_impedance"`, observe → re-anchor → re-plan → feedback tick →
//! task-space impedance law → limiter. [`OnlineController`] dispatches over the two; [`crate::OnlineSim`]
//! closes the loop on the plant and human; `hrc-ffi` calls the same code from C.
//!
//! Files: this one (state, construction, observer and re-sweep), `controller/step.rs` (the tick),
//! `controller/dispatch.rs` ([`OnlineController`], runtime parameter changes).
#![allow(non_snake_case)]

mod dispatch;
mod replan;
mod robot_gravity;
mod setup;
mod step;

pub use dispatch::OnlineController;

use std::sync::Arc;
use std::time::Instant;

use hrc_control::{build_controller, Controller, TaskGains, TaskImpedance};
use hrc_model::linalg::inv_small;
use hrc_model::{Boundary, Coefficients, LtvSystem};
use hrc_planner::{Cursor, Horizon, LtvProblem, OnlinePlanner, Plan, PlanStatus};
use nalgebra::{DVector, SMatrix, SVector};

use crate::config::ControllerConfig;
use crate::error::OnlineError;
use crate::joint_ref::{Joints, Kinematics, MAX_DOF};
use crate::mode::Mode;
use crate::settings::InnerLoop;
use crate::system::{FixedSystem, TaskSystem};
use crate::tick::ReplanStats;
use crate::tuning::{Ramp, TunedSystem};

type V<const NE: usize> = SVector<f64, NE>;
type M<const NE: usize> = SMatrix<f64, NE, NE>;

/// The intent observer (see the crate documentation, "Adaptation"): a Luenberger observer of the
/// human model with the target as a constant unknown,
///
/// ```text
/// f̂' = K_d⁻¹(k_h (ĝ − x) − K_p f̂) + L₁ (f_m − f̂),   ĝ' = L₂ (f_m − f̂),
/// L₁ = 2ω_o I − K_d⁻¹K_p,  L₂ = ω_o² (K_d⁻¹ k_h)⁻¹    (error poles: (s + ω_o)² per axis)
/// ```
#[derive(Debug, Clone, Copy)]
struct Observer<const NE: usize> {
    x_filt: V<NE>,
    a_filt: f64,
    f_hat: V<NE>,
    g_hat: V<NE>,
    timer: f64,
    last_replan: f64,
}

/// The scenario's start and goal (world coordinates) split into their blocks.
#[derive(Debug, Clone, Copy)]
pub struct Endpoints<const NE: usize> {
    /// Goal position, m.
    pub goal: V<NE>,
    /// Start position, m.
    pub x0: V<NE>,
    /// Start velocity, m/s.
    pub v0: V<NE>,
    /// Start force, N.
    pub f0: V<NE>,
    /// Goal velocity, m/s.
    pub vf: V<NE>,
    /// Goal force, N.
    pub fhf: V<NE>,
}

impl<const NE: usize> Endpoints<NE> {
    /// The blocks of `b` (its first `3 NE` entries of `x0` and `xf`).
    pub fn of(b: &Boundary) -> Self {
        let v =
            |d: &DVector<f64>, off: usize| V::<NE>::from_column_slice(&d.as_slice()[off..off + NE]);
        Self {
            goal: v(&b.xf, 0),
            x0: v(&b.x0, 0),
            v0: v(&b.x0, NE),
            f0: v(&b.x0, 2 * NE),
            vf: v(&b.xf, NE),
            fhf: v(&b.xf, 2 * NE),
        }
    }
}

/// The controller side of the online loop for task dimension `NE` (`NX = 3 NE`) on interaction
/// system `S`. Create once, then call [`OnlineCore::tick`] every `dt = sim.dt`. A tick allocates
/// nothing and takes no lock, the ticks where the observer triggers a re-sweep included (the
/// planner re-sweeps into buffers reserved at creation, `online.resweep_capacity`; a redundant
/// arm's reference stage steps `hrc_robot::RedundancyStep`, whose buffers are made once).
pub struct OnlineCore<const NX: usize, const NE: usize, S: TaskSystem<NX, NE>> {
    cfg: ControllerConfig,
    mode: Mode,
    kin: Kinematics,
    controller: Box<dyn Controller + Send>,
    task: Option<Box<TaskImpedance<NE>>>,
    reanchor: bool,
    dob: step::Dob<NE>,
    system: Arc<S>,
    planner: OnlinePlanner<NX, NE>,
    offline: Plan<NX, NE>,
    cursor: Cursor,
    dt: f64,
    t0: f64,
    tf: f64,
    x_ref: V<NE>,
    v_ref: V<NE>,
    goal: V<NE>,
    goal_ramp: Option<Ramp<NE, 1>>,
    original_goal: V<NE>,
    rate_ramp: Option<Ramp<1, 1>>,
    tau: Joints,
    tau_started: bool,
    observer: Observer<NE>,
    vf: V<NE>,
    fhf: V<NE>,
    t_now: f64,
    stats: ReplanStats,
    pending: Option<replan::Pending<NE>>,
    /// `[online.sensor]`: the measured force as the controller uses it (module `sensor`).
    pub(crate) sensor: crate::sensor::SensorChain,
    /// `[controller] robot_compensates_gravity`: `G(q)` to remove from the output (module
    /// `robot_gravity`).
    pub(crate) robot_gravity: Option<Box<robot_gravity::RobotGravity>>,
    /// Where [`LtvSystem::coefficients_ref`] writes the tick's coefficients when the system does
    /// not hold them.
    scratch: Box<Coefficients<NX, NE>>,
}

/// The planar controller (`n_e = 2`, runtime parameter changes).
pub type PlanarController = OnlineCore<6, 2, TunedSystem>;
/// The spatial controller (`n_e = 3`, e.g. the Panda or the UR5; no runtime model changes).
pub type SpatialController = OnlineCore<9, 3, FixedSystem<9, 3>>;

impl<const NX: usize, const NE: usize, S: TaskSystem<NX, NE>> OnlineCore<NX, NE, S> {
    /// Builds the controller's robot model, joint controller and initial plan (goal-centred) from a
    /// validated configuration and the interaction system made from it by `make`. A plan that did
    /// not converge is reported by [`OnlineCore::plan_status`].
    pub fn with_system(
        cfg: &ControllerConfig,
        mode: Mode,
        make: impl FnOnce(&ControllerConfig) -> Result<S, OnlineError>,
    ) -> Result<Self, OnlineError> {
        cfg.validate()?;
        let cfg = cfg.clone();
        if cfg.model.task_dim() != NE {
            return Err(OnlineError::Unsupported(format!(
                "task dimension {} in a controller for n_e = {NE}",
                cfg.model.task_dim()
            )));
        }
        let model = cfg.robot_model.clone();
        let kin = Kinematics::new(&model, NE, &cfg.sim)?;
        let dt = cfg.sim.dt;
        let mut controller = build_controller(&cfg.controller, &model, dt)?;
        controller.set_period(dt)?;
        controller.reset();
        let task = match cfg.online.inner_loop {
            InnerLoop::JointPid => None,
            InnerLoop::TaskImpedance => Some(Box::new(task_law::<NE>(&cfg, &model)?)),
        };
        let system = Arc::new(make(&cfg)?);
        let b = &cfg.boundary;
        let (t0, tf) = (b.t0, b.tf);
        let Endpoints {
            goal,
            x0,
            v0,
            f0,
            vf,
            fhf,
        } = Endpoints::<NE>::of(b);
        let boundary = goal_boundary(b, t0, &(x0 - goal), &v0, &f0, &vf, &fhf);
        let sys: Arc<dyn LtvSystem<NX, NE>> = system.clone();
        let mut planner = OnlinePlanner::with_capacity(
            &LtvProblem {
                system: sys,
                boundary,
            },
            &cfg.planner,
            cfg.online.resweep_capacity,
        )?;
        planner.max_condition = cfg.online.feedback_max_condition;
        planner.resweep_blend_s = cfg.online.replan_blend;
        if mode == Mode::Online
            && cfg.online.adapt
            && cfg.online.replan_mode == crate::ReplanMode::Background
        {
            planner.start_background(crate::replan::background_wake(
                cfg.online.background_poll_period,
            ))?;
        }
        let offline = planner.plan().clone();
        let cutoff = cfg.online.force_cutoff_hz();
        let sensor = crate::sensor::SensorChain::new(&cfg.online.sensor, &model, cutoff, dt)?;
        let robot_gravity = robot_gravity::RobotGravity::of(&cfg.controller, &model);
        let observer = Observer {
            x_filt: x0,
            a_filt: if cutoff > 0.0 {
                1.0 - (-std::f64::consts::TAU * cutoff * dt).exp()
            } else {
                1.0
            },
            f_hat: f0,
            g_hat: goal,
            timer: 0.0,
            last_replan: f64::NEG_INFINITY,
        };
        Ok(Self {
            mode,
            kin,
            controller,
            task,
            reanchor: cfg.online.reanchored(),
            dob: step::Dob::new(cfg.online.disturbance_hz, dt),
            system,
            planner,
            offline,
            cursor: Cursor::default(),
            dt,
            t0,
            tf,
            x_ref: x0,
            v_ref: v0,
            goal,
            goal_ramp: None,
            original_goal: goal,
            rate_ramp: None,
            tau: [0.0; MAX_DOF],
            tau_started: false,
            observer,
            vf,
            fhf,
            t_now: t0,
            stats: ReplanStats {
                replan_times: Vec::with_capacity(max_replans(&cfg)),
                ..ReplanStats::default()
            },
            pending: None,
            sensor,
            robot_gravity,
            scratch: Box::new(Coefficients {
                A: SMatrix::zeros(),
                B: SMatrix::zeros(),
                Q: SMatrix::zeros(),
                R: SMatrix::zeros(),
                S: SMatrix::zeros(),
            }),
            cfg,
        })
    }

    /// Online or offline replay.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The controller's kinematic model of the arm.
    pub fn kinematics(&self) -> &Kinematics {
        &self.kin
    }

    /// The configuration it was built from.
    pub fn config(&self) -> &ControllerConfig {
        &self.cfg
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.kin.dof()
    }

    /// The control period `dt = sim.dt`, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Start and end of the plan `[t0, tf]`, s.
    pub fn horizon(&self) -> Horizon {
        Horizon {
            t0: self.t0,
            tf: self.tf,
        }
    }

    /// Status of the initial (or latest) plan.
    pub fn plan_status(&self) -> PlanStatus {
        self.planner.status()
    }

    /// The planner's goal `g` (m, world).
    pub fn goal(&self) -> V<NE> {
        self.goal
    }

    /// The observer's target estimate `ĝ` (m).
    pub fn goal_estimate(&self) -> V<NE> {
        self.observer.g_hat
    }

    /// The scenario's original goal (m, world), or the last goal set at runtime.
    pub fn original_goal(&self) -> V<NE> {
        self.original_goal
    }

    /// Re-sweep bookkeeping.
    pub fn replan_stats(&self) -> &ReplanStats {
        &self.stats
    }

    /// The offline plan computed at creation (goal-centred).
    pub fn initial_plan(&self) -> &Plan<NX, NE> {
        &self.offline
    }

    /// The online planner (for benchmarks and diagnostics).
    pub fn planner_mut(&mut self) -> &mut OnlinePlanner<NX, NE> {
        &mut self.planner
    }

    /// The interaction system (with its runtime overrides, if any).
    pub fn system(&self) -> &Arc<S> {
        &self.system
    }

    /// Observer update and, when confident, a re-sweep to the estimated target.
    fn adapt(&mut self, t: f64, x_m: &V<NE>, v_m: &V<NE>, f_m: &V<NE>) {
        let h = self.system.gains(t);
        let Some(kdi) = inv_small(&h.kd) else { return };
        let af = kdi * h.kp;
        let bg = kdi * h.kh;
        let Some(bgi) = inv_small(&bg) else { return };
        let w = self.cfg.online.observer_bandwidth;
        let dt = self.dt;
        let o = &mut self.observer;
        // The position passes through the same filter as the force, so that the (linear) human model
        // relates the two filtered signals without the filter's lag.
        o.x_filt += (x_m - o.x_filt) * o.a_filt;
        let x_m = o.x_filt;
        let e = f_m - o.f_hat;
        let l1 = M::<NE>::identity() * (2.0 * w) - af;
        let l2 = bgi * (w * w);
        let fdot = bg * (o.g_hat - x_m) - af * o.f_hat + l1 * e;
        o.f_hat += fdot * dt;
        o.g_hat += l2 * e * dt;
        let s = &self.cfg.online;
        let d = (o.g_hat - self.goal).norm();
        // An unmodelled lag d (reaction delay) biases the estimate by about ẋ·d: the threshold grows
        // with the speed.
        let thr = s.replan_threshold + s.lag_allowance * v_m.norm();
        if d > thr {
            o.timer += dt;
        } else if d < 0.5 * thr {
            o.timer = 0.0;
        }
        let g_new = o.g_hat;
        if o.timer >= s.confidence_time
            && t - o.last_replan >= s.min_replan_interval
            && self.tf - t >= s.min_remaining_horizon
            && (g_new - self.original_goal).norm() <= s.max_goal_shift
            && self.pending.is_none()
            && g_new.iter().all(|v| v.is_finite())
            && self.kin.reachable(&g_new)
        {
            self.observer.timer = 0.0;
            self.observer.last_replan = t;
            self.replan(t, &g_new, f_m);
        }
    }

    /// A re-sweep from the current reference to the goal `g_new` (kept only if it converges), from
    /// `X = [x_ref − g_new; v_ref; f_m]` to `[0; v_f; f_hf]`, into the planner's reserved buffers:
    /// allocates nothing (the replan times were reserved at creation, [`max_replans`]).
    fn replan(&mut self, t: f64, g_new: &V<NE>, f_m: &V<NE>) {
        let started = Instant::now();
        let mut x0 = SVector::<f64, NX>::zeros();
        x0.fixed_rows_mut::<NE>(0).copy_from(&(self.x_ref - g_new));
        x0.fixed_rows_mut::<NE>(NE).copy_from(&self.v_ref);
        x0.fixed_rows_mut::<NE>(2 * NE).copy_from(f_m);
        let mut xf = SVector::<f64, NX>::zeros();
        xf.fixed_rows_mut::<NE>(NE).copy_from(&self.vf);
        xf.fixed_rows_mut::<NE>(2 * NE).copy_from(&self.fhf);
        if self.cfg.online.replan_mode != crate::ReplanMode::InTick {
            return self.begin_replan(t, g_new, &x0, &xf);
        }
        let r = self.planner.resweep_to(t, &x0, &xf);
        self.stats.max_replan_time_s = self
            .stats
            .max_replan_time_s
            .max(started.elapsed().as_secs_f64());
        match r {
            Ok(st) if st.is_ok() => {
                self.goal = *g_new;
                self.goal_ramp = None;
                self.stats.replans += 1;
                if self.stats.replan_times.len() < self.stats.replan_times.capacity() {
                    self.stats.replan_times.push(t);
                }
            }
            _ => self.stats.failed_replans += 1,
        }
    }
}

/// An upper bound on the re-sweeps of one run, for the capacity of [`ReplanStats::replan_times`]:
/// they happen in `[t0, tf]` at least `max(min_replan_interval, confidence_time, dt)` apart (times
/// beyond it are counted in `replans` but not listed).
fn max_replans(cfg: &ControllerConfig) -> usize {
    let s = &cfg.online;
    let gap = s.min_replan_interval.max(s.confidence_time).max(cfg.sim.dt);
    let n = ((cfg.boundary.tf - cfg.boundary.t0) / gap).ceil() + 2.0;
    n.clamp(2.0, 1e6) as usize
}

/// The goal-centred boundary of a (re-)plan from time `t`: `x0 = [x − g; ẋ; f]`, `xf = [0; v_f; f_f]`.
pub(crate) fn goal_boundary<const NE: usize>(
    b: &Boundary,
    t: f64,
    xs: &V<NE>,
    v: &V<NE>,
    f: &V<NE>,
    vf: &V<NE>,
    fhf: &V<NE>,
) -> Boundary {
    let cat = |a: &V<NE>, b: &V<NE>, c: &V<NE>| {
        DVector::from_iterator(3 * NE, a.iter().chain(b.iter()).chain(c.iter()).copied())
    };
    Boundary {
        t0: t,
        tf: b.tf,
        x0: cat(xs, v, f),
        xf: cat(&V::<NE>::zeros(), vf, fhf),
        free_terminal: b.free_terminal.clone(),
    }
}

/// The task-space law of `online.inner_loop = "task_impedance"` for the controller's `model`: gains
/// from `[online]` (1 value or `n_e` per diagonal), null-space rest posture `reference.q_rest` (else
/// `sim.q0`, else zeros), as the redundancy resolution uses.
fn task_law<const NE: usize>(
    cfg: &ControllerConfig,
    model: &hrc_robot::RobotModel,
) -> Result<TaskImpedance<NE>, OnlineError> {
    let s = &cfg.online;
    let d = |v: &[f64]| V::<NE>::from_fn(|i, _| v[i.min(v.len() - 1)]);
    let gains = TaskGains {
        kx: d(&s.task_kx),
        dx: d(&s.task_dx),
        kn: s.null_kn,
        dn: s.null_dn,
        singular_threshold: s.task_singular_threshold,
        max_damping: s.task_max_damping,
    };
    let n = model.dof();
    let rest = [&cfg.sim.reference.q_rest, &cfg.sim.q0]
        .into_iter()
        .find(|v| v.len() == n)
        .cloned()
        .unwrap_or_else(|| vec![0.0; n]);
    Ok(TaskImpedance::new(model, gains, &rest)?)
}

/// The planar system of a configuration, with runtime overrides.
pub fn planar_system(cfg: &ControllerConfig) -> Result<TunedSystem, OnlineError> {
    Ok(TunedSystem::new(Arc::new(cfg.model.system::<6, 2>()?)))
}

/// The spatial system of a configuration.
pub fn spatial_system(cfg: &ControllerConfig) -> Result<FixedSystem<9, 3>, OnlineError> {
    Ok(FixedSystem(Arc::new(cfg.model.system::<9, 3>()?)))
}
