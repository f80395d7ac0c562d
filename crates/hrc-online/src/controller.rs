//! The controller side of the online loop, with no plant: measured state and force in, torque out
//! (project issue #15). [`OnlineCore::tick`] runs observe → re-plan (rarely) → feedback tick →
//! joint reference (planar IK, or the redundancy resolution of a redundant arm) → joint controller →
//! torque-rate limiter, for a task dimension `NE` (2 planar, 3 spatial; `NX = 3 NE`).
//! [`OnlineController`] dispatches over the two; [`crate::OnlineSim`] closes the loop on the
//! plant and human; `hrc-ffi` calls the same code from C.
#![allow(non_snake_case)]

use std::sync::Arc;
use std::time::Instant;

use hrc_control::{build_controller, Controller, JointReference};
use hrc_model::{Boundary, LtvSystem};
use hrc_planner::{Cursor, LtvProblem, OnlinePlanner, Plan, PlanStatus, TickMode};
use nalgebra::{DVector, SMatrix, SVector};

use crate::config::OnlineConfig;
use crate::error::{bad, OnlineError};
use crate::joint_ref::{Joints, Kinematics, MAX_DOF};
use crate::sim::Mode;
use crate::system::{FixedSystem, TaskSystem};
use crate::tick::{check, ControlTick, ReplanStats, StepError, TickFlags};
use crate::tuning::{Param, ParamChange, Ramp, TunedSystem};

type V<const NE: usize> = SVector<f64, NE>;
type M<const NE: usize> = SMatrix<f64, NE, NE>;

/// The inverse of a small square matrix: the closed form for 2×2 (`None` for `|det| ≤ 1e-300`),
/// nalgebra's otherwise.
#[inline]
pub(crate) fn inv_small<const N: usize>(m: &SMatrix<f64, N, N>) -> Option<SMatrix<f64, N, N>> {
    if N == 2 {
        let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
        if det.abs() <= 1e-300 || !det.is_finite() {
            return None;
        }
        let mut r = SMatrix::<f64, N, N>::zeros();
        r[(0, 0)] = m[(1, 1)] / det;
        r[(0, 1)] = -m[(0, 1)] / det;
        r[(1, 0)] = -m[(1, 0)] / det;
        r[(1, 1)] = m[(0, 0)] / det;
        return Some(r);
    }
    m.try_inverse()
}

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
pub(crate) struct Endpoints<const NE: usize> {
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
    pub(crate) fn of(b: &Boundary) -> Self {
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
/// system `S`. Create once, then call [`OnlineCore::tick`] every `dt = sim.dt`. For the planar arm
/// a tick allocates nothing and takes no lock, the ticks where the observer triggers a re-sweep
/// included (the planner re-sweeps into buffers reserved at creation, `online.resweep_capacity`);
/// the redundancy resolution of a redundant arm allocates its small work buffers.
pub struct OnlineCore<const NX: usize, const NE: usize, S: TaskSystem<NX, NE>> {
    cfg: OnlineConfig,
    mode: Mode,
    kin: Kinematics,
    controller: Box<dyn Controller + Send>,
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
        cfg: &OnlineConfig,
        mode: Mode,
        make: impl FnOnce(&OnlineConfig) -> Result<S, OnlineError>,
    ) -> Result<Self, OnlineError> {
        cfg.validate()?;
        let cfg = cfg.clone();
        if cfg.model.task_dim() != NE {
            return Err(OnlineError::Unsupported(format!(
                "task dimension {} in a controller for n_e = {NE}",
                cfg.model.task_dim()
            )));
        }
        let model = cfg.robot.build()?;
        let kin = Kinematics::new(&model, NE, &cfg.sim)?;
        let dt = cfg.sim.dt;
        let mut controller = build_controller(&cfg.controller, &model, dt)?;
        controller.set_period(dt)?;
        controller.reset();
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
        let offline = planner.plan().clone();
        let observer = Observer {
            x_filt: x0,
            a_filt: if cfg.online.filter_hz > 0.0 {
                1.0 - (-std::f64::consts::TAU * cfg.online.filter_hz * dt).exp()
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
    pub fn config(&self) -> &OnlineConfig {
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

    /// Start and end of the plan `(t0, tf)`, s.
    pub fn horizon(&self) -> [f64; 2] {
        [self.t0, self.tf]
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

    /// The torque-rate limit `ρ` in effect at `t`, N·m/s.
    fn rate_limit(&self, t: f64) -> f64 {
        self.rate_ramp
            .map_or(self.cfg.online.torque_rate_limit, |r| r.at(t)[0])
    }

    /// Changes parameter `name` ([`Param::ALL`]) to `values` from the current time on, blended over
    /// `ramp_s` seconds (module `tuning`). Model parameters take 1 value (all axes) or `n_e` (planar
    /// only); the rate limit 1; the goal `n_e`. Allocation-free on success.
    pub fn set_param(
        &mut self,
        name: &str,
        values: &[f64],
        ramp_s: f64,
    ) -> Result<ParamChange, OnlineError> {
        let p = Param::from_name(name)?;
        if !(ramp_s.is_finite() && ramp_s >= 0.0) {
            return Err(bad("ramp_s", "a finite duration >= 0 s", ramp_s));
        }
        let lens: &[usize] = match p {
            Param::TorqueRateLimit => &[1],
            Param::Goal => &[NE],
            _ => &[1, 2],
        };
        if !lens.contains(&values.len()) {
            return Err(OnlineError::DimensionMismatch {
                what: p.name().into(),
                expected: lens[lens.len() - 1],
                found: values.len(),
            });
        }
        for v in values {
            p.check_value(*v)?;
        }
        let v = [values[0], values[values.len() - 1]];
        let t = self.t_now;
        match p {
            Param::TorqueRateLimit => {
                self.rate_ramp = Some(Ramp {
                    from: [self.rate_limit(t)].into(),
                    to: [v[0]].into(),
                    t_start: t,
                    duration: ramp_s,
                })
            }
            Param::Goal => {
                let to = V::<NE>::from_column_slice(values);
                self.goal_ramp = Some(Ramp {
                    from: self.goal,
                    to,
                    t_start: t,
                    duration: ramp_s,
                });
                self.original_goal = to;
            }
            _ => {
                if !self.system.tune(p, &v, t, ramp_s) {
                    return Err(OnlineError::Unsupported(format!(
                        "runtime change of {} for n_e = {NE} (planar arm only)",
                        p.name()
                    )));
                }
            }
        }
        Ok(if ramp_s > 0.0 {
            ParamChange::Ramped
        } else {
            ParamChange::Step
        })
    }

    /// One control tick at time `t` (s, scenario time from `task.t0`, advancing by `dt`): measured
    /// joint positions `q` (rad) and velocities `qd` (rad/s), measured (filtered) human force
    /// `f_m` (N, world axes) in; the rate-limited torque (N·m) in [`ControlTick::tau`].
    pub fn tick(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        f_m: &V<NE>,
    ) -> Result<ControlTick<NE>, StepError> {
        let dt = self.dt;
        let n = self.kin.dof();
        self.t_now = t;
        if let Some(r) = self.goal_ramp {
            self.goal = r.at(t);
            if t >= r.t_start + r.duration {
                self.goal_ramp = None;
            }
        }
        let Some((x_m, v_m)) = self.kin.pose::<NE>(q, qd) else {
            return Err(StepError::NonFiniteTorque);
        };
        if self.mode == Mode::Online && self.cfg.online.adapt {
            self.adapt(t, &x_m, &v_m, f_m);
        }
        // Task reference now (x_ref, v_ref, a_ref) and at t + dt.
        let hold = t >= self.tf;
        let z = V::<NE>::zeros();
        let (a_ref, next_x, next_v, next_a, u, feedback) = if hold {
            (z, self.x_ref, z, z, z, false)
        } else {
            match self.mode {
                Mode::Online => {
                    let mut X = SVector::<f64, NX>::zeros();
                    X.fixed_rows_mut::<NE>(0)
                        .copy_from(&(self.x_ref - self.goal));
                    X.fixed_rows_mut::<NE>(NE).copy_from(&self.v_ref);
                    X.fixed_rows_mut::<NE>(2 * NE).copy_from(f_m);
                    let tick = self.planner.tick(t, &X, dt);
                    let c = self.system.coefficients(t, t);
                    let xdot = c.A * X + c.B * tick.u;
                    let nx = tick.next;
                    let a: V<NE> = xdot.fixed_rows::<NE>(NE).into_owned();
                    (
                        a,
                        nx.fixed_rows::<NE>(0) + self.goal,
                        nx.fixed_rows::<NE>(NE).into_owned(),
                        a,
                        tick.u,
                        tick.mode == TickMode::Feedback,
                    )
                }
                Mode::Offline => {
                    let (p, d) = self.offline.eval_with_rate(t, &mut self.cursor);
                    self.x_ref = p.x.fixed_rows::<NE>(0) + self.goal;
                    self.v_ref = p.x.fixed_rows::<NE>(NE).into_owned();
                    let mut c2 = self.cursor;
                    let (pn, dn) = self.offline.eval_with_rate(t + dt, &mut c2);
                    (
                        d.fixed_rows::<NE>(NE).into_owned(),
                        pn.x.fixed_rows::<NE>(0) + self.goal,
                        pn.x.fixed_rows::<NE>(NE).into_owned(),
                        dn.fixed_rows::<NE>(NE).into_owned(),
                        p.u,
                        false,
                    )
                }
            }
        };
        let (x_ref, v_ref) = (self.x_ref, self.v_ref);
        let Some(r) =
            self.kin
                .reference::<NE>(t, dt, [&x_ref, &v_ref, &a_ref], [&next_x, &next_v, &next_a])
        else {
            let mut x = [0.0; 3];
            x[..NE].copy_from_slice(x_ref.as_slice());
            return Err(StepError::Unreachable { x_ref: x });
        };
        let mut tau_raw = [0.0; MAX_DOF];
        {
            let jr = JointReference {
                q_d: &r.q[..n],
                qd_d: &r.qd[..n],
                qdd_d: &r.qdd[..n],
            };
            self.controller
                .output(t, q, qd, &jr, &mut tau_raw[..n])
                .map_err(|_| StepError::Length {
                    what: "controller dof",
                    expected: n,
                    found: self.controller.dof(),
                })?;
        }
        if !tau_raw[..n].iter().all(|v| v.is_finite()) {
            return Err(StepError::NonFiniteTorque);
        }
        let lim = self.limit(t, &tau_raw, n);
        self.controller.advance(dt);
        self.x_ref = next_x;
        self.v_ref = next_v;
        Ok(ControlTick {
            x: x_m,
            xd: v_m,
            x_ref,
            v_ref,
            next_x,
            next_v,
            q_d: r.q,
            tau_raw,
            tau: self.tau,
            u,
            goal: self.goal,
            goal_estimate: self.observer.g_hat,
            raw_step: lim.raw_step,
            step: lim.step,
            feedback,
            hold,
            limited: lim.limited,
        })
    }

    /// The torque-rate limiter `τ = τ_prev + clamp(τ_raw − τ_prev, ±ρ dt)` (first tick: `τ_raw`).
    fn limit(&mut self, t: f64, tau_raw: &Joints, n: usize) -> Limited {
        let (mut limited, mut raw_step, mut step) = (false, 0.0f64, 0.0f64);
        if self.tau_started {
            let step_max = self.rate_limit(t) * self.dt;
            for i in 0..n {
                raw_step = raw_step.max((tau_raw[i] - self.tau[i]).abs());
            }
            let clamp = step_max > 0.0 && raw_step > step_max;
            limited = clamp;
            for i in 0..n {
                let new = if clamp {
                    self.tau[i] + (tau_raw[i] - self.tau[i]).clamp(-step_max, step_max)
                } else {
                    tau_raw[i]
                };
                step = step.max((new - self.tau[i]).abs());
                self.tau[i] = new;
            }
        } else {
            self.tau_started = true;
            self.tau[..n].copy_from_slice(&tau_raw[..n]);
        }
        Limited {
            limited,
            raw_step,
            step,
        }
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
fn max_replans(cfg: &OnlineConfig) -> usize {
    let s = &cfg.online;
    let gap = s.min_replan_interval.max(s.confidence_time).max(cfg.sim.dt);
    let n = ((cfg.boundary.tf - cfg.boundary.t0) / gap).ceil() + 2.0;
    n.clamp(2.0, 1e6) as usize
}

struct Limited {
    limited: bool,
    raw_step: f64,
    step: f64,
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

/// The planar system of a configuration, with runtime overrides.
pub(crate) fn planar_system(cfg: &OnlineConfig) -> Result<TunedSystem, OnlineError> {
    Ok(TunedSystem::new(Arc::new(cfg.model.system::<6, 2>()?)))
}

/// The spatial system of a configuration.
pub(crate) fn spatial_system(cfg: &OnlineConfig) -> Result<FixedSystem<9, 3>, OnlineError> {
    Ok(FixedSystem(Arc::new(cfg.model.system::<9, 3>()?)))
}

/// The controller side of the online loop for any supported robot: the planar 2-link arm
/// (`n_e = 2`) or a redundant arm on a 3-D position task (`n_e = 3`). Create once, then call
/// [`OnlineController::step`] every `dt = sim.dt`.
pub enum OnlineController {
    /// `n_e = 2`.
    Planar(Box<PlanarController>),
    /// `n_e = 3`.
    Spatial(Box<SpatialController>),
}

macro_rules! each {
    ($s:expr, $c:ident => $e:expr) => {
        match $s {
            OnlineController::Planar($c) => $e,
            OnlineController::Spatial($c) => $e,
        }
    };
}

impl OnlineController {
    /// Builds the controller for the configuration's task dimension (see [`OnlineCore::with_system`]).
    pub fn new(cfg: &OnlineConfig, mode: Mode) -> Result<Self, OnlineError> {
        cfg.validate()?;
        Ok(match cfg.model.task_dim() {
            2 => Self::Planar(Box::new(OnlineCore::with_system(cfg, mode, planar_system)?)),
            3 => Self::Spatial(Box::new(OnlineCore::with_system(
                cfg,
                mode,
                spatial_system,
            )?)),
            n => {
                return Err(OnlineError::Unsupported(format!(
                    "task dimension n_e = {n}: the online stage supports 2 and 3"
                )))
            }
        })
    }

    /// Back to the state right after [`OnlineController::new`]. Plans anew (allocates; call it
    /// outside the real-time loop).
    pub fn reset(&mut self) -> Result<(), OnlineError> {
        let mode = each!(self, c => c.mode);
        *self = Self::new(self.config(), mode)?;
        Ok(())
    }

    /// The configuration it was built from.
    pub fn config(&self) -> &OnlineConfig {
        each!(self, c => &c.cfg)
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        each!(self, c => c.dof())
    }

    /// Task dimension `n_e`: the length of the measured force.
    pub fn task_dim(&self) -> usize {
        match self {
            Self::Planar(_) => 2,
            Self::Spatial(_) => 3,
        }
    }

    /// The control period `dt = sim.dt`, s.
    pub fn dt(&self) -> f64 {
        each!(self, c => c.dt)
    }

    /// Start and end of the plan `(t0, tf)`, s.
    pub fn horizon(&self) -> [f64; 2] {
        each!(self, c => c.horizon())
    }

    /// Status of the initial (or latest) plan.
    pub fn plan_status(&self) -> PlanStatus {
        each!(self, c => c.plan_status())
    }

    /// Re-sweep bookkeeping.
    pub fn replan_stats(&self) -> &ReplanStats {
        each!(self, c => c.replan_stats())
    }

    /// The planner's goal `g` (m, world; the first `n_e` entries, the rest 0).
    pub fn goal(&self) -> [f64; 3] {
        let mut g = [0.0; 3];
        each!(self, c => g[..c.goal().len()].copy_from_slice(c.goal().as_slice()));
        g
    }

    /// The observer's target estimate `ĝ` (m; as [`OnlineController::goal`]).
    pub fn goal_estimate(&self) -> [f64; 3] {
        let mut g = [0.0; 3];
        each!(self, c => g[..c.goal_estimate().len()].copy_from_slice(c.goal_estimate().as_slice()));
        g
    }

    /// See [`OnlineCore::set_param`].
    pub fn set_param(
        &mut self,
        name: &str,
        values: &[f64],
        ramp_s: f64,
    ) -> Result<ParamChange, OnlineError> {
        each!(self, c => c.set_param(name, values, ramp_s))
    }

    /// One control tick at time `t` (s): measured joint positions `q` (rad, length n) and velocities
    /// `qd` (rad/s), measured (filtered) human force `f_measured` (N, `n_e` values, world axes) in;
    /// the rate-limited torque (N·m, length n) written to `tau_out`. Bad input is rejected before
    /// any state changes.
    pub fn step(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        f_measured: &[f64],
        tau_out: &mut [f64],
    ) -> Result<TickFlags, StepError> {
        let (n, ne) = (self.dof(), self.task_dim());
        for (what, s, len) in [("q", q, n), ("qd", qd, n), ("f_measured", f_measured, ne)] {
            check(what, s, len)?;
        }
        if tau_out.len() != n {
            return Err(StepError::Length {
                what: "tau_out",
                expected: n,
                found: tau_out.len(),
            });
        }
        if !t.is_finite() {
            return Err(StepError::NonFinite {
                what: "t",
                index: 0,
            });
        }
        let flags = each!(self, c => {
            let tick = c.tick(t, q, qd, &V::from_column_slice(f_measured))?;
            tau_out.copy_from_slice(&tick.tau[..n]);
            tick.flags()
        });
        Ok(flags)
    }
}
