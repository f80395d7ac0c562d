//! The simulated online loop for task dimension `NE`: the controller side ([`OnlineCore`]) closed on
//! hrc-sim's plant ([`hrc_sim::Plant`]: closed-form planar or ABA), the human and the force sensor,
//! one RK4 step of `(q, q̇, f_h, ∫f_hᵀẋ dt)` per tick with the torque held.
#![allow(non_snake_case)]

use std::time::Instant;

use hrc_sim::{perturbed_model, Plant};
use nalgebra::SVector;

use crate::config::OnlineConfig;
use crate::controller::{inv_small, Endpoints, OnlineCore};
use crate::error::OnlineError;
use crate::human::{ForceSensor, Rng};
use crate::joint_ref::{Joints, Kinematics, MAX_DOF};
use crate::settings::HumanDrive;
use crate::sim::{Mode, OnlineMetrics, OnlineResult, OnlineSample, OnlineSink, OnlineStatus};
use crate::system::TaskSystem;
use crate::tick::ControlTick;

type V<const NE: usize> = SVector<f64, NE>;

fn arr<const NE: usize>(v: &V<NE>) -> [f64; 3] {
    let mut a = [0.0; 3];
    a[..NE].copy_from_slice(v.as_slice());
    a
}

/// The plant, human and sensor state of a run.
struct Plantside {
    plant: Plant,
    kin: Kinematics,
    /// The plant's end-effector motion ([`Plant::acceleration_and_tip`]) is bit for bit `kin`'s
    /// pose: both closed-form planar, or both the general algorithms on the same kinematic tree
    /// (the plant's model differs from the controller's in its inertias only).
    tip_from_plant: bool,
    lower: Joints,
    upper: Joints,
    effort: Joints,
}

impl Plantside {
    fn new(
        plant_model: &hrc_robot::RobotModel,
        model: &hrc_robot::RobotModel,
        kin: Kinematics,
    ) -> Self {
        let plant = Plant::new(plant_model);
        Self {
            tip_from_plant: plant.is_closed_form() == kin.planar().is_some(),
            plant,
            kin,
            lower: joints(model.lower_limits()),
            upper: joints(model.upper_limits()),
            effort: joints(model.effort_limits()),
        }
    }

    /// `q̈` of the plant, and the end-effector `x = FK(q)`, `ẋ = J q̇` (m, m/s): `known` when
    /// given (the tick's measured pose at the same state), else the plant's own when it is `kin`'s
    /// bit for bit, else `kin`'s (NaN when it fails).
    #[inline]
    fn evaluate<const NE: usize>(
        &mut self,
        state: [&[f64]; 3],
        f: &V<NE>,
        known: Option<(V<NE>, V<NE>)>,
        qdd: &mut [f64],
    ) -> (V<NE>, V<NE>) {
        let [q, qd, tau] = state;
        let tip = if known.is_none() && self.tip_from_plant {
            self.plant
                .acceleration_and_tip(q, qd, tau, f.as_slice(), qdd)
        } else {
            self.plant.acceleration(q, qd, tau, f.as_slice(), qdd);
            None
        };
        let v3 = |a: &[f64; 3]| V::<NE>::from_column_slice(&a[..NE]);
        known
            .or_else(|| tip.map(|m| (v3(&m.x), v3(&m.v))))
            .or_else(|| self.kin.pose::<NE>(q, qd))
            .unwrap_or((V::from_element(f64::NAN), V::from_element(f64::NAN)))
    }
}

/// The state vector and buffers of one RK4 step ([`hrc_model::rk4::step_in_place`]), allocated once.
struct StepWork {
    y: nalgebra::DVector<f64>,
    rk: hrc_model::rk4::Scratch,
}

impl StepWork {
    fn new(len: usize) -> Self {
        Self {
            y: nalgebra::DVector::zeros(len),
            rk: hrc_model::rk4::Scratch::new(len),
        }
    }
}

/// A run in progress for task dimension `NE`: [`OnlineCore`] closed on the plant, human and
/// force sensor. [`ClosedLoop::step`] allocates nothing, re-sweeps included (and the log does not
/// grow past its preallocated capacity); [`ClosedLoop::step_into`] hands each tick's sample to a
/// sink instead of the log.
pub struct ClosedLoop<const NX: usize, const NE: usize, S: TaskSystem<NX, NE>> {
    cfg: OnlineConfig,
    mode: Mode,
    side: Plantside,
    ctl: OnlineCore<NX, NE, S>,
    n: usize,
    dt: f64,
    t0: f64,
    k: usize,
    steps: usize,
    q: Joints,
    qd: Joints,
    f: V<NE>,
    energy: f64,
    energy_abs: f64,
    sensor: ForceSensor<NE>,
    intent0: V<NE>,
    intent1: V<NE>,
    t_change: f64,
    gain_scale: f64,
    blends: Vec<(f64, f64)>,
    /// The samples of the ticks so far, complete ([`OnlineResult::series`]).
    log: Vec<OnlineSample>,
    /// Build a sample per tick (off: none is built, the log stays empty).
    logging: bool,
    /// The current tick's sample, held from [`ClosedLoop::record`] until `integrate` has filled
    /// its `f_stages`; then it goes to the log (at the next tick or at [`ClosedLoop::finish`]) or,
    /// with [`ClosedLoop::step_into`], to a sink.
    held: Option<OnlineSample>,
    status: Option<OnlineStatus>,
    m: OnlineMetrics,
    wall: Instant,
    last_x: V<NE>,
    /// The integrator's state `[q, q̇, f_h, E]` and buffers (moved out while a step runs).
    work: StepWork,
}

fn joints(v: &nalgebra::DVector<f64>) -> Joints {
    let mut a = [f64::INFINITY; MAX_DOF];
    a[..v.len()].copy_from_slice(v.as_slice());
    a
}

impl<const NX: usize, const NE: usize, S: TaskSystem<NX, NE>> ClosedLoop<NX, NE, S> {
    /// Prepares a run of controller `ctl`: the plant (with `sim.payload_kg`,
    /// `sim.link_mass_scale`), human and sensor. A non-converged initial plan is reported by
    /// [`ClosedLoop::finish`] as [`OnlineStatus::PlanFailed`].
    pub fn new(cfg: &OnlineConfig, ctl: OnlineCore<NX, NE, S>) -> Result<Self, OnlineError> {
        let cfg = cfg.clone();
        let mode = ctl.mode();
        let model = cfg.robot.build()?;
        let n = model.dof();
        let plant_model = perturbed_model(&model, cfg.sim.payload_kg, &cfg.sim.link_mass_scale)?;
        let side = Plantside::new(&plant_model, &model, ctl.kinematics().clone());
        let dt = cfg.sim.dt;
        let b = &cfg.boundary;
        let (t0, tf) = (b.t0, b.tf);
        let Endpoints {
            goal, x0, v0, f0, ..
        } = Endpoints::<NE>::of(b);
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
        let intent0 = h
            .target
            .as_ref()
            .map_or(goal, |t| V::<NE>::from_column_slice(&t[..NE]));
        let offset = if h.intent_offset.is_empty() {
            V::<NE>::zeros()
        } else {
            V::<NE>::from_column_slice(&h.intent_offset[..NE])
        };
        let delay_ticks = (h.delay / dt).round() as usize;
        let sensor = ForceSensor::new(
            delay_ticks,
            h.noise_std,
            cfg.online.filter_hz,
            dt,
            Rng::new(h.seed, 0x5e11_5013),
        );
        let (mut q, mut qd) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
        if cfg.sim.start_on_reference {
            let (qs, qds) = side
                .kin
                .start::<NE>(t0, dt, &x0, &v0)
                .ok_or_else(|| crate::error::bad("task.x0", "a reachable start", x0[0]))?;
            q = qs;
            qd = qds;
        } else {
            q[..n].copy_from_slice(&cfg.sim.q0[..n]);
            qd[..n].copy_from_slice(&cfg.sim.qd0[..n]);
        }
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
        let m = OnlineMetrics {
            min_limit_margin: f64::INFINITY,
            ..Default::default()
        };
        Ok(Self {
            t_change: h.intent_change_time.unwrap_or(f64::INFINITY),
            gain_scale: h.gain_scale,
            mode,
            side,
            ctl,
            n,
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
            held: None,
            status,
            m,
            wall: Instant::now(),
            last_x: x0,
            work: StepWork::new(2 * n + NE + 1),
            cfg,
        })
    }

    /// Turns per-tick logging on or off (on by default; off for sweeps and benchmarks).
    pub fn set_logging(&mut self, on: bool) {
        self.settle();
        self.logging = on;
        if on {
            self.log.reserve(self.steps + 1);
        }
    }

    /// Moves the held sample (complete) to the log.
    fn settle(&mut self) {
        if let Some(s) = self.held.take() {
            self.log.push(s);
        }
    }

    /// Number of joints `n` (the used length of the joint vectors of a sample).
    pub fn dof(&self) -> usize {
        self.n
    }

    /// [`ClosedLoop::step`], with the tick's sample, complete (its `f_stages` filled), handed to
    /// `sink` instead of the log: memory then does not grow with the duration. Returns false once
    /// the run has ended; an error of `sink` is returned at once (the run can go on or be
    /// [`finish`](ClosedLoop::finish)ed). With logging off no sample is built and `sink` is not
    /// called.
    pub fn step_into(&mut self, sink: &mut dyn OnlineSink) -> std::io::Result<bool> {
        self.settle();
        let more = self.step();
        match self.held.take() {
            Some(s) => sink.push(&s).map(|()| more),
            None => Ok(more),
        }
    }

    /// Runs to the end with every sample handed to `sink` ([`ClosedLoop::step_into`]) and returns
    /// the result, whose series is empty (the log's reserve is released first); the first error
    /// of `sink` ends the run.
    pub fn run_into(mut self, sink: &mut dyn OnlineSink) -> std::io::Result<OnlineResult> {
        self.settle();
        for s in &self.log {
            sink.push(s)?;
        }
        self.log = Vec::new();
        while self.step_into(sink)? {}
        Ok(self.finish())
    }

    /// The human's intended target `x*(t)`, m.
    #[inline]
    pub fn intent(&self, t: f64) -> V<NE> {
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

    /// The controller side of the loop.
    pub fn controller(&self) -> &OnlineCore<NX, NE, S> {
        &self.ctl
    }

    /// The online planner (for benchmarks and diagnostics).
    pub fn controller_mut(&mut self) -> &mut OnlineCore<NX, NE, S> {
        &mut self.ctl
    }

    fn diverge(&mut self, t: f64, reason: String) {
        self.status = Some(OnlineStatus::Diverged { t, reason });
    }

    /// Plant + human right-hand side: `q̈ = M⁻¹(τ + Jᵀf − C q̇ − G)` (hrc-sim's plant),
    /// `ḟ = K_d⁻¹(k_h (x* − x_drive) − K_p f)`, and the power `fᵀ J q̇`; `pose`: the end-effector
    /// `(x, ẋ)` at `(q, q̇)` when already known.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn rhs(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        f: &V<NE>,
        tau: &[f64],
        x_drive: Option<&V<NE>>,
        pose: Option<(V<NE>, V<NE>)>,
        qdd: &mut [f64],
    ) -> (V<NE>, f64) {
        let (x, v) = self.side.evaluate([q, qd, tau], f, pose, qdd);
        let g = self.ctl.system().gains(t);
        let x_drive = x_drive.copied().unwrap_or(x);
        let fd = inv_small(&g.kd).map_or(V::from_element(f64::NAN), |kdi| {
            kdi * (g.kh * (self.intent(t) - x_drive) * self.gain_scale - g.kp * f)
        });
        (fd, f.dot(&v))
    }

    /// Metrics and log of tick `t` (true force `f_true`, measured `f_m`).
    fn record(&mut self, t: f64, c: &ControlTick<NE>, f_true: &V<NE>, f_m: &V<NE>) {
        let n = self.n;
        let m = &mut self.m;
        m.max_raw_torque_step = m.max_raw_torque_step.max(c.raw_step);
        if self.blends.iter().any(|(a, b)| t >= *a && t <= *b) {
            m.max_raw_torque_step_in_blends = m.max_raw_torque_step_in_blends.max(c.raw_step);
        }
        m.limiter_ticks += c.limited as usize;
        m.max_torque_step = m.max_torque_step.max(c.step);
        m.max_force = m.max_force.max(f_true.norm());
        m.max_tracking_error = m.max_tracking_error.max((c.x - c.x_ref).norm());
        let (mut beyond, mut over) = (false, false);
        for i in 0..n {
            m.peak_torque = m.peak_torque.max(c.tau[i].abs());
            let s = &self.side;
            let margin = (self.q[i] - s.lower[i]).min(s.upper[i] - self.q[i]);
            m.min_limit_margin = m.min_limit_margin.min(margin);
            beyond |= margin < 0.0;
            if s.effort[i].is_finite() && s.effort[i] > 0.0 {
                let r = c.tau[i].abs() / s.effort[i];
                m.max_torque_ratio = m.max_torque_ratio.max(r);
                over |= r > 1.0;
            }
        }
        m.joint_limit_ticks += beyond as usize;
        m.torque_limit_ticks += over as usize;
        m.open_loop_ticks += (self.mode == Mode::Online && !c.feedback && !c.hold) as usize;
        if self.logging {
            self.settle();
            let (mut q, mut qd) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
            q[..n].copy_from_slice(&self.q[..n]);
            qd[..n].copy_from_slice(&self.qd[..n]);
            self.held = Some(OnlineSample {
                t,
                x: arr(&c.x),
                xd: arr(&c.xd),
                x_ref: arr(&c.x_ref),
                f_true: arr(f_true),
                f_meas: arr(f_m),
                intent: arr(&self.intent(t)),
                goal: arr(&c.goal),
                goal_estimate: arr(&c.goal_estimate),
                q,
                qd,
                q_d: c.q_d,
                tau_raw: c.tau_raw,
                tau: c.tau,
                u: arr(&c.u),
                phase: self.cfg.phase_at(t),
                feedback: c.feedback,
                limited: c.limited,
                f_stages: [[f64::NAN; 3]; 3],
            });
        }
    }

    /// Advances one control tick (1/`sim.dt`). Returns false once the run has ended.
    pub fn step(&mut self) -> bool {
        if self.status.is_some() {
            return false;
        }
        let (dt, n) = (self.dt, self.n);
        let t = self.t0 + self.k as f64 * dt;
        let f_true = self.f;
        let f_m = self.sensor.measure(&f_true);
        let (q, qd) = (self.q, self.qd);
        let c = match self.ctl.tick(t, &q[..n], &qd[..n], &f_m) {
            Ok(c) => c,
            Err(e) => {
                self.diverge(t, e.to_string());
                return false;
            }
        };
        self.last_x = c.x;
        self.record(t, &c, &f_true, &f_m);
        if self.k >= self.steps {
            self.status = Some(OnlineStatus::Completed);
            return false;
        }
        self.integrate(t, &c);
        self.k += 1;
        let tn = t + dt;
        let finite = self.q[..n]
            .iter()
            .chain(self.qd[..n].iter())
            .chain(self.f.iter())
            .chain(c.next_x.iter())
            .chain(c.next_v.iter())
            .all(|v| v.is_finite());
        if !finite {
            self.diverge(tn, "non-finite state".into());
            return false;
        }
        let vmax = self.qd[..n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if vmax > 100.0 {
            self.diverge(tn, format!("runaway joint velocity {vmax:.1} rad/s"));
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
    fn integrate(&mut self, t: f64, c: &ControlTick<NE>) {
        let (dt, n) = (self.dt, self.n);
        let tau = c.tau;
        let (x_ref, next_x) = (c.x_ref, c.next_x);
        let drive_ref = self.cfg.human.drive == HumanDrive::Reference;
        let x_mid = (x_ref + next_x) * 0.5 + (c.v_ref - c.next_v) * (dt / 8.0);
        let drive = |stage: usize| -> Option<V<NE>> {
            drive_ref.then_some(match stage {
                0 => x_ref,
                1 | 2 => x_mid,
                _ => next_x,
            })
        };
        // y = [q, q̇, f_h, E], E from 0: the step's increment of ∫ f_hᵀ ẋ dt.
        // Moved out for the step (the right-hand side borrows `self`); an empty placeholder
        // allocates nothing.
        let mut work = std::mem::replace(&mut self.work, StepWork::new(0));
        let (iv, if_, ie) = (n, 2 * n, 2 * n + NE);
        let y = &mut work.y;
        y.as_mut_slice()[..n].copy_from_slice(&self.q[..n]);
        y.as_mut_slice()[iv..if_].copy_from_slice(&self.qd[..n]);
        y.as_mut_slice()[if_..ie].copy_from_slice(self.f.as_slice());
        y[ie] = 0.0;
        let mut stage_forces = [[f64::NAN; 3]; 3];
        let never = hrc_model::rk4::step_in_place::<std::convert::Infallible, _>(
            y,
            dt,
            &mut work.rk,
            |stage, ys, k| {
                let ts = t + hrc_model::rk4::STAGE_OFFSETS[stage] * dt;
                let f = V::<NE>::from_column_slice(&ys.as_slice()[if_..ie]);
                if stage > 0 {
                    stage_forces[stage - 1] = arr(&f);
                }
                // Stage 0 is at the tick's state: its pose is the tick's measured one.
                let pose = (stage == 0).then_some((c.x, c.xd));
                let (q, qd) = (&ys.as_slice()[..n], &ys.as_slice()[iv..if_]);
                let k = k.as_mut_slice();
                k[..n].copy_from_slice(qd);
                let (fd, power) = self.rhs(
                    ts,
                    q,
                    qd,
                    &f,
                    &tau[..n],
                    drive(stage).as_ref(),
                    pose,
                    &mut k[iv..if_],
                );
                k[if_..ie].copy_from_slice(fd.as_slice());
                k[ie] = power;
                Ok(())
            },
        );
        let Ok(()) = never;
        let y = work.y.as_slice();
        self.q[..n].copy_from_slice(&y[..n]);
        self.qd[..n].copy_from_slice(&y[iv..if_]);
        self.f = V::<NE>::from_column_slice(&y[if_..ie]);
        let pw = y[ie];
        self.work = work;
        if let Some(s) = self.held.as_mut() {
            s.f_stages = stage_forces;
        }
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
        self.settle();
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
        self.m.final_goal_estimate = self.ctl.goal_estimate().as_slice().to_vec();
        self.m.t_end = t;
        self.m.wall_time_s = self.wall.elapsed().as_secs_f64();
        for v in [
            &mut self.m.final_distance,
            &mut self.m.final_distance_to_goal,
            &mut self.m.final_distance_to_original_goal,
            &mut self.m.final_force,
            &mut self.m.energy,
            &mut self.m.energy_abs,
            &mut self.m.min_limit_margin,
        ] {
            if !v.is_finite() {
                *v = f64::MAX;
            }
        }
        OnlineResult {
            mode: self.mode,
            status,
            task_dim: NE,
            dof: self.n,
            series: self.log,
            metrics: self.m,
        }
    }
}
