//! The simulated online loop: the controller side ([`OnlineController`]: estimate intent → re-plan
//! (rarely) → feedback tick → IK → controller → torque-rate limiter) closed on the plant, the human
//! and the force sensor (RK4). See the crate documentation for the equations.
#![allow(non_snake_case)]

use std::sync::Arc;
use std::time::Instant;

use hrc_model::InteractionSystem;
use hrc_planner::{OnlinePlanner, Plan};
use hrc_robot::Planar2;
use hrc_sim::{perturbed_model, planar2_params_of};
use nalgebra::{Matrix2, Vector2};
use serde::Serialize;

use crate::config::OnlineConfig;
use crate::controller::{inv2, Endpoints, OnlineController};
use crate::error::OnlineError;
use crate::human::{ForceSensor, Rng};
use crate::settings::HumanDrive;
use crate::tick::ControlTick;

type V2 = Vector2<f64>;
type M2 = Matrix2<f64>;

/// Where the task reference comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Online: the backward-sweep feedback law on `X = [x_imp − g; ẋ_imp; f_meas]` every tick, with
    /// intent estimation and re-sweeps when `online.adapt`.
    Online,
    /// Offline replay: the plan computed at the start, sampled in time; the measured force is ignored.
    Offline,
}

/// The numerical outcome of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum OnlineStatus {
    /// The run reached its duration with a finite state.
    Completed,
    /// Stopped: non-finite state or torque, runaway velocity, or an unreachable reference.
    Diverged {
        /// Time of detection, s.
        t: f64,
        /// What was detected.
        reason: String,
    },
    /// The initial plan did not converge (no reference); the series is empty.
    PlanFailed {
        /// The planner's status, printed.
        status: String,
    },
}

impl OnlineStatus {
    /// True for [`OnlineStatus::Completed`].
    pub fn is_ok(&self) -> bool {
        matches!(self, OnlineStatus::Completed)
    }
    /// A short snake-case name: `completed`, `diverged`, `plan_failed`.
    pub fn name(&self) -> &'static str {
        match self {
            OnlineStatus::Completed => "ok",
            OnlineStatus::Diverged { .. } => "diverged",
            OnlineStatus::PlanFailed { .. } => "plan_failed",
        }
    }
}

impl std::fmt::Display for OnlineStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OnlineStatus::Completed => write!(f, "ok"),
            OnlineStatus::Diverged { t, reason } => write!(f, "diverged at t = {t} s: {reason}"),
            OnlineStatus::PlanFailed { status } => write!(f, "plan failed: {status}"),
        }
    }
}

/// One logged tick (values at the tick time `t`, before the plant step). Units: m, m/s, N, rad, N·m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OnlineSample {
    /// Time, s.
    pub t: f64,
    /// Measured end-effector position `x = FK(q)`, m.
    pub x: [f64; 2],
    /// Measured end-effector velocity `ẋ = J(q) q̇`, m/s.
    pub xd: [f64; 2],
    /// Task reference (impedance position) `x_imp`, m.
    pub x_ref: [f64; 2],
    /// True human force `f_h` (applied to the plant), N.
    pub f_true: [f64; 2],
    /// Measured (delayed, noisy, filtered) force, N.
    pub f_meas: [f64; 2],
    /// The human's intended target `x*(t)`, m (never seen by the robot).
    pub intent: [f64; 2],
    /// The planner's current goal `g`, m.
    pub goal: [f64; 2],
    /// The intent observer's estimate `ĝ`, m.
    pub goal_estimate: [f64; 2],
    /// Joint positions `q`, rad.
    pub q: [f64; 2],
    /// Joint reference `q_d`, rad.
    pub q_d: [f64; 2],
    /// Controller output before the rate limiter, N·m.
    pub tau_raw: [f64; 2],
    /// Applied (rate-limited) torque, N·m.
    pub tau: [f64; 2],
    /// Planner input `u`, m/s².
    pub u: [f64; 2],
    /// Active phase index.
    pub phase: usize,
    /// True when the planner used its feedback law (false: open loop near `tf`, or offline).
    pub feedback: bool,
    /// True when the torque-rate limiter changed the torque.
    pub limited: bool,
}

/// Summary of a run.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct OnlineMetrics {
    /// `‖x(T) − x*(T)‖`, distance of the end effector from the human's final target, m.
    pub final_distance: f64,
    /// `‖x(T) − g(T)‖`, distance from the planner's final goal, m.
    pub final_distance_to_goal: f64,
    /// `‖x(T) − xf‖`, distance from the scenario's original goal, m.
    pub final_distance_to_original_goal: f64,
    /// `max_t ‖f_h(t)‖` of the true force, N.
    pub max_force: f64,
    /// `‖f_h(T)‖`, N.
    pub final_force: f64,
    /// Energy exchanged `∫ f_hᵀ ẋ dt` (work done by the human on the robot), J; integrated with the
    /// plant (RK4).
    pub energy: f64,
    /// `∫ |f_hᵀ ẋ| dt`, J.
    pub energy_abs: f64,
    /// Number of re-sweeps.
    pub replans: usize,
    /// Times of the re-sweeps, s.
    pub replan_times: Vec<f64>,
    /// Largest wall time of one re-sweep, s.
    pub max_replan_time_s: f64,
    /// Re-sweeps whose plan did not converge (the old plan was kept).
    pub failed_replans: usize,
    /// Ticks at which the torque-rate limiter was active.
    pub limiter_ticks: usize,
    /// Largest `|τ_raw,k − τ_{k−1}|` over joints and ticks (the step the controller asked for), N·m.
    pub max_raw_torque_step: f64,
    /// Same, restricted to the phase blend windows `start_i ± blend/2` (± 50 ms), N·m.
    pub max_raw_torque_step_in_blends: f64,
    /// Largest applied torque step `|τ_k − τ_{k−1}|`, N·m.
    pub max_torque_step: f64,
    /// Ticks with the planner in open loop (near `tf`).
    pub open_loop_ticks: usize,
    /// `max ‖x − x_imp‖`, task-space tracking error, m.
    pub max_tracking_error: f64,
    /// Final estimate of the human's target, m.
    pub final_goal_estimate: [f64; 2],
    /// `max |τ_i|`, N·m.
    pub peak_torque: f64,
    /// Simulated time reached, s.
    pub t_end: f64,
    /// Wall time of the run, s.
    pub wall_time_s: f64,
}

/// Everything a run produces.
#[derive(Debug, Clone, Serialize)]
pub struct OnlineResult {
    /// Online or offline replay.
    pub mode: Mode,
    /// Outcome.
    pub status: OnlineStatus,
    /// One sample per tick.
    pub series: Vec<OnlineSample>,
    /// Summary.
    pub metrics: OnlineMetrics,
}
fn arr(v: &V2) -> [f64; 2] {
    [v[0], v[1]]
}

/// Human gains at `t`: `(K_d, K_p, k_h)` with `k_h = −k_e` of the model.
#[inline]
fn human_gains(sys: &InteractionSystem<6, 2>, t: f64) -> (M2, M2, M2) {
    let h = &sys.model().human;
    (h.Kd.eval(t), h.Kp.eval(t), -h.ke.eval::<2, 2>(t))
}

/// A run in progress: the [`OnlineController`] closed on a simulated plant, human and force sensor.
/// [`OnlineSim::step`] advances one tick; it allocates nothing except when a re-sweep happens (and
/// when the log grows past its preallocated capacity, which it does not).
pub struct OnlineSim {
    cfg: OnlineConfig,
    mode: Mode,
    arm: Planar2,
    plant: Planar2,
    ctl: OnlineController,
    human: Arc<InteractionSystem<6, 2>>,
    dt: f64,
    t0: f64,
    k: usize,
    steps: usize,
    q: V2,
    qd: V2,
    f: V2,
    energy: f64,
    energy_abs: f64,
    sensor: ForceSensor,
    intent0: V2,
    intent1: V2,
    t_change: f64,
    gain_scale: f64,
    blends: Vec<(f64, f64)>,
    log: Vec<OnlineSample>,
    logging: bool,
    status: Option<OnlineStatus>,
    m: OnlineMetrics,
    wall: Instant,
    last_x: V2,
}

impl OnlineSim {
    /// Prepares a run: the controller side ([`OnlineController::new`]: robot, controller, initial
    /// plan), the plant (with `sim.payload_kg`, `sim.link_mass_scale`), human and sensor. A
    /// non-converged initial plan is reported by [`OnlineSim::finish`] as
    /// [`OnlineStatus::PlanFailed`].
    pub fn new(cfg: &OnlineConfig, mode: Mode) -> Result<Self, OnlineError> {
        let ctl = OnlineController::new(cfg, mode)?;
        let cfg = cfg.clone();
        let model = cfg.robot.build()?;
        let arm = *ctl.arm();
        let plant_model = perturbed_model(&model, cfg.sim.payload_kg, &cfg.sim.link_mass_scale)?;
        let plant = Planar2::new(planar2_params_of(&plant_model).ok_or_else(|| {
            OnlineError::Unsupported("the perturbed plant is not a planar 2-link arm".into())
        })?)?;
        let dt = cfg.sim.dt;
        let b = &cfg.boundary;
        let (t0, tf) = (b.t0, b.tf);
        let Endpoints {
            goal, x0, v0, f0, ..
        } = Endpoints::of(b);
        let duration = cfg.sim.duration.unwrap_or(tf - t0);
        let steps = (duration / dt).round().max(1.0) as usize;
        if steps > 10_000_000 {
            return Err(crate::error::bad(
                "sim.duration",
                format!("at most 1e7 ticks of sim.dt = {dt} s"),
                duration,
            ));
        }
        let h = &cfg.human;
        let intent0 = h.target.as_ref().map_or(goal, |t| V2::new(t[0], t[1]));
        let offset = if h.intent_offset.is_empty() {
            V2::zeros()
        } else {
            V2::new(h.intent_offset[0], h.intent_offset[1])
        };
        let delay_ticks = (h.delay / dt).round() as usize;
        let sensor = ForceSensor::new(
            delay_ticks,
            h.noise_std,
            cfg.online.filter_hz,
            dt,
            Rng::new(h.seed, 0x5e11_5013),
        );
        let q = if cfg.sim.start_on_reference {
            arm.inverse_kinematics(&x0, cfg.sim.elbow)?
        } else {
            V2::new(cfg.sim.q0[0], cfg.sim.q0[1])
        };
        let qd = if cfg.sim.start_on_reference {
            arm.jacobian(&q).try_inverse().unwrap_or(M2::zeros()) * v0
        } else {
            V2::new(cfg.sim.qd0[0], cfg.sim.qd0[1])
        };
        let blends = cfg
            .phases
            .phase
            .iter()
            .skip(1)
            .map(|p| {
                (
                    p.start - 0.5 * cfg.phases.blend - 0.05,
                    p.start + 0.5 * cfg.phases.blend + 0.05,
                )
            })
            .collect();
        let logging = true;
        let status = if ctl.plan_status().is_ok() {
            None
        } else {
            Some(OnlineStatus::PlanFailed {
                status: format!("{:?}", ctl.plan_status()),
            })
        };
        Ok(Self {
            t_change: h.intent_change_time.unwrap_or(f64::INFINITY),
            gain_scale: h.gain_scale,
            human: ctl.system().base().clone(),
            mode,
            arm,
            plant,
            ctl,
            dt,
            t0,
            k: 0,
            steps,
            q,
            qd,
            f: f0,
            energy: 0.0,
            energy_abs: 0.0,
            sensor,
            intent0,
            intent1: intent0 + offset,
            blends,
            log: Vec::with_capacity(if logging { steps + 1 } else { 0 }),
            logging,
            status,
            m: OnlineMetrics::default(),
            wall: Instant::now(),
            last_x: x0,
            cfg,
        })
    }

    /// Turns per-tick logging on or off (on by default; off for sweeps and benchmarks).
    pub fn set_logging(&mut self, on: bool) {
        self.logging = on;
        if on {
            self.log.reserve(self.steps + 1);
        }
    }

    /// The human's intended target `x*(t)`, m.
    #[inline]
    pub fn intent(&self, t: f64) -> V2 {
        if t >= self.t_change {
            self.intent1
        } else {
            self.intent0
        }
    }

    /// The current time, s.
    pub fn time(&self) -> f64 {
        self.t0 + self.k as f64 * self.dt
    }

    /// True once the run has ended (duration reached, divergence, or a failed initial plan).
    pub fn is_finished(&self) -> bool {
        self.status.is_some()
    }

    fn diverge(&mut self, t: f64, reason: String) {
        self.status = Some(OnlineStatus::Diverged { t, reason });
    }

    /// Plant + human right-hand side: `q̈ = M⁻¹(τ + Jᵀf − C q̇ − G)`,
    /// `ḟ = K_d⁻¹(k_h (x* − x_drive) − K_p f)`, and the power `fᵀ J q̇`.
    #[inline]
    fn rhs(&self, t: f64, q: &V2, qd: &V2, f: &V2, tau: &V2, x_drive: &V2) -> (V2, V2, f64) {
        let p = &self.plant;
        let j = p.jacobian(q);
        let rhs = tau + j.transpose() * f - p.coriolis(q, qd) * qd - p.gravity(q);
        let qdd = inv2(&p.mass_matrix(q)).map_or(V2::from_element(f64::NAN), |mi| mi * rhs);
        let (Kd, Kp, kh) = human_gains(&self.human, t);
        let fd = inv2(&Kd).map_or(V2::from_element(f64::NAN), |kdi| {
            kdi * (kh * (self.intent(t) - x_drive) * self.gain_scale - Kp * f)
        });
        (qdd, fd, f.dot(&(j * qd)))
    }

    /// Metrics and log of tick `t` (true force `f_true`, measured `f_m`).
    fn record(&mut self, t: f64, c: &ControlTick, f_true: &V2, f_m: &V2) {
        let m = &mut self.m;
        m.max_raw_torque_step = m.max_raw_torque_step.max(c.raw_step);
        if self.blends.iter().any(|(a, b)| t >= *a && t <= *b) {
            m.max_raw_torque_step_in_blends = m.max_raw_torque_step_in_blends.max(c.raw_step);
        }
        m.limiter_ticks += c.limited as usize;
        m.max_torque_step = m.max_torque_step.max(c.step);
        m.max_force = m.max_force.max(f_true.norm());
        m.max_tracking_error = m.max_tracking_error.max((c.x - c.x_ref).norm());
        m.peak_torque = m.peak_torque.max(c.tau.amax());
        m.open_loop_ticks += (self.mode == Mode::Online && !c.feedback && !c.hold) as usize;
        if self.logging {
            self.log.push(OnlineSample {
                t,
                x: arr(&c.x),
                xd: arr(&c.xd),
                x_ref: arr(&c.x_ref),
                f_true: arr(f_true),
                f_meas: arr(f_m),
                intent: arr(&self.intent(t)),
                goal: arr(&c.goal),
                goal_estimate: arr(&c.goal_estimate),
                q: arr(&self.q),
                q_d: arr(&c.q_d),
                tau_raw: arr(&c.tau_raw),
                tau: arr(&c.tau),
                u: arr(&c.u),
                phase: self.cfg.phase_at(t),
                feedback: c.feedback,
                limited: c.limited,
            });
        }
    }

    /// Advances one control tick (1/`sim.dt`). Returns false once the run has ended.
    pub fn step(&mut self) -> bool {
        if self.status.is_some() {
            return false;
        }
        let dt = self.dt;
        let t = self.t0 + self.k as f64 * dt;
        self.last_x = self.arm.forward_kinematics(&self.q);
        let f_true = self.f;
        let f_m = self.sensor.measure(&f_true);
        let mut tau = [0.0; 2];
        let (q, qd) = (self.q, self.qd);
        let c = match self
            .ctl
            .step(t, q.as_slice(), qd.as_slice(), f_m.as_slice(), &mut tau)
        {
            Ok(c) => c,
            Err(e) => {
                self.diverge(t, e.to_string());
                return false;
            }
        };
        self.record(t, &c, &f_true, &f_m);
        if self.k >= self.steps {
            self.status = Some(OnlineStatus::Completed);
            return false;
        }
        self.integrate(t, &c);
        self.k += 1;
        let tn = t + dt;
        let finite = self
            .q
            .iter()
            .chain(self.qd.iter())
            .chain(self.f.iter())
            .chain(c.next_x.iter())
            .chain(c.next_v.iter())
            .all(|v| v.is_finite());
        if !finite {
            self.diverge(tn, "non-finite state".into());
            return false;
        }
        if self.qd.amax() > 100.0 {
            self.diverge(
                tn,
                format!("runaway joint velocity {:.1} rad/s", self.qd.amax()),
            );
            return false;
        }
        let fn_ = f_true.norm();
        if fn_ > 1e5 {
            self.diverge(tn, format!("runaway interaction force {fn_:.1} N"));
            return false;
        }
        true
    }

    /// RK4 of `(q, q̇, f_h, E)` over `[t, t + dt]` with the torque of tick `c` held.
    fn integrate(&mut self, t: f64, c: &ControlTick) {
        let dt = self.dt;
        let tau = c.tau;
        let (x_ref, next_x) = (c.x_ref, c.next_x);
        let drive_ref = self.cfg.human.drive == HumanDrive::Reference;
        let x_mid = (x_ref + next_x) * 0.5 + (c.v_ref - c.next_v) * (dt / 8.0);
        let drive = |s: &Self, stage: usize, q: &V2| -> V2 {
            if drive_ref {
                match stage {
                    0 => x_ref,
                    1 | 2 => x_mid,
                    _ => next_x,
                }
            } else {
                s.arm.forward_kinematics(q)
            }
        };
        let (q0, qd0, f0) = (self.q, self.qd, self.f);
        let h2 = 0.5 * dt;
        let d0 = drive(self, 0, &q0);
        let (a1, g1, p1) = self.rhs(t, &q0, &qd0, &f0, &tau, &d0);
        let (q1, qd1, f1) = (q0 + qd0 * h2, qd0 + a1 * h2, f0 + g1 * h2);
        let d1 = drive(self, 1, &q1);
        let (a2, g2, p2) = self.rhs(t + h2, &q1, &qd1, &f1, &tau, &d1);
        let (q2, qd2, f2) = (q0 + qd1 * h2, qd0 + a2 * h2, f0 + g2 * h2);
        let d2 = drive(self, 2, &q2);
        let (a3, g3, p3) = self.rhs(t + h2, &q2, &qd2, &f2, &tau, &d2);
        let (q3, qd3, f3) = (q0 + qd2 * dt, qd0 + a3 * dt, f0 + g3 * dt);
        let d3 = drive(self, 3, &q3);
        let (a4, g4, p4) = self.rhs(t + dt, &q3, &qd3, &f3, &tau, &d3);
        let w = dt / 6.0;
        self.q = q0 + (qd0 + qd1 * 2.0 + qd2 * 2.0 + qd3) * w;
        self.qd = qd0 + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * w;
        self.f = f0 + (g1 + g2 * 2.0 + g3 * 2.0 + g4) * w;
        let pw = (p1 + 2.0 * p2 + 2.0 * p3 + p4) * w;
        self.energy += pw;
        self.energy_abs += pw.abs();
    }

    /// Runs to the end and returns the result.
    pub fn run(mut self) -> OnlineResult {
        while self.step() {}
        self.finish()
    }

    /// The result so far (ends the run).
    pub fn finish(mut self) -> OnlineResult {
        let status = self.status.clone().unwrap_or(OnlineStatus::Completed);
        let t = self.time().min(self.t0 + self.steps as f64 * self.dt);
        let x = self.last_x;
        let s = self.ctl.replan_stats().clone();
        self.m.replans = s.replans;
        self.m.replan_times = s.replan_times;
        self.m.max_replan_time_s = s.max_replan_time_s;
        self.m.failed_replans = s.failed_replans;
        self.m.final_distance = (x - self.intent(t)).norm();
        self.m.final_distance_to_goal = (x - self.ctl.goal()).norm();
        self.m.final_distance_to_original_goal = (x - self.ctl.original_goal()).norm();
        self.m.final_force = self.f.norm();
        self.m.energy = self.energy;
        self.m.energy_abs = self.energy_abs;
        self.m.final_goal_estimate = arr(&self.ctl.goal_estimate());
        self.m.t_end = t;
        self.m.wall_time_s = self.wall.elapsed().as_secs_f64();
        for v in [
            &mut self.m.final_distance,
            &mut self.m.final_distance_to_goal,
            &mut self.m.final_distance_to_original_goal,
            &mut self.m.final_force,
            &mut self.m.energy,
            &mut self.m.energy_abs,
        ] {
            if !v.is_finite() {
                *v = f64::MAX;
            }
        }
        OnlineResult {
            mode: self.mode,
            status,
            series: self.log,
            metrics: self.m,
        }
    }

    /// The controller side of the loop.
    pub fn controller(&self) -> &OnlineController {
        &self.ctl
    }

    /// The offline plan computed at the start (goal-centred coordinates: add the original goal to
    /// `x`).
    pub fn initial_plan(&self) -> &Plan<6, 2> {
        self.ctl.initial_plan()
    }

    /// The online planner (for benchmarks and diagnostics).
    pub fn planner_mut(&mut self) -> &mut OnlinePlanner<6, 2> {
        self.ctl.planner_mut()
    }

    /// The robot's interaction system (goal-centred, without runtime changes).
    pub fn system(&self) -> &Arc<InteractionSystem<6, 2>> {
        &self.human
    }
}

/// Runs `cfg` in `mode` to the end.
pub fn run(cfg: &OnlineConfig, mode: Mode) -> Result<OnlineResult, OnlineError> {
    Ok(OnlineSim::new(cfg, mode)?.run())
}

/// Reads the scenario and runs it online ([`Mode::Online`]).
pub fn run_online(s: &hrc_scenario::Scenario) -> Result<OnlineResult, OnlineError> {
    run(&OnlineConfig::from_scenario(s)?, Mode::Online)
}

/// Reads the scenario and replays its initial plan offline ([`Mode::Offline`]), with the same human,
/// plant and controller.
pub fn run_offline(s: &hrc_scenario::Scenario) -> Result<OnlineResult, OnlineError> {
    run(&OnlineConfig::from_scenario(s)?, Mode::Offline)
}
