//! Kinematics and dynamics algorithms (Featherstone / Pinocchio), all allocation-free.
//!
//! Every function takes the immutable [`RobotModel`], the [`RobotData`] created from it, and
//! slices of length `n` (`q` in rad or m, `q̇` in rad/s or m/s, `q̈` in rad/s² or m/s², `τ` in
//! N·m or N). Sizes and finiteness are checked once here, at the public boundary; a wrong size
//! gives [`RobotError::DimensionMismatch`] naming the argument. The dynamics are the paper's
//! `robot_joint` equation `M(q) q̈ + C(q, q̇) q̇ + G(q) = τ + Jᵀ f_h`.

use nalgebra::{DMatrix, DVector, Vector3};

use crate::data::RobotData;
use crate::error::{check_len, check_lens, Result, RobotError};
use crate::model::{FrameId, JointCache, JointKind, RobotModel, NO_PARENT};
use crate::spatial::{Force, Motion, Se3, Sym6};
use crate::trig::ANGLE_LANES;

mod kinematics;
mod rnea;
mod simd;

/// [`check_data`] and the length of `q`: the checks of every entry point that takes one
/// configuration.
pub(crate) fn check_q(model: &RobotModel, data: &RobotData, q: &[f64]) -> Result<()> {
    check_data(model, data)?;
    check_len("q", q, model.dof())
}

pub(crate) fn check_data(model: &RobotModel, data: &RobotData) -> Result<()> {
    if data.n != model.dof() {
        return Err(RobotError::DimensionMismatch {
            what: "data (RobotData from another model)",
            expected: model.dof(),
            found: data.n,
        });
    }
    Ok(())
}

pub(crate) use kinematics::{
    check_task_dim, jacobian_after_fk, jacobian_column, jacobian_pass, position_jacobian_cols,
    position_jacobian_cols_after_fk,
};
pub use kinematics::{
    forward_kinematics, frame_jacobian, frame_jdot_qdot, frame_placement, frame_position,
    frame_position_jacobian_into, frame_task_jacobian,
};

/// The joints' `(sin q, cos q)` for the forward passes, all computed before the pass,
/// [`ANGLE_LANES`] joints at a time ([`crate::trig::sin_cos_lanes`], vectorized in the dispatched
/// copies; the groups are independent, so their latencies overlap) into `RobotData`'s
/// `sin`/`cos` groups. The same bits as [`JointCache::transform`]'s own [`JointCache::angle`].
struct Angles<'a> {
    cache: &'a [JointCache],
    q: &'a [f64],
    sin: &'a [[f64; ANGLE_LANES]],
    cos: &'a [[f64; ANGLE_LANES]],
}

impl<'a> Angles<'a> {
    /// For the joints of `cache` at `q` (the same length), with `sin`, `cos` holding at least
    /// `q.len()` lanes.
    #[inline(always)]
    fn new(
        cache: &'a [JointCache],
        q: &'a [f64],
        sin: &'a mut [[f64; ANGLE_LANES]],
        cos: &'a mut [[f64; ANGLE_LANES]],
    ) -> Self {
        for (g, (s, c)) in sin.iter_mut().zip(cos.iter_mut()).enumerate() {
            let first = g * ANGLE_LANES;
            if first >= q.len() {
                break;
            }
            // A fixed-size copy (a variable-length one is a `memcpy` call); the last group is
            // zero-padded.
            let x: [f64; ANGLE_LANES] = match q.get(first..first + ANGLE_LANES) {
                Some(g) => std::array::from_fn(|l| g[l]),
                None => std::array::from_fn(|l| q.get(first + l).copied().unwrap_or(0.0)),
            };
            crate::trig::sin_cos_lanes(&x, s, c);
        }
        Self { cache, q, sin, cos }
    }

    /// Body `i`'s transform `ᵖᵃʳᵉⁿᵗM_i(q_i)`.
    #[inline(always)]
    fn transform(&mut self, i: usize) -> Se3 {
        let (g, l) = (i / ANGLE_LANES, i % ANGLE_LANES);
        let sc = match self.cache[i].kind {
            JointKind::Revolute => (self.sin[g][l], self.cos[g][l]),
            JointKind::Prismatic => (0.0, 1.0),
        };
        self.cache[i].transform_with(self.q[i], sc)
    }
}

/// The forward kinematics pass (`li_m_i`, `o_m_i`), dispatched like the dynamics passes
/// (`simd.rs`: the same bits on every arch).
#[inline]
pub(crate) fn fk_pass(model: &RobotModel, data: &mut RobotData, q: &[f64]) {
    simd::fk_pass(model, data, q)
}

/// [`fk_pass`]'s body, compiled into each arch of the dispatch.
#[inline(always)]
fn fk_pass_body(model: &RobotModel, data: &mut RobotData, q: &[f64]) {
    let n = model.dof();
    let (q, cache, parents) = (&q[..n], &model.cache[..n], &model.parents[..n]);
    let (li_m_i, o_m_i) = (&mut data.li_m_i[..n], &mut data.o_m_i[..n]);
    let mut angles = Angles::new(cache, q, &mut data.sin, &mut data.cos);
    for i in 0..n {
        let x = angles.transform(i);
        li_m_i[i] = x;
        let p = parents[i];
        o_m_i[i] = if p == NO_PARENT {
            x
        } else {
            o_m_i[p].compose(&x)
        };
    }
}

/// Recursive Newton–Euler inverse dynamics: `τ = M(q) q̈ + C(q, q̇) q̇ + G(q)` (eq. `robot_joint`
/// with `f_h = 0`). Returns `data.tau` (length n, N·m or N).
pub fn rnea<'a>(
    model: &RobotModel,
    data: &'a mut RobotData,
    q: &[f64],
    dq: &[f64],
    ddq: &[f64],
) -> Result<&'a DVector<f64>> {
    check_data(model, data)?;
    let n = model.dof();
    check_lens([("q", q), ("dq", dq), ("ddq", ddq)], n)?;
    simd::rnea_pass(model, data, q, dq, Some(ddq), true);
    Ok(&data.tau)
}

/// Generalized gravity `G(q) = ∂U/∂q` (N·m or N), equal to RNEA with `q̇ = q̈ = 0`, computed from the
/// subtree masses and first moments after one kinematics pass. Returns `data.g`.
pub fn gravity<'a>(
    model: &RobotModel,
    data: &'a mut RobotData,
    q: &[f64],
) -> Result<&'a DVector<f64>> {
    check_q(model, data, q)?;
    simd::gravity_pass(model, data, q);
    Ok(&data.g)
}

/// `G(q)` without the RNEA's velocity and acceleration terms: with the subtree masses `M_i` and
/// first moments `h_i = Σ_{k ⪰ i} m_k c_k` (world), the gravity wrench on subtree `i` about the
/// world origin is `w_i = (M_i g, h_i × g)`, and `G_i = −ᵒS_i · w_i`. The wrenches are linear in
/// `(M_i, h_i)`, so each body adds its own to its parent's (`data.f` holds them). Compiled into
/// each arch of the dispatch (`simd.rs`) with its kinematics pass.
#[inline(always)]
fn gravity_pass_body(model: &RobotModel, data: &mut RobotData, q: &[f64]) {
    fk_pass_body(model, data, q);
    let n = model.dof();
    let g = model.gravity;
    let (cache, parents, joints) = (&model.cache[..n], &model.parents[..n], &model.joints[..n]);
    let (o_m_i, fs) = (&data.o_m_i[..n], &mut data.f[..n]);
    let gs = &mut data.g.as_mut_slice()[..n];
    for i in 0..n {
        let j = &joints[i];
        let h = o_m_i[i].act_point(&j.inertia.com) * j.inertia.mass;
        fs[i] = Force::new(g * j.inertia.mass, h.cross(&g));
    }
    for i in (0..n).rev() {
        let s = cache[i].world_subspace(&o_m_i[i]);
        let w = fs[i];
        gs[i] = -s.dot(&w);
        let p = parents[i];
        if p != NO_PARENT {
            fs[p] = fs[p].add(&w);
        }
    }
}

/// Nonlinear effects `h(q, q̇) = C(q, q̇) q̇ + G(q)`: RNEA with `q̈ = 0`. Returns `data.nle`.
pub fn nonlinear_effects<'a>(
    model: &RobotModel,
    data: &'a mut RobotData,
    q: &[f64],
    dq: &[f64],
) -> Result<&'a DVector<f64>> {
    check_data(model, data)?;
    let n = model.dof();
    check_lens([("q", q), ("dq", dq)], n)?;
    simd::rnea_pass(model, data, q, dq, None, true);
    data.nle.copy_from(&data.tau);
    Ok(&data.nle)
}

/// Composite-rigid-body algorithm: joint-space mass matrix
/// `M(q) = Σ_i J_iᵀ I_i J_i` (n×n, symmetric positive definite, kg·m² / kg). Returns `data.mass`
/// with both triangles filled.
pub fn crba<'a>(
    model: &RobotModel,
    data: &'a mut RobotData,
    q: &[f64],
) -> Result<&'a DMatrix<f64>> {
    check_q(model, data, q)?;
    crba_pass(model, data, q);
    Ok(&data.mass)
}

/// CRBA's pass (`data.mass`, and the kinematics of `q` in `data.o_m_i` as [`fk_pass`] leaves
/// them), without the checks.
#[inline]
pub(crate) fn crba_pass(model: &RobotModel, data: &mut RobotData, q: &[f64]) {
    simd::crba_pass(model, data, q)
}

/// CRBA's passes (see [`crba`]), compiled into each arch of the dispatch; the arrays sliced to
/// `n` once, as in `rnea::rnea_pass_body`.
#[inline(always)]
fn crba_pass_body(model: &RobotModel, data: &mut RobotData, q: &[f64]) {
    let n = model.dof();
    let (q, cache, parents, joints) = (
        &q[..n],
        &model.cache[..n],
        &model.parents[..n],
        &model.joints[..n],
    );
    let (li_m_i, o_m_i) = (&mut data.li_m_i[..n], &mut data.o_m_i[..n]);
    let (o_s, o_ycrb) = (&mut data.o_s[..n], &mut data.o_ycrb[..n]);
    // Forward kinematics, the world subspaces and the world body inertias in one pass.
    let mut angles = Angles::new(cache, q, &mut data.sin, &mut data.cos);
    for i in 0..n {
        let jc = &cache[i];
        let x = angles.transform(i);
        li_m_i[i] = x;
        let p = parents[i];
        let o = if p == NO_PARENT {
            x
        } else {
            o_m_i[p].compose(&x)
        };
        o_m_i[i] = o;
        o_s[i] = jc.world_subspace(&o);
        o_ycrb[i] = joints[i].inertia.to_origin_form_in(&o);
    }
    // The entries off every support path are zero and never written: they are cleared only when
    // these buffers last held another topology's pattern (a chain has no such entries).
    let seen = &mut data.mass_parents[..n];
    if seen != parents {
        if !model.chain {
            data.mass.as_mut_slice().fill(0.0);
        }
        seen.copy_from_slice(parents);
    }
    // Backward: body k's composite inertia ᵒI^c_k is complete once its children (all > k) have
    // been added, so column k is filled and ᵒI^c_k passed on to the parent in the same step
    // (the sums in the same order as a separate accumulation pass).
    // M[j, k] = ᵒS_j · (ᵒI^c_k ᵒS_k) for j on k's support path (zero elsewhere).
    let m = &mut data.mass.as_mut_slice()[..n * n];
    for k in (0..n).rev() {
        let yk = o_ycrb[k];
        let f = yk.apply(&o_s[k]);
        let mut j = k;
        while j != NO_PARENT {
            let mjk = o_s[j].dot(&f);
            // Column-major: (j, k) at k n + j.
            m[k * n + j] = mjk;
            m[j * n + k] = mjk;
            j = parents[j];
        }
        let p = parents[k];
        if p != NO_PARENT {
            o_ycrb[p] = o_ycrb[p].add(&yk);
        }
    }
}

/// Articulated-body algorithm (forward dynamics): `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q))`
/// (eq. `robot_joint` with `f_h = 0`). Returns `data.ddq` (rad/s² or m/s²).
pub fn aba<'a>(
    model: &RobotModel,
    data: &'a mut RobotData,
    q: &[f64],
    dq: &[f64],
    tau: &[f64],
) -> Result<&'a DVector<f64>> {
    check_data(model, data)?;
    let n = model.dof();
    check_lens([("q", q), ("dq", dq), ("tau", tau)], n)?;
    simd::aba_pass(model, data, q, dq, tau, None);
    Ok(&data.ddq)
}

/// Same as [`aba`]; the name used in the rest of `hrc`.
pub fn forward_dynamics<'a>(
    model: &RobotModel,
    data: &'a mut RobotData,
    q: &[f64],
    dq: &[f64],
    tau: &[f64],
) -> Result<&'a DVector<f64>> {
    aba(model, data, q, dq, tau)
}

/// An external force on one body for [`aba_pass_body`]: `(body, point r in the body frame (m),
/// world-axes wrench components [f; n] of length 1..=6)`, the force acting at `r`.
pub(crate) type ExternalForce<'f> = (usize, Vector3<f64>, &'f [f64]);

/// Articulated-body algorithm in the world frame (Featherstone 2008, Table 7.1, with all spatial
/// quantities expressed in world axes, as Pinocchio's `WORLD` convention, about the first joint's
/// origin rather than the world origin, which keeps the precision of an arm placed far away).
///
/// ```text
/// forward:  ᵒS_i = ᵒX_i S_i,  v_i = v_{i−1} + ᵒS_i q̇_i,  c_i = v_i × ᵒS_i q̇_i,
///           I^A_i = ᵒI_i,  p^A_i = v_i ×* (ᵒI_i v_i) − ᵒf_ext,i
/// backward: U_i = I^A_i ᵒS_i,  D_i = ᵒS_iᵀ U_i,  u_i = τ_i − ᵒS_iᵀ p^A_i,
///           I^A_{λ} += I^A_i − U_i U_iᵀ / D_i,   p^A_{λ} += p^A_i + I^a_i c_i + U_i u_i / D_i
/// forward:  a'_i = a_{i−1} + c_i,  q̈_i = (u_i − U_iᵀ a'_i) / D_i,  a_i = a'_i + ᵒS_i q̈_i,  a_{−1} = (−g, 0)
/// ```
///
/// In world axes the backward pass needs no frame change of the 6×6 inertias (they are summed
/// as they are), which is what makes this form cheaper than the local one. The external force
/// enters the bias force of its body, which is exactly `τ + J_bᵀ f_ext`.
#[inline(always)]
fn aba_pass_body(
    model: &RobotModel,
    data: &mut RobotData,
    q: &[f64],
    dq: &[f64],
    tau: &[f64],
    ext: Option<ExternalForce<'_>>,
) {
    let n = model.dof();
    // Spatial quantities are taken about the first joint's origin instead of the world origin (a
    // pure translation; gravity's (−g, 0) is unchanged), so that an arm placed far from the world
    // origin keeps its precision.
    let base = model.cache[0].trans;
    let mut angles = Angles::new(&model.cache[..n], &q[..n], &mut data.sin, &mut data.cos);
    for i in 0..n {
        let jc = &model.cache[i];
        let x = angles.transform(i);
        data.li_m_i[i] = x;
        let p = model.parents[i];
        let o_world = if p == NO_PARENT {
            x
        } else {
            data.o_m_i[p].compose(&x)
        };
        data.o_m_i[i] = o_world;
        let o = Se3::new(o_world.rot, o_world.trans - base);
        let s = jc.world_subspace(&o);
        data.o_s[i] = s;
        let vj = s.scale(dq[i]);
        let v = if p == NO_PARENT {
            vj
        } else {
            data.v[p].add(&vj)
        };
        data.v[i] = v;
        data.c[i] = v.cross(&vj);
        let y = model.joints[i].inertia.to_origin_form_in(&o);
        data.ia[i] = Sym6::from_inertia_o(&y);
        data.pa[i] = v.cross_force(&y.apply(&v));
        if let Some((b, r, f)) = ext {
            if i == b {
                let mut fw = Vector3::zeros();
                let mut nw = Vector3::zeros();
                for (k, fk) in f.iter().enumerate() {
                    if k < 3 {
                        fw[k] = *fk;
                    } else {
                        nw[k - 3] = *fk;
                    }
                }
                // The wrench about the reference point of a force acting at the point ᵒM_b r.
                let at = o.act_point(&r);
                data.pa[i] = data.pa[i].sub(&Force::new(fw, nw + at.cross(&fw)));
            }
        }
    }
    for i in (0..n).rev() {
        let s = data.o_s[i];
        let u = data.ia[i].apply(&s);
        let d = s.dot(&u);
        let bias = tau[i] - s.dot(&data.pa[i]);
        data.ia_s[i] = u;
        data.d[i] = d;
        data.bias_torque[i] = bias;
        let p = model.parents[i];
        if p != NO_PARENT {
            // p^a = p^A + I^a c + U u / D with I^a = I^A − U Uᵀ / D, i.e.
            // p^a = p^A + I^A c + U (u − Uᵀc) / D.
            let inv_d = 1.0 / d;
            let c = data.c[i];
            let z = (bias - c.dot(&u)) * inv_d;
            let pa = data.pa[i].add(&data.ia[i].apply(&c)).add(&u.scale(z));
            let (lo, hi) = data.ia.split_at_mut(i);
            lo[p].add_downdated(&hi[0], &u, inv_d);
            data.pa[p] = data.pa[p].add(&pa);
        }
    }
    let a0 = Motion::new(-model.gravity, Vector3::zeros());
    for i in 0..n {
        let p = model.parents[i];
        let ap = if p == NO_PARENT { a0 } else { data.a[p] }.add(&data.c[i]);
        let ddq = (data.bias_torque[i] - ap.dot(&data.ia_s[i])) / data.d[i];
        data.ddq[i] = ddq;
        data.a[i] = ap.add(&data.o_s[i].scale(ddq));
    }
}

/// Adds the joint torques of a task-space force: `τ ← τ + J_f(q)[0..n_e]ᵀ f` where `f ∈ ℝ^{n_e}`
/// (`n_e = f.len()` in `1..=6`, N for the linear rows, N·m for the angular rows) acts at the
/// origin of `frame`, in world axes. This is the `Jᵀ f_h` term of eq. `robot_joint`.
pub fn add_task_force(
    model: &RobotModel,
    data: &mut RobotData,
    q: &[f64],
    frame: FrameId,
    f: &[f64],
    tau: &mut [f64],
) -> Result<()> {
    model.frame(frame)?;
    check_data(model, data)?;
    check_task_dim(f.len())?;
    crate::error::check_finite("f", f)?;
    let n = model.dof();
    check_len("q", q, n)?;
    if tau.len() != n {
        return Err(RobotError::DimensionMismatch {
            what: "tau",
            expected: n,
            found: tau.len(),
        });
    }
    jacobian_pass(model, data, q, frame);
    for (c, t) in tau.iter_mut().enumerate() {
        for (r, fr) in f.iter().enumerate() {
            *t += data.jacobian[(r, c)] * fr;
        }
    }
    Ok(())
}

/// Forward dynamics with a task-space force: `q̈ = M⁻¹ (τ + J_f[0..n_e]ᵀ f − C q̇ − G)`, the full
/// eq. `robot_joint`. `f` as in [`add_task_force`]. Returns `data.ddq`.
pub fn forward_dynamics_with_force<'a>(
    model: &RobotModel,
    data: &'a mut RobotData,
    q: &[f64],
    dq: &[f64],
    tau: &[f64],
    frame: FrameId,
    f: &[f64],
) -> Result<&'a DVector<f64>> {
    force_pass(model, data, q, dq, tau, frame, f)?;
    Ok(&data.ddq)
}

/// What [`forward_dynamics_with_force_and_jacobian`] returns besides the Jacobian columns.
#[derive(Debug, Clone, Copy)]
pub struct DynamicsAndPosition<'a> {
    /// `q̈` (rad/s² or m/s²), `data.ddq`.
    pub ddq: &'a DVector<f64>,
    /// The frame position `p_f(q)` (m, world), as [`frame_position`].
    pub position: Vector3<f64>,
}

/// [`forward_dynamics_with_force`] and, from its kinematics pass, the frame position `p_f(q)` (m)
/// and the position Jacobian columns `cols[j] = ∂p_f/∂q_j` (m/rad or m/m) of
/// [`frame_position_jacobian_into`]: bit for bit the numbers of the two calls, with one
/// forward-kinematics pass fewer (the end-effector pose and velocity `ẋ = J q̇` of a simulated
/// plant at each integration stage). `cols` has length n.
#[allow(clippy::too_many_arguments)]
pub fn forward_dynamics_with_force_and_jacobian<'a>(
    model: &RobotModel,
    data: &'a mut RobotData,
    q: &[f64],
    dq: &[f64],
    tau: &[f64],
    frame: FrameId,
    f: &[f64],
    cols: &mut [Vector3<f64>],
) -> Result<DynamicsAndPosition<'a>> {
    kinematics::check_cols(model, cols)?;
    force_pass(model, data, q, dq, tau, frame, f)?;
    // The ABA pass leaves `data.o_m_i` as the forward-kinematics pass does (the same products).
    let position = kinematics::position_jacobian_cols_after_fk(model, data, frame, cols);
    Ok(DynamicsAndPosition {
        ddq: &data.ddq,
        position,
    })
}

/// The checks and the ABA pass of [`forward_dynamics_with_force`].
fn force_pass(
    model: &RobotModel,
    data: &mut RobotData,
    q: &[f64],
    dq: &[f64],
    tau: &[f64],
    frame: FrameId,
    f: &[f64],
) -> Result<()> {
    let fr = model.frame(frame)?;
    check_data(model, data)?;
    check_task_dim(f.len())?;
    crate::error::check_finite("f", f)?;
    let n = model.dof();
    check_lens([("q", q), ("dq", dq), ("tau", tau)], n)?;
    // A frame fixed to the base takes the force without moving any joint.
    let ext = fr.body.map(|b| (b, fr.placement.trans, f));
    simd::aba_pass(model, data, q, dq, tau, ext);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::Angles;
    use crate::RobotModel;

    fn bits(x: &crate::spatial::Se3) -> Vec<u64> {
        x.rot
            .iter()
            .chain(x.trans.iter())
            .map(|v| v.to_bits())
            .collect()
    }

    /// The pipelined transforms are each joint's own `transform`, bit for bit: revolute joints
    /// about `+z` (the Panda), about other axes and prismatic ones (`tree100.urdf`).
    #[test]
    fn angles_give_each_joints_transform() {
        let urdf = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../fixtures/robot/trees/urdf/tree100.urdf"
        );
        let models = [
            RobotModel::from_urdf_file(urdf).unwrap(),
            crate::sample_models::panda().unwrap(),
        ];
        let kinds: std::collections::BTreeSet<_> = models
            .iter()
            .flat_map(|m| m.cache.iter())
            .map(|c| format!("{:?} {}", c.kind, c.rev_z))
            .collect();
        assert_eq!(kinds.len(), 3, "{kinds:?}");
        for model in &models {
            let n = model.dof();
            for k in 0..20 {
                let q: Vec<f64> = (0..n)
                    .map(|i| ((i * 7 + k * 13) as f64).sin() * 2.9)
                    .collect();
                let mut data = model.create_data();
                let mut angles = Angles::new(&model.cache, &q, &mut data.sin, &mut data.cos);
                for i in 0..n {
                    let (a, b) = (angles.transform(i), model.cache[i].transform(q[i]));
                    assert_eq!(bits(&a), bits(&b), "joint {i}");
                }
            }
        }
    }
}
