//! One control tick of [`OnlineCore`]: task reference (feedback tick or offline replay), the inner
//! loop (joint reference + joint controller, or the task-space impedance law on the measured pose)
//! and the torque-rate limiter.
#![allow(non_snake_case)]

use hrc_control::{JointReference, TaskReference};
use hrc_planner::TickMode;
use nalgebra::SVector;

use super::{OnlineCore, M, V};
use crate::joint_ref::{Joints, MAX_DOF};
use crate::mode::Mode;
use crate::system::TaskSystem;
use crate::tick::{ControlTick, StepError};

/// The task reference of one tick: `ẍ_ref(t)`, the state at `t + dt`, the planner input and whether
/// it came from the feedback law.
struct TaskRef<const NE: usize> {
    a: V<NE>,
    next_x: V<NE>,
    next_v: V<NE>,
    next_a: V<NE>,
    u: V<NE>,
    feedback: bool,
}

/// What the inner loop commanded: the raw torque and the joint reference it tracked (the measured
/// `q` with the task-space law, which has none).
struct Inner {
    tau_raw: Joints,
    q_d: Joints,
    dq_d: Joints,
}

/// The task-force disturbance observer of the re-anchored loop: with the arm realizing `ẍ_ref` and
/// the compensation `f_c = f_m + d̂`, the velocity it reaches differs from the planner's prediction
/// `ẋ_pred` by the uncompensated force, `ẋ − ẋ_pred ≈ dt Λ⁻¹ (d − d̂)` (`d`: payload, friction,
/// model error, `f_h − f_m`). The estimate integrates it, `d̂ ← d̂ + a Λ (ẋ − ẋ_pred) / dt` with
/// `a = 1 − e^{−2π f_d dt}`, `f_d = online.disturbance_hz`: first-order convergence of `d̂` to a
/// constant `d` with bandwidth `f_d` (integral action on the one-tick prediction error). It is
/// updated on re-anchored ticks and applied (frozen) after them.
pub(super) struct Dob<const NE: usize> {
    d_hat: V<NE>,
    lambda: M<NE>,
    alpha: f64,
}

impl<const NE: usize> Dob<NE> {
    pub(super) fn new(hz: f64, dt: f64) -> Self {
        Self {
            d_hat: V::<NE>::zeros(),
            lambda: M::<NE>::zeros(),
            alpha: 1.0 - (-std::f64::consts::TAU * hz * dt).exp(),
        }
    }

    fn update(&mut self, v_m: &V<NE>, v_pred: &V<NE>, dt: f64) {
        self.d_hat += self.lambda * (v_m - v_pred) * (self.alpha / dt);
    }
}

pub(super) struct Limited {
    limited: bool,
    raw_step: f64,
    step: f64,
}

impl<const NX: usize, const NE: usize, S: TaskSystem<NX, NE>> OnlineCore<NX, NE, S> {
    /// The torque-rate limit `ρ` in effect at `t`, N·m/s.
    pub(super) fn rate_limit(&self, t: f64) -> f64 {
        self.rate_ramp
            .map_or(self.cfg.online.torque_rate_limit, |r| r.at(t)[0])
    }

    /// One control tick at time `t` (s, scenario time from `task.t0`, advancing by `dt`): measured
    /// joint positions `q` (rad) and velocities `dq` (rad/s), measured (filtered) human force
    /// `f_m` (N, world axes) in; the rate-limited torque (N·m) in [`ControlTick::tau`].
    ///
    /// With `online.inner_loop = "task_impedance"` and re-anchoring (docs/ONLINE.md §1), the
    /// planner's position and velocity are set to the measured `x = FK(q)`, `ẋ = J q̇` before the
    /// feedback tick (not in the last `online.min_remaining_horizon` before `tf`, nor after it);
    /// [`ControlTick::x_ref`] and `v_ref` are then the planner's prediction of this tick from the
    /// previous one, so `x − x_ref` is the inner loop's one-tick tracking error.
    pub fn tick(
        &mut self,
        t: f64,
        q: &[f64],
        dq: &[f64],
        f_m: &V<NE>,
    ) -> Result<ControlTick<NE>, StepError> {
        let n = self.kin.dof();
        self.t_now = t;
        if let Some(r) = self.goal_ramp {
            self.goal = r.at(t);
            if t >= r.t_start + r.duration {
                self.goal_ramp = None;
            }
        }
        let Some(crate::joint_ref::TaskMotion { x: x_m, v: v_m }) = self.kin.pose::<NE>(q, dq)
        else {
            return Err(StepError::NonFiniteTorque);
        };
        let f_m = &self.sensed(q, f_m)?;
        if self.mode == Mode::Online && self.cfg.online.adapt {
            self.adapt(t, &x_m, &v_m, f_m);
            self.advance_replan();
        }
        let hold = t >= self.tf;
        let predicted = (self.x_ref, self.v_ref);
        // Not in the last `min_remaining_horizon` either: there the feedback law's gain grows
        // without bound and would act on the measured (noisy) state; the task law then tracks the
        // planner's own state.
        let anchored = self.reanchor
            && self.mode == Mode::Online
            && t < self.tf - self.cfg.online.min_remaining_horizon;
        if anchored {
            self.dob.update(&v_m, &self.v_ref, self.dt);
            self.x_ref = x_m;
            self.v_ref = v_m;
        }
        let r = self.task_reference(t, hold, f_m);
        let (x_ref, v_ref) = (self.x_ref, self.v_ref);
        let f_c = if self.reanchor {
            f_m + self.dob.d_hat
        } else {
            *f_m
        };
        let inner = self.inner_loop(t, q, dq, &r, &f_c)?;
        let tau_raw = inner.tau_raw;
        if !tau_raw[..n].iter().all(|v| v.is_finite()) {
            return Err(StepError::NonFiniteTorque);
        }
        let lim = self.limit(t, &tau_raw, n);
        if self.task.is_none() {
            self.controller.advance(self.dt);
        }
        self.x_ref = r.next_x;
        self.v_ref = r.next_v;
        let (x_ref, v_ref) = if anchored { predicted } else { (x_ref, v_ref) };
        Ok(ControlTick {
            x: x_m,
            xd: v_m,
            x_ref,
            v_ref,
            next_x: r.next_x,
            next_v: r.next_v,
            q_d: inner.q_d,
            dq_d: inner.dq_d,
            tau_raw,
            tau: self.tau,
            u: r.u,
            goal: self.goal,
            goal_estimate: self.observer.g_hat,
            raw_step: lim.raw_step,
            step: lim.step,
            feedback: r.feedback,
            hold,
            limited: lim.limited,
        })
    }

    /// The task reference now (`self.x_ref`, `self.v_ref`, `ẍ_ref`) and at `t + dt`: the planner's
    /// feedback tick on `X = [x_ref − g; ẋ_ref; f_m]` online, the initial plan offline, at rest
    /// after `tf`.
    fn task_reference(&mut self, t: f64, hold: bool, f_m: &V<NE>) -> TaskRef<NE> {
        let dt = self.dt;
        let z = V::<NE>::zeros();
        if hold {
            return TaskRef {
                a: z,
                next_x: self.x_ref,
                next_v: z,
                next_a: z,
                u: z,
                feedback: false,
            };
        }
        match self.mode {
            Mode::Online => {
                let mut X = SVector::<f64, NX>::zeros();
                X.fixed_rows_mut::<NE>(0)
                    .copy_from(&(self.x_ref - self.goal));
                X.fixed_rows_mut::<NE>(NE).copy_from(&self.v_ref);
                X.fixed_rows_mut::<NE>(2 * NE).copy_from(f_m);
                let tick = self.planner.tick(t, &X, dt);
                let c = self.system.coefficients_ref(t, t, &mut self.scratch);
                let xdot = c.A * X + c.B * tick.u;
                let nx = tick.next;
                let a: V<NE> = xdot.fixed_rows::<NE>(NE).into_owned();
                TaskRef {
                    a,
                    next_x: nx.fixed_rows::<NE>(0) + self.goal,
                    next_v: nx.fixed_rows::<NE>(NE).into_owned(),
                    next_a: a,
                    u: tick.u,
                    feedback: tick.mode == TickMode::Feedback,
                }
            }
            Mode::Offline => {
                let now = self.offline.eval_with_rate(t, &mut self.cursor);
                let p = now.point;
                self.x_ref = p.x.fixed_rows::<NE>(0) + self.goal;
                self.v_ref = p.x.fixed_rows::<NE>(NE).into_owned();
                let mut c2 = self.cursor;
                let next = self.offline.eval_with_rate(t + dt, &mut c2);
                let pn = next.point;
                TaskRef {
                    a: now.x_dot.fixed_rows::<NE>(NE).into_owned(),
                    next_x: pn.x.fixed_rows::<NE>(0) + self.goal,
                    next_v: pn.x.fixed_rows::<NE>(NE).into_owned(),
                    next_a: next.x_dot.fixed_rows::<NE>(NE).into_owned(),
                    u: p.u,
                    feedback: false,
                }
            }
        }
    }

    /// The raw torque for the task reference `(self.x_ref, self.v_ref, r.a)`: the joint reference
    /// (planar IK or redundancy resolution) tracked by the joint controller, or the task-space
    /// impedance law with the force compensation `f_c` (N).
    fn inner_loop(
        &mut self,
        t: f64,
        q: &[f64],
        dq: &[f64],
        r: &TaskRef<NE>,
        f_c: &V<NE>,
    ) -> Result<Inner, StepError> {
        let n = self.kin.dof();
        let (x_ref, v_ref) = (self.x_ref, self.v_ref);
        let mut tau_raw = [0.0; MAX_DOF];
        if let Some(task) = self.task.as_mut() {
            let tr = TaskReference {
                x: &x_ref,
                xd: &v_ref,
                xdd: &r.a,
                force: Some(f_c),
            };
            let st = task
                .output(q, dq, &tr, &mut tau_raw[..n])
                .map_err(|_| StepError::NonFiniteTorque)?;
            self.dob.lambda = st.lambda;
            let (mut q_d, mut dq_d) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
            q_d[..n].copy_from_slice(q);
            dq_d[..n].copy_from_slice(dq);
            return Ok(Inner { tau_raw, q_d, dq_d });
        }
        let Some(jr) = self.kin.reference::<NE>(
            t,
            self.dt,
            [&x_ref, &v_ref, &r.a],
            [&r.next_x, &r.next_v, &r.next_a],
        ) else {
            let mut x = [0.0; 3];
            x[..NE].copy_from_slice(x_ref.as_slice());
            return Err(StepError::Unreachable { x_ref: x });
        };
        let j = JointReference {
            q_d: &jr.q[..n],
            dq_d: &jr.dq[..n],
            ddq_d: &jr.ddq[..n],
        };
        self.controller
            .output(t, q, dq, &j, &mut tau_raw[..n])
            .map_err(|_| StepError::Length {
                what: "controller dof",
                expected: n,
                found: self.controller.dof(),
            })?;
        Ok(Inner {
            tau_raw,
            q_d: jr.q,
            dq_d: jr.dq,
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
}
