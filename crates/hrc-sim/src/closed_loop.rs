//! The closed loop itself: RK4 plant steps, the controller at its rate (zero-order hold) or at
//! every RK stage, logging to a [`SampleSink`], with the reference streamed window by window
//! ([`ReferenceStream`]) so that memory does not grow with the horizon.

use std::time::Instant;

use hrc_control::{Controller, ErrorSignals, JointReference};
use hrc_planner::AnyPlan;
use hrc_robot::RobotModel;

use crate::error::{bad, SimError};
use crate::plant::{perturbed_model, Plant};
use crate::reference::{JointTrajectory, ReferenceOptions};
use crate::reference_stream::ReferenceStream;
use crate::settings::SimSettings;
use crate::sim::{SimResult, SimStatus, TimeSeries};
use crate::sink::{MetricsAcc, Sample, SampleSink, SeriesShape};

/// The logged error signals of a controller without [`hrc_control::Diagnostics`]: `e = q_d − q`,
/// `ė = q̇_d − q̇`, and `∫e = e_c = 0` (not defined by the law).
struct FallbackErrors {
    e: Vec<f64>,
    ed: Vec<f64>,
    zeros: Vec<f64>,
}

impl FallbackErrors {
    fn new(n: usize) -> Self {
        Self {
            e: vec![0.0; n],
            ed: vec![0.0; n],
            zeros: vec![0.0; n],
        }
    }
    fn signals(&mut self, r: &JointReference<'_>, q: &[f64], qd: &[f64]) -> ErrorSignals<'_> {
        for i in 0..q.len() {
            self.e[i] = r.q_d[i] - q[i];
            self.ed[i] = r.qd_d[i] - qd[i];
        }
        ErrorSignals {
            e: &self.e,
            e_dot: &self.ed,
            e_int: &self.zeros,
            e_c: &self.zeros,
        }
    }
}

/// The plant state `y = [q; q̇]` (rad, rad/s), the held torque and the integrator's buffers.
struct PlantState {
    n: usize,
    y: nalgebra::DVector<f64>,
    /// `y` at the start of the current step (continuous mode).
    y0: nalgebra::DVector<f64>,
    tau: Vec<f64>,
    rk: hrc_model::rk4::Scratch,
}

impl PlantState {
    fn new(q: &[f64], qd: &[f64]) -> Self {
        let n = q.len();
        Self {
            n,
            y: nalgebra::DVector::from_vec([q, qd].concat()),
            y0: nalgebra::DVector::zeros(2 * n),
            tau: vec![0.0; n],
            rk: hrc_model::rk4::Scratch::new(2 * n),
        }
    }
    fn q(&self) -> &[f64] {
        &self.y.as_slice()[..self.n]
    }
    fn qd(&self) -> &[f64] {
        &self.y.as_slice()[self.n..]
    }
}

/// The state of a running closed loop, advanced one plant step at a time by [`Loop::step`].
struct Loop<'a> {
    settings: &'a SimSettings,
    plant: Plant,
    reference: JointTrajectory,
    stream: ReferenceStream<'a>,
    fallback: FallbackErrors,
    fmid: Vec<f64>,
    s: PlantState,
    acc: MetricsAcc,
    final_q: Vec<f64>,
    logged: bool,
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// Components of the logged and applied human force (0 when `sim.human_force` is off).
    ne: usize,
    /// Reference samples per plant step (2 in `sim.continuous` mode: every half step).
    per_step: usize,
    /// Plant steps per controller sample.
    m: usize,
    steps: usize,
}

/// Checks the sizes of the robot, plant, controller and `[sim]` vectors and returns the number of
/// plant steps `round(duration / dt)` (at least 1, at most 10⁸).
fn plant_steps(
    plan: &AnyPlan,
    robot: &RobotModel,
    plant: &RobotModel,
    controller: &dyn Controller,
    settings: &SimSettings,
) -> Result<usize, SimError> {
    settings.validate()?;
    if !plan.status().is_ok() {
        return Err(SimError::PlanNotConverged {
            status: format!("{:?}", plan.status()),
        });
    }
    let n = robot.dof();
    let rest = if settings.q_rest.is_empty() {
        n
    } else {
        settings.q_rest.len()
    };
    let q0 = if settings.start_on_reference {
        n
    } else {
        settings.q0.len()
    };
    for (what, found) in [
        ("plant dof", plant.dof()),
        ("controller dof", controller.dof()),
        ("sim.qd0", settings.qd0.len()),
        ("sim.q_rest", rest),
        ("sim.q0", q0),
    ] {
        if found != n {
            return Err(SimError::DimensionMismatch {
                what: what.into(),
                expected: n,
                found,
            });
        }
    }
    let hrc_planner::Horizon { t0, tf } = plan.horizon();
    let duration = settings.duration.unwrap_or(tf - t0);
    let dt = settings.dt;
    let steps = (duration / dt).round().max(1.0) as usize;
    if steps > 100_000_000 {
        return Err(bad(
            "sim.duration",
            duration,
            format!("at most 1e8 steps of sim.dt = {dt} s"),
        ));
    }
    Ok(steps)
}

/// [`crate::run_closed_loop`] with every controller sample handed to `sink` instead of stored: the
/// returned [`SimResult::series`] is empty (sizes only), and the metrics are accumulated on the way
/// ([`MetricsAcc`], "second half" relative to the planned end). The reference is computed window by
/// window as the loop consumes it ([`ReferenceStream`], bit-identical to a whole
/// [`JointTrajectory`]), so with a streaming sink the memory of a run does not grow with its
/// duration (except for a redundant arm's redundancy-resolution knots).
pub fn run_closed_loop_into(
    plan: &AnyPlan,
    robot: &RobotModel,
    plant: &RobotModel,
    controller: &mut dyn Controller,
    settings: &SimSettings,
    sink: &mut dyn SampleSink,
) -> Result<SimResult, SimError> {
    let wall = Instant::now();
    let steps = plant_steps(plan, robot, plant, controller, settings)?;
    let n = robot.dof();
    let (dt, m) = (settings.dt, settings.steps_per_sample());
    let h = m as f64 * dt;
    let plant_model = perturbed_model(plant, settings.payload_kg, &settings.link_mass_scale)?;
    // Reference grid: every step (zero-order hold; the force at the RK midpoints is Hermite
    // interpolated from the plan's exact f_h and ḟ_h), or every half step (continuous: the
    // controller needs q_d at every RK stage).
    let per_step = if settings.continuous { 2 } else { 1 };
    let mut stream = ReferenceStream::new(
        plan,
        robot,
        dt / per_step as f64,
        per_step * steps + 1,
        &ReferenceOptions {
            knot_every: per_step * settings.steps_per_redundancy_knot(),
            ..ReferenceOptions::from_sim(settings)
        },
    )?;
    let mut reference = stream.window();
    reference.slide(&mut stream, 0, per_step)?;
    controller.set_period(h)?;
    controller.reset();
    let nodes = controller.diagnostics().map_or(0, |d| d.theta().len());
    let (q, qd) = if settings.start_on_reference {
        let r = reference.at(0);
        (r.q_d.to_vec(), r.qd_d.to_vec())
    } else {
        (settings.q0.clone(), settings.qd0.clone())
    };
    let start_mismatch = {
        let mut data = robot.create_data();
        let p = hrc_robot::frame_position(robot, &mut data, &q, robot.ee_frame())?;
        (0..reference.n_e)
            .map(|i| (p[i] - reference.x[i]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let ne = if settings.human_force {
        reference.n_e
    } else {
        0
    };
    sink.begin(&SeriesShape {
        samples: steps / m + 1,
        n,
        nodes,
        n_e: ne,
    });
    let mut lp = Loop {
        settings,
        plant: Plant::new(&plant_model),
        fmid: vec![0.0; reference.n_e],
        reference,
        stream,
        fallback: FallbackErrors::new(n),
        s: PlantState::new(&q, &qd),
        acc: MetricsAcc::new(n, h, ((steps / m) * m) as f64 * dt),
        final_q: vec![0.0; n],
        logged: false,
        lower: plant_model.lower_limits().iter().copied().collect(),
        upper: plant_model.upper_limits().iter().copied().collect(),
        ne,
        per_step,
        m,
        steps,
    };
    let mut status = SimStatus::Completed;
    for k in 0..=steps {
        if let Some(end) = lp.step(k, controller, sink)? {
            status = end;
            break;
        }
    }
    // The statistics cover the whole grid, also when the loop stopped early.
    let reference = lp.stream.finish()?;
    let metrics = lp.acc.finish(
        controller.name(),
        &status,
        wall.elapsed().as_secs_f64(),
        None,
    );
    Ok(SimResult {
        status,
        series: TimeSeries {
            n,
            nodes,
            n_e: ne,
            ..Default::default()
        },
        metrics,
        reference,
        start_mismatch,
        plant_closed_form: lp.plant.is_closed_form(),
        sample_period: h,
        final_q: if lp.logged { lp.final_q } else { Vec::new() },
    })
}

impl Loop<'_> {
    /// Plant step `k` (time `k·dt`): the controller (and the logged sample) when due, then RK4 over
    /// `[t, t + dt]`. Returns the final status when the run ends here (`k = steps`, or divergence).
    fn step(
        &mut self,
        k: usize,
        controller: &mut dyn Controller,
        sink: &mut dyn SampleSink,
    ) -> Result<Option<SimStatus>, SimError> {
        let (dt, per_step) = (self.settings.dt, self.per_step);
        let t = k as f64 * dt;
        let g = per_step * k; // grid index of t
        let last = per_step * self.steps;
        self.reference
            .slide(&mut self.stream, g, (g + per_step).min(last))?;
        let continuous = self.settings.continuous;
        if k % self.m == 0 || continuous {
            let s = &mut self.s;
            let (q, qd) = s.y.as_slice().split_at(s.n);
            let info = controller.output(t, q, qd, &self.reference.at(g), &mut s.tau)?;
            if let Some(i) = s.tau.iter().position(|v| !v.is_finite()) {
                return Ok(Some(SimStatus::Diverged {
                    t,
                    reason: format!("non-finite torque tau[{i}]"),
                }));
            }
            if k % self.m == 0 {
                self.log(t, g, &info, controller, sink)?;
            }
            if k == self.steps {
                return Ok(Some(SimStatus::Completed));
            }
            if !continuous {
                controller.advance(self.m as f64 * dt);
            }
        }
        self.rk4(t, g, controller)?;
        if continuous {
            // Advance ∫e, θ̂ with the signals at the step start (explicit Euler / ZOH rule).
            let s = &mut self.s;
            let (q0, qd0) = s.y0.as_slice().split_at(s.n);
            controller.output(t, q0, qd0, &self.reference.at(g), &mut s.tau)?;
            controller.advance(dt);
        }
        Ok(self.check_state((k + 1) as f64 * dt))
    }

    /// Hands the controller sample at `t` (grid index `g`) to the metrics and `sink`.
    fn log(
        &mut self,
        t: f64,
        g: usize,
        info: &hrc_control::StepInfo,
        controller: &dyn Controller,
        sink: &mut dyn SampleSink,
    ) -> Result<(), SimError> {
        let (s, reference) = (&self.s, &self.reference);
        let r = reference.at(g);
        let diag = controller.diagnostics();
        let err = match diag {
            Some(d) => d.errors(),
            None => self.fallback.signals(&r, s.q(), s.qd()),
        };
        let (fh, fh_rate): (&[f64], &[f64]) = if self.ne > 0 {
            (reference.force(g), reference.force_rate(g))
        } else {
            (&[], &[])
        };
        let sample = Sample {
            t,
            q: s.q(),
            q_d: r.q_d,
            dq: s.qd(),
            dq_d: r.qd_d,
            e: err.e,
            e_dot: err.e_dot,
            e_c: err.e_c,
            tau: &s.tau,
            k_r: info.k_r,
            theta_norm: info.theta_norm,
            theta: diag.map_or(&[][..], |d| d.theta()),
            saturated: info.saturated_mask | ((info.saturated > 0) as u64) << 63,
            fh,
            fh_rate,
        };
        self.acc.add_sample(&sample);
        sink.push(&sample)?;
        self.final_q.copy_from_slice(s.q());
        self.logged = true;
        Ok(())
    }

    /// RK4 ([`hrc_model::rk4::step_in_place`] of `y = [q; q̇]`) over `[t, t + dt]` from grid sample
    /// `g`, the torque held (or, continuous, recomputed at every stage). The human force at a stage
    /// is the reference's at that stage's grid point (the Hermite midpoint when the grid is the
    /// step).
    fn rk4(&mut self, t: f64, g: usize, controller: &mut dyn Controller) -> Result<(), SimError> {
        let (dt, per_step, ne) = (self.settings.dt, self.per_step, self.ne);
        let continuous = self.settings.continuous;
        let (reference, s, fmid, plant) = (
            &self.reference,
            &mut self.s,
            &mut self.fmid,
            &mut self.plant,
        );
        if per_step == 1 {
            reference.force_mid(g, fmid);
        }
        if continuous {
            s.y0.copy_from(&s.y);
        }
        let (n, tau) = (s.n, &mut s.tau);
        hrc_model::rk4::step_in_place(&mut s.y, dt, &mut s.rk, |stage, ys, k| {
            let gi = match stage {
                0 => g,
                1 | 2 => g + 1,
                _ => g + per_step,
            };
            let f: &[f64] = if ne == 0 {
                &[]
            } else if per_step == 1 && (stage == 1 || stage == 2) {
                fmid
            } else {
                reference.force(gi)
            };
            let (q, qd) = ys.as_slice().split_at(n);
            if continuous && stage > 0 {
                let ts = t + hrc_model::rk4::STAGE_OFFSETS[stage] * dt;
                controller.output(ts, q, qd, &reference.at(gi), tau)?;
            }
            let (kq, kv) = k.as_mut_slice().split_at_mut(n);
            kq.copy_from_slice(qd);
            plant.acceleration(q, qd, tau, f, kv);
            Ok(())
        })
    }

    /// Divergence after a step ending at `tn`: a non-finite state, or (`sim.stop_on_limits`) a
    /// joint outside its position limits.
    fn check_state(&self, tn: f64) -> Option<SimStatus> {
        let s = &self.s;
        if let Some(i) = s.y.iter().position(|v| !v.is_finite()) {
            return Some(SimStatus::Diverged {
                t: tn,
                reason: format!("non-finite state component {i}"),
            });
        }
        if !self.settings.stop_on_limits {
            return None;
        }
        let (lo, hi) = (&self.lower, &self.upper);
        let q = s.q();
        let i = (0..q.len()).find(|&i| q[i] < lo[i] || q[i] > hi[i])?;
        Some(SimStatus::Diverged {
            t: tn,
            reason: format!(
                "joint {} at {} rad outside [{}, {}]",
                i + 1,
                q[i],
                lo[i],
                hi[i]
            ),
        })
    }
}
