//! Checked settings of the online controller: the scenario's `[online]` and `[phases]` sections
//! (the simulated human's `[human_agent]` is `hrc-sim`'s). Every field documents its meaning, unit and default; `validate()` names the field.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::error::{bad, OnlineError};
use crate::replan::ReplanMode;

fn finite_pos(what: &str, v: f64, unit: &str) -> Result<(), OnlineError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(bad(what, format!("a finite value > 0 {unit}"), v))
    }
}

fn finite_nonneg(what: &str, v: f64, unit: &str) -> Result<(), OnlineError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(bad(what, format!("a finite value >= 0 {unit}"), v))
    }
}

/// Randomization ranges of `hrc_sweep::sweep_scenario` (`[online.sweep]`). Each run draws every quantity
/// uniformly from its range with its own generator seeded from `(seed, run index)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SweepSettings {
    /// Range of the time at which the human changes intent, s; an explicit range must lie inside
    /// `[task.t0, task.tf)` ([`SweepSettings::check_horizon`]). Default (`None`): the middle third of
    /// the task's own horizon, [`SweepSettings::intent_time_range`] (docs/ONLINE.md §7.1).
    #[schemars(inner(range(min = 0)))]
    pub intent_time: Option<[f64; 2]>,
    /// Range of the magnitude of the intent shift, m (direction uniform on the circle, or on the sphere
    /// for a 3-D task). Default `[0, 0.25]`.
    #[schemars(inner(range(min = 0)))]
    pub intent_shift: [f64; 2],
    /// Range of the force-sensor noise standard deviation, N. Default `[0, 1]`.
    #[schemars(inner(range(min = 0)))]
    pub noise_std: [f64; 2],
    /// Range of the human's/sensor's reaction delay, s. Default `[0, 0.02]`.
    #[schemars(inner(range(min = 0, max = 1)))]
    pub delay: [f64; 2],
    /// Range of the plant's mass scale (links and payload; the controller keeps the nominal model).
    /// Default `[0.7, 1.3]` (±30 %).
    #[schemars(inner(range(min = 1e-6)))]
    pub mass_scale: [f64; 2],
}

impl Default for SweepSettings {
    fn default() -> Self {
        Self {
            intent_time: None,
            intent_shift: [0.0, 0.25],
            noise_std: [0.0, 1.0],
            delay: [0.0, 0.02],
            mass_scale: [0.7, 1.3],
        }
    }
}

impl SweepSettings {
    /// Checks every range (`lo ≤ hi`, finite, physically meaningful).
    pub fn validate(&self) -> Result<(), OnlineError> {
        let time = self
            .intent_time
            .map(|r| ("online.sweep.intent_time", r, 0.0));
        let ranges = time.into_iter().chain([
            ("online.sweep.intent_shift", self.intent_shift, 0.0),
            ("online.sweep.noise_std", self.noise_std, 0.0),
            ("online.sweep.delay", self.delay, 0.0),
            ("online.sweep.mass_scale", self.mass_scale, 1e-6),
        ]);
        for (what, [lo, hi], min) in ranges {
            if !(lo.is_finite() && hi.is_finite() && lo >= min && lo <= hi) {
                return Err(bad(
                    what,
                    format!("a range [lo, hi] with {min} <= lo <= hi, finite"),
                    format!("[{lo}, {hi}]"),
                ));
            }
        }
        if self.delay[1] > 1.0 {
            return Err(bad(
                "online.sweep.delay",
                "a delay of at most 1 s",
                self.delay[1],
            ));
        }
        Ok(())
    }

    /// The range of the intent-change time for the task horizon `[t0, tf]`, s: the explicit
    /// `intent_time`, or by default the middle third
    ///
    /// ```text
    /// [t0 + (tf − t0)/3,  t0 + 2 (tf − t0)/3]
    /// ```
    ///
    /// so that the change happens in the middle of the task whatever its length, and at least a third
    /// of the horizon remains for the observer, the re-sweeps and the final approach (a fixed range
    /// fits one horizon only: the former `[2, 5]` s default left the 4 s hand-overs entirely).
    pub fn intent_time_range(&self, t0: f64, tf: f64) -> [f64; 2] {
        self.intent_time.unwrap_or_else(|| {
            let third = (tf - t0) / 3.0;
            [t0 + third, t0 + 2.0 * third]
        })
    }

    /// Checks an explicit intent-change range against the task horizon: `t0 ≤ lo ≤ hi < tf` (s). A
    /// change at or after `tf` is never seen, and one too close to `tf` cannot be reached by any
    /// controller, so the range is a deliberate scenario choice (docs/ONLINE.md §7.1). The default
    /// (the middle third, [`SweepSettings::intent_time_range`]) is always inside.
    pub fn check_horizon(&self, t0: f64, tf: f64) -> Result<(), OnlineError> {
        let [lo, hi] = self.intent_time_range(t0, tf);
        if lo < t0 || hi >= tf {
            return Err(bad(
                "online.sweep.intent_time",
                format!("a range inside the task horizon, {t0} <= lo <= hi < task.tf = {tf} s"),
                format!("[{lo}, {hi}]"),
            ));
        }
        Ok(())
    }
}

/// The inner loop of the online stage (`online.inner_loop`), docs/ONLINE.md §1 and §7.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum InnerLoop {
    /// Joint reference (planar IK or redundancy resolution) tracked by the `[controller]` joint law
    /// (the neuro-adaptive PID in the scenarios). Default.
    #[default]
    JointPid,
    /// The task-space impedance / inverse-dynamics law [`hrc_control::TaskImpedance`] on the
    /// measured pose, `τ = Jᵀ(K_x(x_ref − x) + D_x(ẋ_ref − ẋ) + Λ(ẍ_ref − J̇q̇) − f_c) + Cq̇ + G +
    /// τ_null`, with the gains `task_kx`, `task_dx`, `null_kn`, `null_dn`.
    TaskImpedance,
}

/// The robot side of the online loop (`[online]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct OnlineSettings {
    /// Cut-off of the first-order low-pass filter on the measured force, Hz; 0 = no filter.
    /// Discretized exactly: `y ← y + (1 − e^{−2π f_c dt}) (z − y)`; applied by the controller's
    /// sensor chain. The old name of `online.sensor.cutoff_hz` (writing both is an error). Default 0.
    #[schemars(range(min = 0))]
    pub filter_hz: f64,
    /// Largest rate of change of the commanded torque, N·m/s, per joint; 0 = no limit. Applied to the
    /// controller output: `|τ_k − τ_{k−1}| ≤ rate · dt`. Default 1000 (the Franka's limit).
    #[schemars(range(min = 0))]
    pub torque_rate_limit: f64,
    /// Estimate the human's intended target from the measured force and re-plan (re-sweep) when it
    /// moves. Default true. With false the robot still closes the feedback law on the measured force
    /// but keeps the original goal.
    pub adapt: bool,
    /// Bandwidth `ω_o` of the intent observer, rad/s (both observer poles at `−ω_o`). Default 3.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub observer_bandwidth: f64,
    /// Distance between the estimated target and the current goal above which a re-plan is armed, m.
    /// The arming timer is reset below half of it (hysteresis). Default 0.008.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub replan_threshold: f64,
    /// Unmodelled lag allowed for in the threshold, s: the effective threshold is
    /// `replan_threshold + lag_allowance · ‖ẋ‖` (a reaction delay `d` biases the estimate by `≈ ẋ d`).
    /// Default 0.05.
    #[schemars(range(min = 0))]
    pub lag_allowance: f64,
    /// Time the estimate must stay beyond the threshold before a re-plan, s. Default 0.2.
    #[schemars(range(min = 0))]
    pub confidence_time: f64,
    /// Smallest time between two re-plans, s (rate limit). Default 0.5.
    #[schemars(range(min = 0))]
    pub min_replan_interval: f64,
    /// No re-plan when less than this remains of the horizon, s (the feedback law is singular at
    /// `tf`). Default 0.5.
    #[schemars(range(min = 0))]
    pub min_remaining_horizon: f64,
    /// Largest accepted distance of an estimated target from the scenario's goal, m; farther estimates
    /// are not believed (no re-plan). Default 0.5.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub max_goal_shift: f64,
    /// Condition number of the feedback solve above which the planner uses its open-loop input
    /// (`OnlinePlanner::max_condition`). Default 1e5: the law's gain grows without bound as `t → tf` and would amplify sensor noise.
    #[schemars(extend("exclusiveMinimum" = 1))]
    pub feedback_max_condition: f64,
    /// Re-sweep workspace, as a factor of the initial plan's step count: each integration of a
    /// re-sweep may store up to `⌈resweep_capacity · n₀⌉` dense-output steps (`n₀` the initial plan's),
    /// reserved at creation, so that a re-sweep allocates nothing; a re-sweep that needs more is not
    /// used (the old plan is kept, `failed_replans`). At least 1. Default 2.
    #[schemars(range(min = 1, max = 100))]
    pub resweep_capacity: f64,
    /// Duration of the feed-forward blend after a re-sweep, s: the planner input `u` of the
    /// reference acceleration starts from the last one and fades into the new plan's with the quintic
    /// smoothstep (`OnlinePlanner::resweep_blend_s`), so that the reference acceleration, and with
    /// inverse-dynamics feed-forward the torque, does not jump at a re-sweep (the reference position
    /// and velocity follow the new plan at once). 0 = no blend. Default 0.05.
    #[schemars(range(min = 0, max = 1))]
    pub replan_blend: f64,
    /// How a re-plan runs: `"time_sliced"` (default), `"in_tick"` or `"background"` (docs/ONLINE.md §3.2).
    pub replan_mode: ReplanMode,
    /// With `replan_mode = "background"`: how often the worker looks for a re-sweep, s, so that the
    /// deciding tick makes no system call; a re-sweep then starts up to one period after the
    /// decision. 0 = the deciding tick wakes the worker (one futex wake). Else 1e-5 to 0.1 (a
    /// shorter period would make the worker spin). Default 0.0005 (docs/ONLINE.md §3.2).
    #[schemars(range(min = 0, max = 0.1))]
    pub background_poll_period: f64,
    /// Work of a time-sliced re-sweep per tick, in Riccati trial steps (a costate step counts 1/5),
    /// at least 1. Default: `⌈4 · (9 / (3 n_e))³⌉`, 4 for `n_e = 3` and 14 for `n_e = 2` (§3.2).
    #[schemars(range(min = 1))]
    pub resweep_slice_steps: Option<usize>,
    /// A run succeeds when the final end-effector position is within this distance of the human's final
    /// target, m. Default 0.01.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub success_tolerance: f64,
    /// A run whose true interaction force exceeds this norm fails with `excess_force`, N. Default 150.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub force_limit: f64,
    /// Randomization of `hrc_sweep::sweep_scenario`.
    pub sweep: SweepSettings,
    /// The inner loop: `"joint_pid"` (default) or `"task_impedance"`.
    pub inner_loop: InnerLoop,
    /// Re-anchor the planner's position and velocity on the measured `x = FK(q)`, `ẋ = J q̇` every
    /// tick (docs/ONLINE.md §1); the task-space law then realizes the planner's acceleration, with
    /// the unmodelled task force estimated (`disturbance_hz`) and compensated. Default: true with `task_impedance`; `true`
    /// with `joint_pid` is an error (a joint PID would see one tick of motion as its error).
    pub reanchor: Option<bool>,
    /// Task stiffness `K_x` of `task_impedance`, N/m: 1 value (all axes) or `n_e`. Default 1000.
    #[schemars(inner(range(min = 0)))]
    pub task_kx: Vec<f64>,
    /// Task damping `D_x` of `task_impedance`, N·s/m: 1 value or `n_e`. Default 100.
    #[schemars(inner(range(min = 0)))]
    pub task_dx: Vec<f64>,
    /// Null-space posture stiffness `K_n` toward `reference.q_rest` (or `sim.q0`), N·m/rad. Default 10.
    #[schemars(range(min = 0))]
    pub null_kn: f64,
    /// Null-space damping `D_n`, N·m·s/rad. Default 1.
    #[schemars(range(min = 0))]
    pub null_dn: f64,
    /// Damping threshold `ε` on `σ_min(J M^{−1/2})` of the task inertia `Λ`, kg^{−1/2}. Default 0.05.
    #[schemars(range(min = 0))]
    pub task_singular_threshold: f64,
    /// Largest damping `λ_max` of `Λ = (J M⁻¹ Jᵀ + λ²I)⁻¹`, kg^{−1/2}. Default 0.05.
    #[schemars(range(min = 0))]
    pub task_max_damping: f64,
    /// Bandwidth of the task-force disturbance observer of the re-anchored loop, Hz; 0 = off
    /// (docs/ONLINE.md §1). Default 5.
    #[schemars(range(min = 0))]
    pub disturbance_hz: f64,
    /// `[online.sensor]`: frame, sign, tare, tool weight and low-pass of the measured wrench
    /// (docs/SENSORS.md).
    pub sensor: crate::sensor::SensorSettings,
}

impl Default for OnlineSettings {
    fn default() -> Self {
        Self {
            filter_hz: 0.0,
            torque_rate_limit: 1000.0,
            adapt: true,
            observer_bandwidth: 3.0,
            replan_threshold: 0.008,
            lag_allowance: 0.05,
            confidence_time: 0.2,
            min_replan_interval: 0.5,
            min_remaining_horizon: 0.5,
            max_goal_shift: 0.5,
            feedback_max_condition: 1e5,
            resweep_capacity: 2.0,
            replan_blend: 0.05,
            replan_mode: ReplanMode::TimeSliced,
            background_poll_period: crate::replan::DEFAULT_BACKGROUND_POLL_PERIOD,
            resweep_slice_steps: None,
            success_tolerance: 0.01,
            force_limit: 150.0,
            sweep: SweepSettings::default(),
            inner_loop: InnerLoop::JointPid,
            reanchor: None,
            task_kx: vec![1000.0],
            task_dx: vec![100.0],
            null_kn: 10.0,
            null_dn: 1.0,
            task_singular_threshold: 0.05,
            task_max_damping: 0.05,
            disturbance_hz: 5.0,
            sensor: crate::sensor::SensorSettings::default(),
        }
    }
}

impl OnlineSettings {
    /// Checks every field; the error names it (`online.filter_hz`, …).
    pub fn validate(&self) -> Result<(), OnlineError> {
        finite_nonneg("online.filter_hz", self.filter_hz, "Hz")?;
        finite_nonneg("online.torque_rate_limit", self.torque_rate_limit, "N·m/s")?;
        finite_pos(
            "online.observer_bandwidth",
            self.observer_bandwidth,
            "rad/s",
        )?;
        finite_pos("online.replan_threshold", self.replan_threshold, "m")?;
        finite_nonneg("online.lag_allowance", self.lag_allowance, "s")?;
        finite_nonneg("online.confidence_time", self.confidence_time, "s")?;
        finite_nonneg("online.min_replan_interval", self.min_replan_interval, "s")?;
        finite_nonneg(
            "online.min_remaining_horizon",
            self.min_remaining_horizon,
            "s",
        )?;
        finite_pos("online.max_goal_shift", self.max_goal_shift, "m")?;
        if !(self.feedback_max_condition > 1.0 && self.feedback_max_condition.is_finite()) {
            return Err(bad(
                "online.feedback_max_condition",
                "a finite number > 1",
                self.feedback_max_condition,
            ));
        }
        if !(self.replan_blend.is_finite() && (0.0..=1.0).contains(&self.replan_blend)) {
            return Err(bad(
                "online.replan_blend",
                "a duration in [0, 1] s",
                self.replan_blend,
            ));
        }
        if !(self.resweep_capacity >= 1.0 && self.resweep_capacity <= 100.0) {
            return Err(bad(
                "online.resweep_capacity",
                "a factor in [1, 100]",
                self.resweep_capacity,
            ));
        }
        let p = self.background_poll_period;
        if !(p == 0.0 || (1e-5..=0.1).contains(&p)) {
            return Err(bad(
                "online.background_poll_period",
                "0 (the deciding tick wakes the worker) or a period in [1e-5, 0.1] s",
                p,
            ));
        }
        if self.resweep_slice_steps == Some(0) {
            return Err(bad("online.resweep_slice_steps", "an integer >= 1", 0));
        }
        finite_pos("online.success_tolerance", self.success_tolerance, "m")?;
        finite_pos("online.force_limit", self.force_limit, "N")?;
        self.sensor.validate()?;
        self.sweep.validate()
    }

    /// The cut-off of the one force filter, Hz: `online.sensor.cutoff_hz`, or its old name
    /// `online.filter_hz` when that is 0.
    pub fn force_cutoff_hz(&self) -> f64 {
        if self.sensor.cutoff_hz > 0.0 {
            self.sensor.cutoff_hz
        } else {
            self.filter_hz
        }
    }

    /// Whether the planner is re-anchored on the measured pose (`reanchor`, default per
    /// `inner_loop`).
    pub fn reanchored(&self) -> bool {
        self.reanchor
            .unwrap_or(self.inner_loop == InnerLoop::TaskImpedance)
    }

    /// Checks the inner-loop keys against the task dimension `n_e`; the error names the key.
    pub fn validate_inner_loop(&self, n_e: usize) -> Result<(), OnlineError> {
        if self.reanchor == Some(true) && self.inner_loop == InnerLoop::JointPid {
            return Err(bad(
                "online.reanchor",
                "false with online.inner_loop = \"joint_pid\" (re-anchoring needs \"task_impedance\")",
                "true",
            ));
        }
        for (key, v, unit) in [
            ("online.task_kx", &self.task_kx, "N/m"),
            ("online.task_dx", &self.task_dx, "N·s/m"),
        ] {
            if v.len() != 1 && v.len() != n_e {
                return Err(OnlineError::DimensionMismatch {
                    what: format!("{key} (1 or n_e entries)"),
                    expected: n_e,
                    found: v.len(),
                });
            }
            for (i, x) in v.iter().enumerate() {
                finite_nonneg(&format!("{key}[{i}]"), *x, unit)?;
            }
        }
        finite_nonneg("online.null_kn", self.null_kn, "N·m/rad")?;
        finite_nonneg("online.null_dn", self.null_dn, "N·m·s/rad")?;
        finite_nonneg(
            "online.task_singular_threshold",
            self.task_singular_threshold,
            "kg^-1/2",
        )?;
        finite_nonneg("online.task_max_damping", self.task_max_damping, "kg^-1/2")?;
        finite_nonneg("online.disturbance_hz", self.disturbance_hz, "Hz")
    }
}

/// One task phase: the robot impedance and the human gains (diagonals, one entry per task axis, or one
/// entry for all axes).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Phase {
    /// Name, e.g. `approach`, `transport`, `placement`.
    pub name: String,
    /// Start time of the phase, s (the first phase starts at the task start whatever is given).
    pub start: f64,
    /// Apparent mass `M_imp`, kg.
    #[schemars(transform = hrc_control::positive_items, length(min = 1))]
    pub m_imp: Vec<f64>,
    /// Damping `B_imp`, N·s/m.
    #[schemars(inner(range(min = 0)), length(min = 1))]
    pub b_imp: Vec<f64>,
    /// Stiffness `K_imp` toward the current goal, N/m. Default 0.
    #[serde(default)]
    #[schemars(inner(range(min = 0)))]
    pub k_imp: Vec<f64>,
    /// Human force time constant gain `K_d`, s.
    #[schemars(transform = hrc_control::positive_items, length(min = 1))]
    pub kd: Vec<f64>,
    /// Human `K_p`, dimensionless.
    #[schemars(inner(range(min = 0)), length(min = 1))]
    pub kp: Vec<f64>,
    /// Human stiffness toward the intended target `k_h`, N/m (the planner's `k_e = −k_h`).
    #[schemars(transform = hrc_control::positive_items, length(min = 1))]
    pub kh: Vec<f64>,
}

/// Task phases with time-varying impedance (`[phases]`). Parameters change from one phase to the next
/// over a window of `blend` seconds centred on the phase start, with the quintic smoothstep
/// `σ(s) = 6s⁵ − 15s⁴ + 10s³` (C²: no jump in the commanded torque). Empty `phase` = the scenario's
/// `[impedance]` and `[human]` as they are.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct PhaseSettings {
    /// Blend window, s. Default 0.5. Must be shorter than every phase.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub blend: f64,
    /// The phases, in order of `start`.
    pub phase: Vec<Phase>,
}

impl Default for PhaseSettings {
    fn default() -> Self {
        Self {
            blend: 0.5,
            phase: Vec::new(),
        }
    }
}

impl PhaseSettings {
    /// Checks every phase against the task dimension and the horizon `[t0, tf]`.
    pub fn validate(&self, n_e: usize, t0: f64, tf: f64) -> Result<(), OnlineError> {
        finite_pos("phases.blend", self.blend, "s")?;
        let mut prev = f64::NEG_INFINITY;
        for (i, p) in self.phase.iter().enumerate() {
            let start = if i == 0 { t0 } else { p.start };
            if !start.is_finite() {
                return Err(bad(
                    format!("phases.phase[{i}].start"),
                    "a finite time (s)",
                    p.start,
                ));
            }
            if i > 0 && start - prev <= self.blend {
                return Err(bad(
                    format!("phases.phase[{i}].start"),
                    format!("a start more than phases.blend = {} s after the previous phase's ({prev} s)", self.blend),
                    start,
                ));
            }
            if i > 0 && start >= tf {
                return Err(bad(
                    format!("phases.phase[{i}].start"),
                    format!("a start before task.tf = {tf} s"),
                    start,
                ));
            }
            prev = start;
            for (key, v, strict) in [
                ("m_imp", &p.m_imp, true),
                ("b_imp", &p.b_imp, false),
                ("k_imp", &p.k_imp, false),
                ("kd", &p.kd, true),
                ("kp", &p.kp, false),
                ("kh", &p.kh, false),
            ] {
                let what = format!("phases.phase[{i}].{key}");
                if key == "k_imp" && v.is_empty() {
                    continue;
                }
                if v.len() != 1 && v.len() != n_e {
                    return Err(OnlineError::DimensionMismatch {
                        what: format!("{what} (1 or n_e entries)"),
                        expected: n_e,
                        found: v.len(),
                    });
                }
                for (j, x) in v.iter().enumerate() {
                    let ok = x.is_finite() && if strict { *x > 0.0 } else { *x >= 0.0 };
                    if !ok {
                        return Err(bad(
                            format!("{what}[{j}]"),
                            if strict {
                                "a finite value > 0"
                            } else {
                                "a finite value >= 0"
                            },
                            x,
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}
