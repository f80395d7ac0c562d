//! The controller side of the online loop, with no plant: measured state and force in, torque out
//! (project issue #15). [`OnlineController::step`] runs observe → re-plan (rarely) → feedback tick →
//! IK reference → joint controller → torque-rate limiter. [`crate::OnlineSim`] closes it on its
//! simulated plant and human; `hrc-ffi` calls the same code from C.
#![allow(non_snake_case)]

use std::sync::Arc;
use std::time::Instant;

use hrc_control::{build_controller, Controller, JointReference};
use hrc_model::{Boundary, LtvSystem};
use hrc_planner::{Cursor, LtvProblem, OnlinePlanner, Plan, PlanStatus, TickMode};
use hrc_robot::{ElbowBranch, Planar2};
use hrc_sim::planar2_params_of;
use nalgebra::{DVector, Matrix2, SVector, Vector2};

use crate::config::OnlineConfig;
use crate::error::{bad, OnlineError};
use crate::sim::Mode;
use crate::tick::{check, ControlTick, ReplanStats, StepError};
use crate::tuning::{Param, ParamChange, Ramp, TunedSystem};

type V2 = Vector2<f64>;
type M2 = Matrix2<f64>;
type X6 = SVector<f64, 6>;

/// The intent observer (see the crate documentation, "Adaptation"): a Luenberger observer of the
/// human model with the target as a constant unknown,
///
/// ```text
/// f̂' = K_d⁻¹(k_h (ĝ − x) − K_p f̂) + L₁ (f_m − f̂),   ĝ' = L₂ (f_m − f̂),
/// L₁ = 2ω_o I − K_d⁻¹K_p,  L₂ = ω_o² (K_d⁻¹ k_h)⁻¹    (error poles: (s + ω_o)² per axis)
/// ```
#[derive(Debug, Clone, Copy)]
struct Observer {
    x_filt: V2,
    a_filt: f64,
    f_hat: V2,
    g_hat: V2,
    timer: f64,
    last_replan: f64,
}

pub(crate) fn inv2(m: &M2) -> Option<M2> {
    let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    if det.abs() <= 1e-300 || !det.is_finite() {
        return None;
    }
    Some(M2::new(m[(1, 1)], -m[(0, 1)], -m[(1, 0)], m[(0, 0)]) / det)
}

fn v2(d: &DVector<f64>, off: usize) -> V2 {
    V2::new(d[off], d[off + 1])
}

/// The scenario's start and goal (absolute coordinates) split into their blocks.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Endpoints {
    /// Goal position `task.xf[0..2]`, m.
    pub goal: V2,
    /// Start position, m.
    pub x0: V2,
    /// Start velocity, m/s.
    pub v0: V2,
    /// Start force, N.
    pub f0: V2,
    /// Goal velocity, m/s.
    pub vf: V2,
    /// Goal force, N.
    pub fhf: V2,
}

impl Endpoints {
    pub(crate) fn of(b: &Boundary) -> Self {
        Self {
            goal: v2(&b.xf, 0),
            x0: v2(&b.x0, 0),
            v0: v2(&b.x0, 2),
            f0: v2(&b.x0, 4),
            vf: v2(&b.xf, 2),
            fhf: v2(&b.xf, 4),
        }
    }
}

/// The controller side of the online loop for the planar 2-link arm (`n_e = 2`). Create once, then
/// call [`OnlineController::step`] every `dt = sim.dt`. `step` allocates nothing and takes no lock,
/// except in a tick where the observer triggers a re-sweep (at most once per
/// `online.min_replan_interval`; never with `online.adapt = false`), which plans anew.
pub struct OnlineController {
    cfg: OnlineConfig,
    mode: Mode,
    arm: Planar2,
    branch: ElbowBranch,
    controller: Box<dyn Controller + Send>,
    system: Arc<TunedSystem>,
    planner: OnlinePlanner<6, 2>,
    offline: Plan<6, 2>,
    cursor: Cursor,
    dt: f64,
    t0: f64,
    tf: f64,
    x_ref: V2,
    v_ref: V2,
    q_d_prev: Option<V2>,
    goal: V2,
    goal_ramp: Option<Ramp<2, 1>>,
    original_goal: V2,
    rate_ramp: Option<Ramp<1, 1>>,
    tau: V2,
    tau_started: bool,
    observer: Observer,
    vf: V2,
    fhf: V2,
    t_now: f64,
    stats: ReplanStats,
}

impl OnlineController {
    /// Builds the controller's robot model, joint controller and initial plan (goal-centred) from a
    /// validated configuration. A plan that did not converge is reported by
    /// [`OnlineController::plan_status`].
    pub fn new(cfg: &OnlineConfig, mode: Mode) -> Result<Self, OnlineError> {
        cfg.validate()?;
        let cfg = cfg.clone();
        let model = cfg.robot.build()?;
        let params = planar2_params_of(&model).ok_or_else(|| {
            OnlineError::Unsupported("the robot is not a planar 2-link arm".into())
        })?;
        let arm = Planar2::new(params)?;
        let dt = cfg.sim.dt;
        let mut controller = build_controller(&cfg.controller, &model, dt)?;
        controller.set_period(dt)?;
        controller.reset();
        let system = Arc::new(TunedSystem::new(Arc::new(cfg.model.system::<6, 2>()?)));
        let b = &cfg.boundary;
        let (t0, tf) = (b.t0, b.tf);
        let Endpoints {
            goal,
            x0,
            v0,
            f0,
            vf,
            fhf,
        } = Endpoints::of(b);
        let boundary = goal_boundary(b, t0, &(x0 - goal), &v0, &f0, &vf, &fhf);
        let mut planner = OnlinePlanner::new(
            &LtvProblem {
                system: system.clone(),
                boundary,
            },
            &cfg.planner,
        )?;
        planner.max_condition = cfg.online.feedback_max_condition;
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
            branch: cfg.sim.elbow,
            mode,
            arm,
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
            q_d_prev: None,
            goal,
            goal_ramp: None,
            original_goal: goal,
            rate_ramp: None,
            tau: V2::zeros(),
            tau_started: false,
            observer,
            vf,
            fhf,
            t_now: t0,
            stats: ReplanStats::default(),
            cfg,
        })
    }

    /// Back to the state right after [`OnlineController::new`]: initial plan, reference, observer,
    /// controller states, and no runtime parameter change. Plans anew (allocates; call it outside the
    /// real-time loop).
    pub fn reset(&mut self) -> Result<(), OnlineError> {
        *self = Self::new(&self.cfg, self.mode)?;
        Ok(())
    }

    /// The controller's model of the arm.
    pub fn arm(&self) -> &Planar2 {
        &self.arm
    }

    /// The configuration it was built from.
    pub fn config(&self) -> &OnlineConfig {
        &self.cfg
    }

    /// Number of joints (2).
    pub fn dof(&self) -> usize {
        2
    }

    /// Task dimension `n_e` (2): the length of the measured force.
    pub fn task_dim(&self) -> usize {
        2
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

    /// The planner's goal `g` (m).
    pub fn goal(&self) -> V2 {
        self.goal
    }

    /// The observer's target estimate `ĝ` (m).
    pub fn goal_estimate(&self) -> V2 {
        self.observer.g_hat
    }

    /// The scenario's original goal `task.xf` (m), or the last goal set at runtime.
    pub fn original_goal(&self) -> V2 {
        self.original_goal
    }

    /// Re-sweep bookkeeping.
    pub fn replan_stats(&self) -> &ReplanStats {
        &self.stats
    }

    /// The offline plan computed at creation (goal-centred).
    pub fn initial_plan(&self) -> &Plan<6, 2> {
        &self.offline
    }

    /// The online planner (for benchmarks and diagnostics).
    pub fn planner_mut(&mut self) -> &mut OnlinePlanner<6, 2> {
        &mut self.planner
    }

    /// The interaction system with its runtime overrides.
    pub fn system(&self) -> &Arc<TunedSystem> {
        &self.system
    }

    /// The torque-rate limit `ρ` in effect at `t`, N·m/s.
    fn rate_limit(&self, t: f64) -> f64 {
        self.rate_ramp
            .map_or(self.cfg.online.torque_rate_limit, |r| r.at(t)[0])
    }

    /// Changes parameter `name` ([`Param::ALL`]) to `values` from the current time on, blended over
    /// `ramp_s` seconds (module `tuning`). Model parameters take 1 value (all axes) or `n_e`; the
    /// rate limit 1; the goal `n_e`. Allocation-free on success.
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
            Param::Goal => &[2],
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
                let to = V2::new(v[0], v[1]);
                self.goal_ramp = Some(Ramp {
                    from: self.goal,
                    to,
                    t_start: t,
                    duration: ramp_s,
                });
                self.original_goal = to;
            }
            _ => {
                self.system.set(p, &v, t, ramp_s);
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
    /// `f_measured` (N, `n_e` = 2 values, world x/y) in; the rate-limited torque (N·m) written to
    /// `tau_out`. Bad input is rejected before any state changes.
    pub fn step(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        f_measured: &[f64],
        tau_out: &mut [f64],
    ) -> Result<ControlTick, StepError> {
        for (what, s) in [("q", q), ("qd", qd), ("f_measured", f_measured)] {
            check(what, s, 2)?;
        }
        if tau_out.len() != 2 {
            return Err(StepError::Length {
                what: "tau_out",
                expected: 2,
                found: tau_out.len(),
            });
        }
        if !t.is_finite() {
            return Err(StepError::NonFinite {
                what: "t",
                index: 0,
            });
        }
        let (q, qd, f_m) = (
            V2::new(q[0], q[1]),
            V2::new(qd[0], qd[1]),
            V2::new(f_measured[0], f_measured[1]),
        );
        let tick = self.tick(t, &q, &qd, &f_m)?;
        tau_out.copy_from_slice(tick.tau.as_slice());
        Ok(tick)
    }

    fn tick(&mut self, t: f64, q: &V2, qd: &V2, f_m: &V2) -> Result<ControlTick, StepError> {
        let dt = self.dt;
        self.t_now = t;
        if let Some(r) = self.goal_ramp {
            self.goal = r.at(t);
            if t >= r.t_start + r.duration {
                self.goal_ramp = None;
            }
        }
        let x_m = self.arm.forward_kinematics(q);
        let v_m = self.arm.jacobian(q) * qd;
        if self.mode == Mode::Online && self.cfg.online.adapt {
            self.adapt(t, &x_m, &v_m, f_m);
        }
        // Task reference now (x_ref, v_ref, a_ref) and at t + dt.
        let hold = t >= self.tf;
        let (a_ref, next_x, next_v, u, feedback) = if hold {
            (V2::zeros(), self.x_ref, V2::zeros(), V2::zeros(), false)
        } else {
            match self.mode {
                Mode::Online => {
                    let xs = self.x_ref - self.goal;
                    let X = X6::new(xs[0], xs[1], self.v_ref[0], self.v_ref[1], f_m[0], f_m[1]);
                    let tick = self.planner.tick(t, &X, dt);
                    let c = self.system.coefficients(t, t);
                    let xdot = c.A * X + c.B * tick.u;
                    let n = tick.next;
                    (
                        V2::new(xdot[2], xdot[3]),
                        V2::new(n[0], n[1]) + self.goal,
                        V2::new(n[2], n[3]),
                        tick.u,
                        tick.mode == TickMode::Feedback,
                    )
                }
                Mode::Offline => {
                    let (p, d) = self.offline.eval_with_rate(t, &mut self.cursor);
                    self.x_ref = V2::new(p.x[0], p.x[1]) + self.goal;
                    self.v_ref = V2::new(p.x[2], p.x[3]);
                    let mut c2 = self.cursor;
                    let pn = self.offline.eval(t + dt, &mut c2);
                    (
                        V2::new(d[2], d[3]),
                        V2::new(pn.x[0], pn.x[1]) + self.goal,
                        V2::new(pn.x[2], pn.x[3]),
                        p.u,
                        false,
                    )
                }
            }
        };
        let (x_ref, v_ref) = (self.x_ref, self.v_ref);
        let Some((q_d, qd_d, qdd_d)) = self.joint_reference(&x_ref, &v_ref, &a_ref) else {
            return Err(StepError::Unreachable {
                x_ref: [x_ref[0], x_ref[1]],
            });
        };
        let mut tau_raw = [0.0; 2];
        {
            let r = JointReference {
                q_d: q_d.as_slice(),
                qd_d: qd_d.as_slice(),
                qdd_d: qdd_d.as_slice(),
            };
            self.controller
                .output(t, q.as_slice(), qd.as_slice(), &r, &mut tau_raw)
                .map_err(|_| StepError::Length {
                    what: "controller dof",
                    expected: 2,
                    found: self.controller.dof(),
                })?;
        }
        let tau_raw = V2::new(tau_raw[0], tau_raw[1]);
        if !tau_raw.iter().all(|v| v.is_finite()) {
            return Err(StepError::NonFiniteTorque);
        }
        // Torque-rate limiter.
        let (mut limited, mut raw_step, mut step) = (false, 0.0, 0.0);
        let tau = if self.tau_started {
            let step_max = self.rate_limit(t) * dt;
            raw_step = (tau_raw - self.tau).amax();
            let tau = if step_max > 0.0 && raw_step > step_max {
                limited = true;
                let d = (tau_raw - self.tau).map(|v| v.clamp(-step_max, step_max));
                self.tau + d
            } else {
                tau_raw
            };
            step = (tau - self.tau).amax();
            tau
        } else {
            self.tau_started = true;
            tau_raw
        };
        self.tau = tau;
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
            q_d,
            tau_raw,
            tau,
            u,
            goal: self.goal,
            goal_estimate: self.observer.g_hat,
            raw_step,
            step,
            feedback,
            hold,
            limited,
        })
    }

    fn reachable(&self, x: &V2) -> bool {
        let (rmin, rmax) = self.arm.params.reach();
        let r = x.norm();
        r > rmin + 0.02 && r < rmax - 0.02
    }

    /// Observer update and, when confident, a re-sweep to the estimated target.
    fn adapt(&mut self, t: f64, x_m: &V2, v_m: &V2, f_m: &V2) {
        let h = self.system.human_gains(t);
        let Some(kdi) = inv2(&h.kd) else { return };
        let af = kdi * h.kp;
        let bg = kdi * h.kh;
        let Some(bgi) = inv2(&bg) else { return };
        let w = self.cfg.online.observer_bandwidth;
        let dt = self.dt;
        let o = &mut self.observer;
        // The position passes through the same filter as the force, so that the (linear) human model
        // relates the two filtered signals without the filter's lag.
        o.x_filt += (x_m - o.x_filt) * o.a_filt;
        let x_m = o.x_filt;
        let e = f_m - o.f_hat;
        let l1 = M2::identity() * (2.0 * w) - af;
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
            && self.reachable(&g_new)
        {
            self.observer.timer = 0.0;
            self.observer.last_replan = t;
            self.replan(t, &g_new, f_m);
        }
    }

    /// A re-sweep from the current reference to the goal `g_new` (kept only if it converges).
    fn replan(&mut self, t: f64, g_new: &V2, f_m: &V2) {
        let started = Instant::now();
        let bd = goal_boundary(
            &self.cfg.boundary,
            t,
            &(self.x_ref - g_new),
            &self.v_ref,
            f_m,
            &self.vf,
            &self.fhf,
        );
        let r = OnlinePlanner::new(
            &LtvProblem {
                system: self.system.clone(),
                boundary: bd,
            },
            &self.cfg.planner,
        );
        self.stats.max_replan_time_s = self
            .stats
            .max_replan_time_s
            .max(started.elapsed().as_secs_f64());
        match r {
            Ok(mut p) if p.status().is_ok() => {
                p.max_condition = self.cfg.online.feedback_max_condition;
                self.planner = p;
                self.goal = *g_new;
                self.goal_ramp = None;
                self.stats.replans += 1;
                self.stats.replan_times.push(t);
            }
            _ => self.stats.failed_replans += 1,
        }
    }

    /// Joint reference from the task reference: analytic IK on the configured elbow branch (unwrapped
    /// to stay continuous), `q̇_d = J⁻¹ẋ`, `q̈_d = J⁻¹(ẍ − J̇q̇_d)` (damped inverse below `σ_min =
    /// sim.singular_threshold`).
    #[inline]
    fn joint_reference(&mut self, x: &V2, v: &V2, a: &V2) -> Option<(V2, V2, V2)> {
        let mut q = self.arm.inverse_kinematics(x, self.branch).ok()?;
        if let Some(p) = self.q_d_prev {
            for i in 0..2 {
                q[i] += ((p[i] - q[i]) / std::f64::consts::TAU).round() * std::f64::consts::TAU;
            }
        }
        self.q_d_prev = Some(q);
        let j = self.arm.jacobian(&q);
        let f2 = j.norm_squared();
        let det = j.determinant();
        let smax2 = 0.5 * (f2 + (f2 * f2 - 4.0 * det * det).max(0.0).sqrt());
        let smin = if smax2 > 0.0 {
            det.abs() / smax2.sqrt()
        } else {
            0.0
        };
        let (th, lm) = (self.cfg.sim.singular_threshold, self.cfg.sim.max_damping);
        let l2 = if smin < th {
            lm * lm * (1.0 - (smin / th).powi(2))
        } else {
            0.0
        };
        let jinv = j.transpose() * inv2(&(j * j.transpose() + M2::identity() * l2))?;
        let qd = jinv * v;
        let qdd = jinv * (a - self.arm.jdot_qdot(&q, &qd));
        Some((q, qd, qdd))
    }
}

/// The goal-centred boundary of a (re-)plan from time `t`: `x0 = [x − g; ẋ; f]`, `xf = [0; v_f; f_f]`.
pub(crate) fn goal_boundary(
    b: &Boundary,
    t: f64,
    xs: &V2,
    v: &V2,
    f: &V2,
    vf: &V2,
    fhf: &V2,
) -> Boundary {
    Boundary {
        t0: t,
        tf: b.tf,
        x0: DVector::from_vec(vec![xs[0], xs[1], v[0], v[1], f[0], f[1]]),
        xf: DVector::from_vec(vec![0.0, 0.0, vf[0], vf[1], fhf[0], fhf[1]]),
        free_terminal: b.free_terminal.clone(),
    }
}
