//! The closed-loop simulator: RK4 plant, zero-order-hold (or continuous) controller, logging and
//! metrics.

use std::time::Instant;

use hrc_control::{Controller, ErrorSignals, JointReference};
use hrc_planner::AnyPlan;
use hrc_robot::RobotModel;
use serde::Serialize;

use crate::error::{bad, SimError};
use crate::plant::{perturbed_model, Plant};
use crate::reference::{JointTrajectory, ReferenceOptions, ReferenceStats};
use crate::settings::SimSettings;
use crate::sink::{MetricsAcc, Sample, SampleSink};

/// The numerical outcome of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum SimStatus {
    /// The run reached its duration with a finite state inside the limits.
    Completed,
    /// The run was stopped: non-finite state or torque, or a joint past its position limit.
    Diverged {
        /// Simulation time at which it was detected (s).
        t: f64,
        /// What was detected.
        reason: String,
    },
}

impl SimStatus {
    /// True for [`SimStatus::Completed`].
    pub fn is_ok(&self) -> bool {
        matches!(self, SimStatus::Completed)
    }
}

impl std::fmt::Display for SimStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SimStatus::Completed => write!(f, "ok"),
            SimStatus::Diverged { t, reason } => write!(f, "diverged at t = {t} s: {reason}"),
        }
    }
}

/// Time series sampled once per controller period (the samples the controller saw). Vector
/// quantities are flat, `n` values per sample (`nodes` for `theta`). Only finite values are ever
/// stored.
#[derive(Debug, Clone, Default, Serialize)]
pub struct TimeSeries {
    /// Joints n.
    pub n: usize,
    /// RBF nodes m (0 for non-adaptive controllers).
    pub nodes: usize,
    /// Simulation time (s, from 0).
    pub t: Vec<f64>,
    /// Joint positions `q` (rad).
    pub q: Vec<f64>,
    /// Desired positions `q_d` (rad).
    pub q_d: Vec<f64>,
    /// Joint velocities `q̇` (rad/s).
    pub dq: Vec<f64>,
    /// Desired velocities `q̇_d` (rad/s).
    pub dq_d: Vec<f64>,
    /// Position error `e = q_d − q` (rad).
    pub e: Vec<f64>,
    /// Velocity error `ė = q̇_d − q̇` (rad/s).
    pub e_dot: Vec<f64>,
    /// Commutative error `e_c` (rad/s, eq. `eq:E1`).
    pub e_c: Vec<f64>,
    /// Applied (saturated) torque `τ` (N·m); held over the following period.
    pub tau: Vec<f64>,
    /// Adaptive gain `k_R` (eq. `kappa`).
    pub k_r: Vec<f64>,
    /// `‖θ̂‖₂`.
    pub theta_norm: Vec<f64>,
    /// The weights `θ̂` used at each sample (`nodes` per sample).
    pub theta: Vec<f64>,
    /// Saturation bit mask per sample (bit i = joint i clipped).
    pub saturated: Vec<u64>,
    /// Components of the human force per sample: `n_e`, or 0 when `sim.human_force` is off.
    pub n_e: usize,
    /// The planned human force `f_h(t_k)` applied to the plant at the sample times (N, world axes,
    /// at the end-effector frame origin; `n_e` per sample). Between samples the plant uses the
    /// cubic Hermite interpolant of the plan's `f_h, ḟ_h` ([`crate::JointTrajectory::force_mid`];
    /// in `sim.continuous` mode the plan's exact half-step samples).
    pub fh: Vec<f64>,
    /// The plan's `ḟ_h(t_k)` at the same samples (N/s; 0 after `tf`), `n_e` per sample.
    pub fh_rate: Vec<f64>,
}

impl TimeSeries {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Row `k` of a flat per-joint series.
    pub fn row<'a>(&self, v: &'a [f64], k: usize) -> &'a [f64] {
        &v[k * self.n..(k + 1) * self.n]
    }
}

/// Summary metrics of one run (per-joint vectors have length n).
#[derive(Debug, Clone, Default, Serialize)]
pub struct Metrics {
    /// Controller name.
    pub controller: String,
    /// `"completed"` or the divergence message.
    pub status: String,
    /// RMS of `e_i` over all samples (rad).
    pub rms_error: Vec<f64>,
    /// `max |e_i|` over all samples (rad).
    pub max_error: Vec<f64>,
    /// `|e_i|` at the last sample (rad).
    pub final_error: Vec<f64>,
    /// RMS of `e_i` over the samples with `t ≥ T/2` (rad).
    pub rms_error_second_half: Vec<f64>,
    /// `max |e_i|` over the samples with `t ≥ T/2` (rad).
    pub max_error_second_half: Vec<f64>,
    /// `max |τ_i|` (N·m).
    pub peak_torque: Vec<f64>,
    /// Control effort `∫ ‖τ‖² dt` (N²·m²·s), `τ` held over each period.
    pub effort: f64,
    /// Samples with at least one saturated joint.
    pub saturated_samples: usize,
    /// `max k_R`.
    pub max_k_r: f64,
    /// `max ‖θ̂‖`.
    pub max_theta_norm: f64,
    /// `max ‖e_c‖` (rad/s).
    pub max_ec_norm: f64,
    /// `max ‖e_c‖` over the last 10 % of the run (rad/s): the neighbourhood `e_c` settles in.
    pub ec_norm_tail: f64,
    /// Simulated time reached (s).
    pub t_end: f64,
    /// Wall time of the run, reference included (s).
    pub sim_time_s: f64,
}

/// Everything a run produces.
#[derive(Debug, Clone, Serialize)]
pub struct SimResult {
    /// Outcome.
    pub status: SimStatus,
    /// The logged samples.
    pub series: TimeSeries,
    /// Summary.
    pub metrics: Metrics,
    /// Reference diagnostics.
    pub reference: ReferenceStats,
    /// `‖FK(q(0)) − x*(t0)‖` (m): nonzero for the paper's printed `q(0)`, which does not match `x0`.
    pub start_mismatch: f64,
    /// True when the plant used the closed-form planar dynamics.
    pub plant_closed_form: bool,
    /// Controller sample period (s).
    pub sample_period: f64,
    /// `q` at the last logged sample (rad; empty when nothing was logged), also for a streamed run.
    pub final_q: Vec<f64>,
}

/// Computes [`Metrics`] from a time series (`h` = controller period, s), through [`MetricsAcc`]
/// with the last sample's time as `t_end`.
pub fn metrics(
    series: &TimeSeries,
    h: f64,
    controller: &str,
    status: &SimStatus,
    sim_time_s: f64,
) -> Metrics {
    let t_end = series.t.last().copied().unwrap_or(0.0);
    let mut acc = MetricsAcc::new(series.n, h, t_end);
    for k in 0..series.len() {
        acc.add(
            series.t[k],
            series.row(&series.e, k),
            series.row(&series.tau, k),
            series.row(&series.e_c, k),
            [series.k_r[k], series.theta_norm[k]],
            series.saturated[k],
        );
    }
    acc.finish(controller, status, sim_time_s, Some(t_end))
}

/// The logged error signals of a controller without [`Diagnostics`]: `e = q_d − q`,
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

/// Scratch state of the RK4 integrator.
struct Rk4 {
    q: Vec<f64>,
    qd: Vec<f64>,
    qs: Vec<f64>,
    q0: Vec<f64>,
    qd0: Vec<f64>,
    kq: [Vec<f64>; 4],
    kv: [Vec<f64>; 4],
    tau: Vec<f64>,
}

/// Runs the closed loop on `plan`:
///
/// ```text
/// plant:      M(q) q̈ + C(q, q̇) q̇ + G(q) = τ + J(q)ᵀ f_h        (eq. robot_joint; f_h from the plan)
/// controller: τ_k = controller(t_k, q(t_k), q̇(t_k), q_d(t_k), …)  held over [t_k, t_k + h)
/// ```
///
/// `robot` is the nominal model (used for the reference), `plant` the simulated one, perturbed by
/// `settings.payload_kg` and `settings.link_mass_scale`; the controller carries its own model.
/// RK4 at `settings.dt`; the controller runs every `1 / controller_rate_hz` (zero-order hold), or
/// at every RK stage when `settings.continuous` (its internal states then advance once per step,
/// from the signals at the step start). Divergence ends the run early with
/// [`SimStatus::Diverged`]; the samples up to it are kept (all finite).
pub fn run_closed_loop(
    plan: &AnyPlan,
    robot: &RobotModel,
    plant: &RobotModel,
    controller: &mut dyn Controller,
    settings: &SimSettings,
) -> Result<SimResult, SimError> {
    let mut ts = TimeSeries::default();
    let mut r = run_closed_loop_into(plan, robot, plant, controller, settings, &mut ts)?;
    ts.n = r.series.n;
    ts.nodes = r.series.nodes;
    ts.n_e = r.series.n_e;
    // From the stored series: exact "second half" also for a run that ended early.
    r.metrics = metrics(
        &ts,
        r.sample_period,
        &r.metrics.controller,
        &r.status,
        r.metrics.sim_time_s,
    );
    r.series = ts;
    Ok(r)
}

/// [`run_closed_loop`] with every controller sample handed to `sink` instead of stored: the
/// returned [`SimResult::series`] is empty (sizes only), and the metrics are accumulated on the way
/// ([`MetricsAcc`], "second half" relative to the planned end). With a streaming sink the memory of
/// a run does not grow with the logged series.
pub fn run_closed_loop_into(
    plan: &AnyPlan,
    robot: &RobotModel,
    plant: &RobotModel,
    controller: &mut dyn Controller,
    settings: &SimSettings,
    sink: &mut dyn SampleSink,
) -> Result<SimResult, SimError> {
    let wall = Instant::now();
    settings.validate()?;
    if !plan.status().is_ok() {
        return Err(SimError::PlanNotConverged {
            status: format!("{:?}", plan.status()),
        });
    }
    let n = robot.dof();
    for (what, found) in [
        ("plant dof", plant.dof()),
        ("controller dof", controller.dof()),
        ("sim.qd0", settings.qd0.len()),
        (
            "sim.q_rest",
            if settings.q_rest.is_empty() {
                n
            } else {
                settings.q_rest.len()
            },
        ),
    ] {
        if found != n {
            return Err(SimError::DimensionMismatch {
                what: what.into(),
                expected: n,
                found,
            });
        }
    }
    if !settings.start_on_reference && settings.q0.len() != n {
        return Err(SimError::DimensionMismatch {
            what: "sim.q0".into(),
            expected: n,
            found: settings.q0.len(),
        });
    }
    let (t0, tf) = plan.horizon();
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
    let m = settings.steps_per_sample();
    let h = m as f64 * dt;
    let plant_model = perturbed_model(plant, settings.payload_kg, &settings.link_mass_scale)?;
    let mut plant = Plant::new(&plant_model);
    // Reference grid: every step (zero-order hold; the force at the RK midpoints is Hermite
    // interpolated from the plan's exact f_h and ḟ_h), or every half step (continuous: the
    // controller needs q_d at every RK stage).
    let per_step = if settings.continuous { 2 } else { 1 };
    let reference = JointTrajectory::build(
        plan,
        robot,
        dt / per_step as f64,
        per_step * steps + 1,
        &ReferenceOptions {
            knot_every: per_step * settings.steps_per_redundancy_knot(),
            ..ReferenceOptions::from_sim(settings)
        },
    )?;
    controller.set_period(h)?;
    controller.reset();
    let nodes = controller.diagnostics().map_or(0, |d| d.theta().len());
    let mut fallback = FallbackErrors::new(n);
    let ne = if settings.human_force {
        reference.n_e
    } else {
        0
    };
    let mut fmid = vec![0.0; reference.n_e];

    let mut s = Rk4 {
        q: if settings.start_on_reference {
            reference.at(0).q_d.to_vec()
        } else {
            settings.q0.clone()
        },
        qd: if settings.start_on_reference {
            reference.at(0).qd_d.to_vec()
        } else {
            settings.qd0.clone()
        },
        qs: vec![0.0; n],
        q0: vec![0.0; n],
        qd0: vec![0.0; n],
        kq: std::array::from_fn(|_| vec![0.0; n]),
        kv: std::array::from_fn(|_| vec![0.0; n]),
        tau: vec![0.0; n],
    };
    let start_mismatch = {
        let mut data = robot.create_data();
        let p = hrc_robot::frame_position(robot, &mut data, &s.q, robot.ee_frame())?;
        let ne = reference.n_e;
        (0..ne)
            .map(|i| (p[i] - reference.x[i]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let ts = TimeSeries {
        n,
        nodes,
        n_e: ne,
        ..Default::default()
    };
    let mut acc = MetricsAcc::new(n, h, ((steps / m) * m) as f64 * dt);
    let mut final_q = vec![0.0; n];
    let mut logged = false;
    let lower: Vec<f64> = plant_model.lower_limits().iter().copied().collect();
    let upper: Vec<f64> = plant_model.upper_limits().iter().copied().collect();
    let mut status = SimStatus::Completed;

    for k in 0..=steps {
        let t = k as f64 * dt;
        let g = per_step * k; // grid index of t
        if k % m == 0 || settings.continuous {
            let info = controller.output(t, &s.q, &s.qd, &reference.at(g), &mut s.tau)?;
            if let Some(i) = s.tau.iter().position(|v| !v.is_finite()) {
                status = SimStatus::Diverged {
                    t,
                    reason: format!("non-finite torque tau[{i}]"),
                };
                break;
            }
            if k % m == 0 {
                let r = reference.at(g);
                let diag = controller.diagnostics();
                let err = match diag {
                    Some(d) => d.errors(),
                    None => fallback.signals(&r, &s.q, &s.qd),
                };
                let (fh, fh_rate): (&[f64], &[f64]) = if ne > 0 {
                    (reference.force(g), reference.force_rate(g))
                } else {
                    (&[], &[])
                };
                let sample = Sample {
                    t,
                    q: &s.q,
                    q_d: r.q_d,
                    dq: &s.qd,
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
                acc.add_sample(&sample);
                sink.push(&sample)?;
                final_q.copy_from_slice(&s.q);
                logged = true;
            }
            if k == steps {
                break;
            }
            if !settings.continuous {
                controller.advance(h);
            }
        }
        // RK4 over [t, t + dt].
        let hdt = 0.5 * dt;
        if per_step == 1 {
            reference.force_mid(k, &mut fmid);
        }
        // Stage velocities are written straight into kq (kq[s] is the velocity at stage s), so the
        // stages copy nothing: stage 0 is evaluated at (q, q̇) themselves.
        if settings.continuous {
            s.q0.copy_from_slice(&s.q);
            s.qd0.copy_from_slice(&s.qd);
        }
        for stage in 0..4 {
            let (c, gi) = match stage {
                0 => (0.0, g),
                1 | 2 => (hdt, g + 1),
                _ => (dt, g + per_step),
            };
            let f: &[f64] = if ne == 0 {
                &[]
            } else if per_step == 1 && (stage == 1 || stage == 2) {
                &fmid
            } else {
                reference.force(gi)
            };
            let (kq_lo, kq_hi) = s.kq.split_at_mut(stage);
            let (kv_lo, kv_hi) = s.kv.split_at_mut(stage);
            if stage == 0 {
                plant.acceleration(&s.q, &s.qd, &s.tau, f, &mut kv_hi[0]);
                continue;
            }
            let (kq_prev, kv_prev) = (&kq_lo[stage - 1], &kv_lo[stage - 1]);
            let qd_prev: &[f64] = if stage == 1 { &s.qd } else { kq_prev };
            let kq_s = &mut kq_hi[0];
            for i in 0..n {
                s.qs[i] = s.q[i] + c * qd_prev[i];
                kq_s[i] = s.qd[i] + c * kv_prev[i];
            }
            if settings.continuous {
                controller.output(t + c, &s.qs, kq_s, &reference.at(gi), &mut s.tau)?;
            }
            plant.acceleration(&s.qs, kq_s, &s.tau, f, &mut kv_hi[0]);
        }
        for i in 0..n {
            s.q[i] += dt / 6.0 * (s.qd[i] + 2.0 * s.kq[1][i] + 2.0 * s.kq[2][i] + s.kq[3][i]);
            s.qd[i] += dt / 6.0 * (s.kv[0][i] + 2.0 * s.kv[1][i] + 2.0 * s.kv[2][i] + s.kv[3][i]);
        }
        if settings.continuous {
            // Advance ∫e, θ̂ with the signals at the step start (explicit Euler / ZOH rule).
            controller.output(t, &s.q0, &s.qd0, &reference.at(g), &mut s.tau)?;
            controller.advance(dt);
        }
        let tn = (k + 1) as f64 * dt;
        if let Some(i) = s.q.iter().chain(&s.qd).position(|v| !v.is_finite()) {
            status = SimStatus::Diverged {
                t: tn,
                reason: format!("non-finite state component {i}"),
            };
            break;
        }
        if settings.stop_on_limits {
            if let Some(i) = (0..n).find(|&i| s.q[i] < lower[i] || s.q[i] > upper[i]) {
                status = SimStatus::Diverged {
                    t: tn,
                    reason: format!(
                        "joint {} at {} rad outside [{}, {}]",
                        i + 1,
                        s.q[i],
                        lower[i],
                        upper[i]
                    ),
                };
                break;
            }
        }
    }
    let metrics = acc.finish(
        controller.name(),
        &status,
        wall.elapsed().as_secs_f64(),
        None,
    );
    Ok(SimResult {
        status,
        series: ts,
        metrics,
        reference: reference.stats,
        start_mismatch,
        plant_closed_form: plant.is_closed_form(),
        sample_period: h,
        final_q: if logged { final_q } else { Vec::new() },
    })
}
