//! Task-space impedance / inverse-dynamics control (project issue #16 item 2), the form of Franka's
//! `cartesian_impedance_example` and of most pHRC papers, on a position task of dimension `NE`
//! (2: the planar `x, y`; 3: the spatial position of the end-effector frame):
//!
//! ```text
//! τ = Jᵀ(K_x (x_ref − x) + D_x (ẋ_ref − ẋ) + Λ (ẍ_ref − J̇q̇) − f_c) + C(q, q̇) q̇ + G(q) + τ_null
//! x = FK(q), ẋ = J q̇                          measured, on the controller's model (m, m/s)
//! Λ = (J M⁻¹ Jᵀ + λ² I)⁻¹                      task-space inertia (kg), damped near singularities
//! τ_null = (I − Jᵀ J̄ᵀ)(−K_n (q − q_rest) − D_n q̇),   J̄ = M⁻¹ Jᵀ Λ   (dynamically consistent)
//! ```
//!
//! With the controller's model equal to the plant's, `λ = 0` and no external force, the closed loop
//! is `Λ ë + D_x ė + K_x e = 0` in the task (`e = x_ref − x`; Khatib 1987, Ott 2008 §3): the
//! `J̇q̇` term (absent from the short form in the issue) makes the linearisation exact, and costs one
//! forward pass ([`hrc_robot::frame_jdot_qdot`]). `f_c` (N) is an optional force compensation: when
//! `ẍ_ref` already contains the measured human force (an admittance reference re-anchored on the
//! measured pose, `hrc-sim`'s `reanchor`), passing `f_c = f_m` keeps the human's force from
//! accelerating the arm a second time (`ẍ = ẍ_ref + Λ⁻¹(f_h − f_c)`).
//!
//! The null-space torque uses the dynamically consistent generalised inverse `J̄ = M⁻¹JᵀΛ` (Khatib
//! 1987): `J M⁻¹ τ_null = J M⁻¹ τ₀ − (J M⁻¹ Jᵀ) Λ J M⁻¹ τ₀ = 0` for `λ = 0`, so the posture
//! torque produces no task acceleration. For `n = NE` (the planar arm) it vanishes.
//!
//! **Damping** (`hrc_robot::dls`): `σ_min` is the smallest singular value of the mass-weighted
//! Jacobian `J M^{−1/2}` (= √ of the smallest eigenvalue of `J M⁻¹ Jᵀ`, units kg^{−1/2}); the
//! damping is `λ² = dls::damping2(σ_min, ε, λ_max)` (kg⁻¹), 0 away from singularities.
//!
//! Allocation-free after [`TaskImpedance::new`]: every algorithm writes into the controller's own
//! `RobotData` and buffers (`J M⁻¹ Jᵀ` in a reused [`InverseTaskInertia`]).

use hrc_robot::{FrameId, InverseTaskInertia, RobotData, RobotModel};
use nalgebra::{DMatrix, DVector, SMatrix, SVector};

use crate::controller::check_len;
use crate::error::{bad, Result};

type V<const NE: usize> = SVector<f64, NE>;
type M<const NE: usize> = SMatrix<f64, NE, NE>;

/// The gains of [`TaskImpedance`] (diagonal task stiffness and damping, scalar null-space gains).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskGains<const NE: usize> {
    /// Task stiffness `K_x = diag(kx)`, N/m.
    pub kx: V<NE>,
    /// Task damping `D_x = diag(dx)`, N·s/m.
    pub dx: V<NE>,
    /// Null-space posture stiffness `K_n`, N·m/rad.
    pub kn: f64,
    /// Null-space damping `D_n`, N·m·s/rad.
    pub dn: f64,
    /// Threshold `ε` of the damping on `σ_min(J M^{−1/2})`, kg^{−1/2} (0: never damped).
    pub singular_threshold: f64,
    /// Largest damping `λ_max`, kg^{−1/2}.
    pub max_damping: f64,
}

/// The task reference of one sample: `x_ref` (m), `ẋ_ref` (m/s), `ẍ_ref` (m/s²), world axes, and
/// the force compensation `f_c` (N; `None` = 0).
#[derive(Debug, Clone, Copy)]
pub struct TaskReference<'a, const NE: usize> {
    /// `x_ref`, m.
    pub x: &'a V<NE>,
    /// `ẋ_ref`, m/s.
    pub xd: &'a V<NE>,
    /// `ẍ_ref`, m/s².
    pub xdd: &'a V<NE>,
    /// `f_c`, N.
    pub force: Option<&'a V<NE>>,
}

/// What one [`TaskImpedance::output`] computed besides the torque.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskStep<const NE: usize> {
    /// Measured `x = FK(q)`, m.
    pub x: V<NE>,
    /// Measured `ẋ = J q̇`, m/s.
    pub xd: V<NE>,
    /// Task-space inertia `Λ` used, kg.
    pub lambda: M<NE>,
    /// Damping `λ²` added to `J M⁻¹ Jᵀ`, kg⁻¹ (0 away from singularities).
    pub damping2: f64,
}

/// The task-space impedance / inverse-dynamics law of the module documentation for the
/// end-effector frame of the controller's `model` (which may differ from the plant).
#[derive(Debug, Clone)]
pub struct TaskImpedance<const NE: usize> {
    model: RobotModel,
    data: RobotData,
    frame: FrameId,
    gains: TaskGains<NE>,
    q_rest: DVector<f64>,
    /// `Jᵀ` (n×NE).
    jt: DMatrix<f64>,
    /// `J M⁻¹ Jᵀ` with its buffers (the Cholesky factor of `M` and `L⁻¹ Jᵀ`).
    inv_lambda: InverseTaskInertia,
    /// `τ₀ = −K_n(q − q_rest) − D_n q̇`.
    tau0: DVector<f64>,
}

fn check_gain(what: &str, v: f64, unit: &str) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(bad(what, v, format!("a finite value >= 0 {unit}")))
    }
}

/// The smallest eigenvalue of a symmetric `NE×NE` matrix, `NE ∈ 1..=3` (2: the closed form of
/// `hrc_robot::min_singular_value2`, which equals it for a positive semi-definite matrix).
fn min_eigenvalue<const NE: usize>(m: &M<NE>) -> f64 {
    match NE {
        1 => m[(0, 0)],
        2 => hrc_robot::min_singular_value2(&nalgebra::Matrix2::from_fn(|i, j| m[(i, j)])),
        _ => nalgebra::Matrix3::from_fn(|i, j| m[(i, j)])
            .symmetric_eigenvalues()
            .min(),
    }
}

impl<const NE: usize> TaskGains<NE> {
    /// Checks every gain (finite, ≥ 0); the error names it (`kx[i]`, `dx[i]`, `kn`, …).
    pub fn validate(&self) -> Result<()> {
        for i in 0..NE {
            check_gain(&format!("kx[{i}]"), self.kx[i], "(N/m)")?;
            check_gain(&format!("dx[{i}]"), self.dx[i], "(N·s/m)")?;
        }
        check_gain("kn", self.kn, "(N·m/rad)")?;
        check_gain("dn", self.dn, "(N·m·s/rad)")?;
        check_gain("singular_threshold", self.singular_threshold, "(kg^-1/2)")?;
        check_gain("max_damping", self.max_damping, "(kg^-1/2)")
    }
}

impl<const NE: usize> TaskImpedance<NE> {
    /// The law for the end-effector frame of `model` with `gains` and the null-space rest posture
    /// `q_rest` (rad, length n). Errors: a gain out of range (named), a wrong `q_rest` length, or
    /// `NE` outside `1..=3`.
    pub fn new(model: &RobotModel, gains: TaskGains<NE>, q_rest: &[f64]) -> Result<Self> {
        gains.validate()?;
        let n = model.dof();
        check_len("q_rest", q_rest.len(), n)?;
        if !(1..=3).contains(&NE) {
            return Err(bad("n_e", NE, "a position task dimension in 1..=3"));
        }
        Ok(Self {
            model: model.clone(),
            data: model.create_data(),
            frame: model.ee_frame(),
            gains,
            q_rest: DVector::from_column_slice(q_rest),
            jt: DMatrix::zeros(n, NE),
            inv_lambda: InverseTaskInertia::new(model, model.ee_frame(), NE)?,
            tau0: DVector::zeros(n),
        })
    }

    /// Number of joints n.
    pub fn dof(&self) -> usize {
        self.model.dof()
    }

    /// The gains in use.
    pub fn gains(&self) -> &TaskGains<NE> {
        &self.gains
    }

    /// Computes `τ` (N·m, written to `tau_out`, length n) for the measured `q` (rad), `q̇` (rad/s)
    /// and the task reference `r`. Stateless: there is nothing to advance.
    ///
    /// # Errors
    /// [`crate::ControlError::DimensionMismatch`] for a slice whose length is not n;
    /// [`crate::ControlError::Robot`] when the model rejects `q` (a non-finite entry) or the mass
    /// matrix is not positive definite.
    pub fn output(
        &mut self,
        q: &[f64],
        dq: &[f64],
        r: &TaskReference<'_, NE>,
        tau_out: &mut [f64],
    ) -> Result<TaskStep<NE>> {
        let n = self.dof();
        check_len("q", q.len(), n)?;
        check_len("dq", dq.len(), n)?;
        check_len("tau_out", tau_out.len(), n)?;
        let (x, xd, lambda, damping2) = self.task_terms(q, dq)?;
        let g = &self.gains;
        let jdot_dq =
            hrc_robot::frame_jdot_qdot(&self.model, &mut self.data, q, dq, self.frame)?.lin;
        let mut f = g.kx.component_mul(&(r.x - x)) + g.dx.component_mul(&(r.xd - xd));
        let mut a = *r.xdd;
        for i in 0..NE {
            a[i] -= jdot_dq[i];
        }
        f += lambda * a;
        if let Some(fc) = r.force {
            f -= fc;
        }
        // τ₀ and its task-space image J M⁻¹ τ₀ = (M⁻¹Jᵀ)ᵀ τ₀ (M symmetric).
        for i in 0..n {
            self.tau0[i] = -g.kn * (q[i] - self.q_rest[i]) - g.dn * dq[i];
        }
        let image = self.inv_lambda.task_image(self.tau0.as_slice())?;
        let w = V::<NE>::from_fn(|c, _| image[c]);
        // τ = Jᵀ(f − Λ J M⁻¹ τ₀) + τ₀ + C q̇ + G.
        let f = f - lambda * w;
        let h = hrc_robot::nonlinear_effects(&self.model, &mut self.data, q, dq)?;
        for i in 0..n {
            let mut s = self.tau0[i] + h[i];
            for c in 0..NE {
                s += self.jt[(i, c)] * f[c];
            }
            tau_out[i] = s;
        }
        Ok(TaskStep {
            x,
            xd,
            lambda,
            damping2,
        })
    }

    /// `x`, `ẋ`, `Λ`, `λ²` at `q, q̇`; fills `jt` and `inv_lambda` (one kinematics pass).
    fn task_terms(&mut self, q: &[f64], dq: &[f64]) -> Result<(V<NE>, V<NE>, M<NE>, f64)> {
        let n = self.dof();
        self.inv_lambda.update(&self.model, &mut self.data, q)?;
        let p = self.inv_lambda.position();
        let j = &self.data.jacobian;
        let mut x = V::<NE>::zeros();
        let mut xd = V::<NE>::zeros();
        for c in 0..NE {
            x[c] = p[c];
            for i in 0..n {
                self.jt[(i, c)] = j[(c, i)];
                xd[c] += j[(c, i)] * dq[i];
            }
        }
        let mob = M::<NE>::from_fn(|r, c| self.inv_lambda.matrix()[(r, c)]);
        let mu_min = min_eigenvalue(&mob).max(0.0);
        let g = &self.gains;
        let damping2 = hrc_robot::damping2(mu_min.sqrt(), g.singular_threshold, g.max_damping);
        let lambda = (mob + M::<NE>::identity() * damping2)
            .try_inverse()
            .ok_or_else(|| bad("q", q[0], "a configuration with J M⁻¹ Jᵀ + λ²I invertible"))?;
        Ok((x, xd, lambda, damping2))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn panda() -> (RobotModel, Vec<f64>) {
        let m = hrc_robot::load_robot("panda").unwrap();
        let q = vec![0.1, -0.6, 0.2, -2.0, 0.1, 1.6, 0.7];
        (m, q)
    }

    fn gains<const NE: usize>(kx: f64, dx: f64, kn: f64, dn: f64) -> TaskGains<NE> {
        TaskGains {
            kx: V::<NE>::from_element(kx),
            dx: V::<NE>::from_element(dx),
            kn,
            dn,
            singular_threshold: 0.0,
            max_damping: 0.0,
        }
    }

    fn run<const NE: usize>(
        c: &mut TaskImpedance<NE>,
        q: &[f64],
        dq: &[f64],
        x: &V<NE>,
        xd: &V<NE>,
        xdd: &V<NE>,
    ) -> (Vec<f64>, TaskStep<NE>) {
        let mut tau = vec![0.0; q.len()];
        let r = TaskReference {
            x,
            xd,
            xdd,
            force: None,
        };
        let s = c.output(q, dq, &r, &mut tau).unwrap();
        (tau, s)
    }

    /// The model's terms at `(q, q̇)`, computed independently of the law (hrc-robot's algorithms).
    struct Terms {
        x: DVector<f64>,
        g: DVector<f64>,
        h: DVector<f64>,
        mass: DMatrix<f64>,
        j: DMatrix<f64>,
        jdot_dq: DVector<f64>,
    }

    fn terms(m: &RobotModel, q: &[f64], dq: &[f64], ne: usize) -> Terms {
        let mut d = m.create_data();
        let f = m.ee_frame();
        let p = hrc_robot::frame_position(m, &mut d, q, f).unwrap();
        let a = hrc_robot::frame_jdot_qdot(m, &mut d, q, dq, f).unwrap().lin;
        Terms {
            x: DVector::from_column_slice(&p.as_slice()[..ne]),
            g: hrc_robot::gravity(m, &mut d, q).unwrap().clone(),
            h: hrc_robot::nonlinear_effects(m, &mut d, q, dq)
                .unwrap()
                .clone(),
            mass: hrc_robot::crba(m, &mut d, q).unwrap().clone(),
            j: hrc_robot::frame_task_jacobian(m, &mut d, q, f, ne)
                .unwrap()
                .clone_owned(),
            jdot_dq: DVector::from_column_slice(&a.as_slice()[..ne]),
        }
    }

    fn v3(d: &DVector<f64>) -> V<3> {
        V::<3>::from_column_slice(d.as_slice())
    }

    const DQ: [f64; 7] = [0.3, -0.2, 0.1, 0.4, -0.5, 0.2, 0.6];

    #[test]
    fn at_rest_on_the_reference_the_torque_is_gravity() {
        let (m, q) = panda();
        let mut c = TaskImpedance::<3>::new(&m, gains(1000.0, 80.0, 10.0, 2.0), &q).unwrap();
        let dq = [0.0; 7];
        let k = terms(&m, &q, &dq, 3);
        let (x, z) = (v3(&k.x), V::<3>::zeros());
        let (tau, s) = run(&mut c, &q, &dq, &x, &z, &z);
        for i in 0..7 {
            assert!(
                (tau[i] - k.g[i]).abs() < 1e-9,
                "joint {i}: {} vs {}",
                tau[i],
                k.g[i]
            );
        }
        assert!((s.x - x).norm() < 1e-15 && s.xd.norm() == 0.0 && s.damping2 == 0.0);
    }

    #[test]
    fn a_pure_position_error_gives_jt_kx_e() {
        let (m, q) = panda();
        let mut c = TaskImpedance::<3>::new(&m, gains(700.0, 50.0, 0.0, 0.0), &q).unwrap();
        let dq = [0.0; 7];
        let k = terms(&m, &q, &dq, 3);
        let e = V::<3>::new(0.01, -0.02, 0.005);
        let z = V::<3>::zeros();
        let (tau, _) = run(&mut c, &q, &dq, &(v3(&k.x) + e), &z, &z);
        let want = k.j.transpose() * DVector::from_column_slice((e * 700.0).as_slice());
        for i in 0..7 {
            assert!((tau[i] - k.g[i] - want[i]).abs() < 1e-9, "joint {i}");
        }
    }

    #[test]
    fn the_null_space_torque_produces_no_task_acceleration() {
        let (m, q) = panda();
        let q_rest = vec![0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
        let mut c = TaskImpedance::<3>::new(&m, gains(0.0, 0.0, 10.0, 2.0), &q_rest).unwrap();
        let z = V::<3>::zeros();
        let (tau, _) = run(&mut c, &q, &DQ, &z, &z, &z);
        let k = terms(&m, &q, &DQ, 3);
        // With zero task gains and ẍ_ref = 0, τ − h = Jᵀ(−Λ J̇q̇) + τ_null: the task acceleration
        // ẍ = J M⁻¹(τ − h) + J̇q̇ must be 0, i.e. τ_null adds none.
        let null = DVector::from_column_slice(&tau) - &k.h;
        let acc = &k.j * k.mass.clone().cholesky().unwrap().solve(&null) + &k.jdot_dq;
        // The posture torque itself is not small (it is what moves the elbow).
        let tau0: DVector<f64> =
            DVector::from_iterator(7, (0..7).map(|i| -10.0 * (q[i] - q_rest[i]) - 2.0 * DQ[i]));
        assert!(null.norm() > 1.0, "{}", null.norm());
        assert!(acc.norm() < 1e-12 * tau0.norm(), "J M⁻¹ τ_null = {acc}");
        // And it is the projected posture torque: τ − h = Jᵀ(−Λ J̇q̇) + (I − Jᵀ Λ J M⁻¹) τ₀.
        let minv = k.mass.clone().try_inverse().unwrap();
        let lam = (&k.j * &minv * k.j.transpose()).try_inverse().unwrap();
        let p = DMatrix::<f64>::identity(7, 7) - k.j.transpose() * &lam * &k.j * &minv;
        let want = k.j.transpose() * (-(&lam * &k.jdot_dq)) + p * &tau0;
        assert!((&null - &want).norm() < 1e-9, "{}", (&null - &want).norm());
    }

    #[test]
    fn smallest_eigenvalue_for_one_two_and_three_axes() {
        assert_eq!(min_eigenvalue(&M::<1>::new(0.5)), 0.5);
        let m2 = M::<2>::new(2.0, 1.0, 1.0, 2.0);
        assert!((min_eigenvalue(&m2) - 1.0).abs() < 1e-12);
        let m3 = M::<3>::from_diagonal(&V::<3>::new(3.0, 0.25, 2.0));
        assert!((min_eigenvalue(&m3) - 0.25).abs() < 1e-12);
    }

    #[test]
    fn with_an_exact_model_the_task_acceleration_follows_the_law() {
        // ẍ = J q̈ + J̇q̇ with q̈ = M⁻¹(τ − C q̇ − G) must equal ẍ_ref + Λ⁻¹(K_x e + D_x ė).
        let (m, q) = panda();
        let mut c = TaskImpedance::<3>::new(&m, gains(400.0, 30.0, 5.0, 1.0), &q).unwrap();
        let k = terms(&m, &q, &DQ, 3);
        let x = v3(&k.x) + V::<3>::new(0.01, 0.0, -0.01);
        let (xd, xdd) = (V::<3>::new(0.1, 0.2, 0.0), V::<3>::new(1.0, -0.5, 0.3));
        let (tau, s) = run(&mut c, &q, &DQ, &x, &xd, &xdd);
        let mut data = m.create_data();
        let ddq = hrc_robot::aba(&m, &mut data, &q, &DQ, &tau)
            .unwrap()
            .clone();
        let acc = &k.j * ddq + &k.jdot_dq;
        let f = (x - s.x) * 400.0 + (xd - s.xd) * 30.0;
        let want = xdd + s.lambda.try_inverse().unwrap() * f;
        for a in 0..3 {
            assert!((acc[a] - want[a]).abs() < 1e-8, "axis {a}");
        }
    }

    #[test]
    fn planar_arm_has_no_null_space_and_the_force_compensation_is_jt_f() {
        let m = hrc_robot::load_robot("planar2").unwrap();
        let mut c = TaskImpedance::<2>::new(&m, gains(0.0, 0.0, 50.0, 5.0), &[0.4, 1.2]).unwrap();
        let (q, dq) = ([0.9, 1.0], [0.5, -0.3]);
        let z = V::<2>::zeros();
        let fc = V::<2>::new(3.0, -2.0);
        let mut tau = [0.0; 2];
        let r = TaskReference {
            x: &z,
            xd: &z,
            xdd: &z,
            force: Some(&fc),
        };
        c.output(&q, &dq, &r, &mut tau).unwrap();
        let k = terms(&m, &q, &dq, 2);
        let lam = (&k.j * k.mass.try_inverse().unwrap() * k.j.transpose())
            .try_inverse()
            .unwrap();
        // Zero gains on the task, posture torque projected out entirely (n = n_e):
        // τ = Jᵀ(−Λ J̇q̇ − f_c) + h.
        let f = -(&lam * &k.jdot_dq) - DVector::from_column_slice(fc.as_slice());
        let want = k.j.transpose() * f + &k.h;
        for i in 0..2 {
            assert!(
                (tau[i] - want[i]).abs() < 1e-9,
                "joint {i}: {} vs {}",
                tau[i],
                want[i]
            );
        }
    }

    #[test]
    fn damping_turns_on_near_a_singularity_only() {
        let m = hrc_robot::load_robot("planar2").unwrap();
        let mut g = gains::<2>(100.0, 10.0, 0.0, 0.0);
        g.singular_threshold = 0.2;
        g.max_damping = 0.3;
        let mut c = TaskImpedance::<2>::new(&m, g, &[0.0, 0.0]).unwrap();
        let z = V::<2>::zeros();
        let (_, bent) = run(&mut c, &[0.3, 1.5], &[0.0, 0.0], &z, &z, &z);
        let (_, straight) = run(&mut c, &[0.3, 1e-4], &[0.0, 0.0], &z, &z, &z);
        assert_eq!(bent.damping2, 0.0);
        assert!(
            (straight.damping2 - 0.09).abs() < 1e-6,
            "{}",
            straight.damping2
        );
        assert!(straight.lambda.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn bad_input_is_an_error_naming_it() {
        let (m, q) = panda();
        let mut g = gains::<3>(1.0, 1.0, 1.0, 1.0);
        g.dx[1] = -1.0;
        let e = TaskImpedance::<3>::new(&m, g, &q).unwrap_err().to_string();
        assert!(e.contains("dx[1]") && e.contains("-1"), "{e}");
        g.dx[1] = 1.0;
        g.kn = f64::NAN;
        let e = TaskImpedance::<3>::new(&m, g, &q).unwrap_err().to_string();
        assert!(e.contains("kn"), "{e}");
        g.kn = 1.0;
        let e = TaskImpedance::<3>::new(&m, g, &q[..3])
            .unwrap_err()
            .to_string();
        assert!(e.contains("q_rest"), "{e}");
        let mut c = TaskImpedance::<3>::new(&m, g, &q).unwrap();
        let z = V::<3>::zeros();
        let r = TaskReference {
            x: &z,
            xd: &z,
            xdd: &z,
            force: None,
        };
        let mut tau = [0.0; 7];
        let e = c.output(&q[..6], &q, &r, &mut tau).unwrap_err().to_string();
        assert!(e.contains("`q`"), "{e}");
        let e = c.output(&q, &q, &r, &mut tau[..3]).unwrap_err().to_string();
        assert!(e.contains("tau_out"), "{e}");
        assert_eq!(c.dof(), 7);
        assert_eq!(c.gains().kn, 1.0);
    }
}
