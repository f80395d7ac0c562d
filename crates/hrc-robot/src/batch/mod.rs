//! Batch inverse dynamics: the recursive Newton–Euler algorithm (RNEA) over many states at once.
//!
//! [`rnea_batch`] computes, for each of `N` states `(q, q̇, q̈)` (rows of `N × n` row-major
//! arrays; rad or m, rad/s or m/s, rad/s² or m/s²), the joint torques
//! `τ = M(q) q̈ + C(q, q̇) q̇ + G(q)` (N·m or N) — the same numbers as [`crate::rnea`] to rounding
//! (≤ 1e-12 relative, pinned by `tests/batch.rs`), several times faster per state.
//!
//! How: the states are taken `L` at a time in lanes (structure of arrays: one `[f64; L]` per
//! scalar of the algorithm), so every multiply and add of Featherstone's recursion is one SIMD
//! instruction for `L` states. The spatial algebra is written in 3×3-rotation + 3-vector form
//! (no 6×6 matrices): the joint placements are `JointCache`'s precomputed
//! `P`, `P[a]×`, `P[a]×²`, so a revolute joint's rotation is `P + sin q · P[a]× + (1 − cos q) · P[a]×²`;
//! revolute and prismatic subspaces are applied as their axis, not as a product with `S`.
//! `sin`/`cos` are the crate's own (`crate::trig`, fdlibm's algorithm in lanes, the same bits as
//! the single-state passes). Products are summed with fused multiply-adds. The block kernel runs inside
//! [`pulp::Arch::dispatch`], which compiles it for AVX-512 and for AVX2+FMA (x86-64; NEON on
//! aarch64) and picks one at run time — the build needs no `target-cpu` and no `unsafe` in this
//! crate; a machine with neither runs the scalar [`crate::rnea`] state by state.
//!
//! Parallelism across states is left to the caller (the Python bindings split the rows over
//! rayon threads and call [`rnea_batch`] on each chunk).

mod lanes;

use crate::error::{Result, RobotError};
use crate::model::{JointKind, RobotModel, NO_PARENT};
use crate::spatial::Inertia;
use lanes::{F, L, M3, V3};

/// A spatial vector per lane, linear part first (motion `(v, ω)` or force `(f, n)`).
#[derive(Debug, Clone, Copy)]
struct S6 {
    lin: V3,
    ang: V3,
}

impl S6 {
    const ZERO: S6 = S6 {
        lin: V3::ZERO,
        ang: V3::ZERO,
    };
}

/// Work buffers of one block: per body its rotation `ᵖᵃʳᵉⁿᵗR_i`, translation `ᵖᵃʳᵉⁿᵗp_i`,
/// velocity, acceleration and force (body frame), and its joint torque, `L` states each.
struct Scratch {
    rot: Vec<M3>,
    pos: Vec<V3>,
    v: Vec<S6>,
    a: Vec<S6>,
    f: Vec<S6>,
    tau: Vec<F>,
}

impl Scratch {
    fn new(n: usize) -> Self {
        Scratch {
            rot: vec![M3::IDENTITY; n],
            pos: vec![V3::ZERO; n],
            v: vec![S6::ZERO; n],
            a: vec![S6::ZERO; n],
            f: vec![S6::ZERO; n],
            tau: vec![F::splat(0.0); n],
        }
    }
}

/// The input states of [`rnea_batch`]: `N` rows of `n` values each, row-major (`q[k n + i]` is
/// joint `i` of state `k`).
#[derive(Debug, Clone, Copy)]
pub struct BatchStates<'a> {
    /// Joint positions `q` (rad or m), `N × n`.
    pub q: &'a [f64],
    /// Joint velocities `q̇` (rad/s or m/s), `N × n`.
    pub dq: &'a [f64],
    /// Joint accelerations `q̈` (rad/s² or m/s²), `N × n`.
    pub ddq: &'a [f64],
}

/// Inverse dynamics of `N` states: `tau[k n..(k+1) n] = rnea(q_k, q̇_k, q̈_k)` (N·m or N), the
/// paper's `robot_joint` equation `τ = M(q) q̈ + C(q, q̇) q̇ + G(q)` by Featherstone's RNEA
/// (*Rigid Body Dynamics Algorithms*, 2008, §5.3 and Table 5.1, in body coordinates:
/// `v_i = ⁱX_λ v_λ + S_i q̇_i`, `a_i = ⁱX_λ a_λ + S_i q̈_i + v_i × S_i q̇_i`,
/// `f_i = I_i a_i + v_i ×* I_i v_i`, then `τ_i = S_iᵀ f_i`, `f_λ += λX*_i f_i`), gravity entering
/// as the base acceleration `a₀ = −g`.
///
/// `states.q`, `states.dq`, `states.ddq` and `tau` must all have the same length, a multiple of
/// `n = model.dof()`; otherwise [`RobotError::DimensionMismatch`] names the argument. Values are
/// not checked for finiteness (a NaN gives NaN torques for its state only). Allocates six
/// `n`-long work buffers per call.
pub fn rnea_batch(model: &RobotModel, states: BatchStates<'_>, tau: &mut [f64]) -> Result<()> {
    check_lengths(model, &states, tau)?;
    let n = model.dof();
    if tau.is_empty() {
        return Ok(());
    }
    pulp::Arch::new().dispatch(Blocks {
        model,
        st: states,
        tau,
        sc: Scratch::new(n),
    })
}

/// The lengths [`rnea_batch`] requires: all equal, a multiple of `n`.
fn check_lengths(model: &RobotModel, states: &BatchStates<'_>, tau: &[f64]) -> Result<()> {
    let n = model.dof();
    let len = tau.len();
    if len % n.max(1) != 0 || (n == 0 && len != 0) {
        return Err(RobotError::DimensionMismatch {
            what: "tau (rnea_batch: N × dof values)",
            expected: n * len.div_ceil(n.max(1)),
            found: len,
        });
    }
    for (what, s) in [
        ("q (rnea_batch: as tau)", states.q),
        ("dq (rnea_batch: as tau)", states.dq),
        ("ddq (rnea_batch: as tau)", states.ddq),
    ] {
        if s.len() != len {
            return Err(RobotError::DimensionMismatch {
                what,
                expected: len,
                found: s.len(),
            });
        }
    }
    Ok(())
}

/// [`rnea_batch`] state by state through the scalar [`crate::rnea`] (same arguments, same
/// errors): the reference the batch kernel is tested and benchmarked against, and the kernel of a
/// machine without SIMD fused multiply-add (pulp's `Scalar` arch). Allocates one [`crate::RobotData`].
pub fn rnea_batch_scalar(model: &RobotModel, st: BatchStates<'_>, tau: &mut [f64]) -> Result<()> {
    check_lengths(model, &st, tau)?;
    let n = model.dof();
    if tau.is_empty() {
        return Ok(());
    }
    let mut data = model.create_data();
    for (k, t) in tau.chunks_exact_mut(n).enumerate() {
        let r = k * n..(k + 1) * n;
        let x = crate::rnea(
            model,
            &mut data,
            &st.q[r.clone()],
            &st.dq[r.clone()],
            &st.ddq[r],
        )?;
        t.copy_from_slice(x.as_slice());
    }
    Ok(())
}

/// All blocks of `L` states, the last one padded;
/// a [`pulp::WithSimd`] so that the whole kernel is inlined into pulp's function compiled with
/// the target features of the machine.
struct Blocks<'a, 'b> {
    model: &'a RobotModel,
    st: BatchStates<'b>,
    tau: &'b mut [f64],
    sc: Scratch,
}

impl pulp::WithSimd for Blocks<'_, '_> {
    type Output = Result<()>;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) -> Result<()> {
        let Blocks {
            model,
            st,
            tau,
            mut sc,
        } = self;
        if S::IS_SCALAR {
            return rnea_batch_scalar(model, st, tau);
        }
        let n = model.dof();
        let rows = tau.len() / n;
        let full = rows / L * L;
        for b in (0..full).step_by(L) {
            let r = b * n..(b + L) * n;
            let block = [&st.q[r.clone()], &st.dq[r.clone()], &st.ddq[r.clone()]];
            forward(model, &mut sc, block);
            let t = backward(model, &mut sc);
            scatter(t, &mut tau[r], n);
        }
        if full < rows {
            // The last, partial block: padded with zero states whose torques are dropped.
            let r = full * n..rows * n;
            let mut pad = [vec![0.0; L * n], vec![0.0; L * n], vec![0.0; L * n]];
            for (p, x) in pad.iter_mut().zip([st.q, st.dq, st.ddq]) {
                p[..r.len()].copy_from_slice(&x[r.clone()]);
            }
            forward(model, &mut sc, [&pad[0], &pad[1], &pad[2]]);
            let t = backward(model, &mut sc);
            let mut out = vec![0.0; L * n];
            scatter(t, &mut out, n);
            tau[r.clone()].copy_from_slice(&out[..r.len()]);
        }
        Ok(())
    }
}

/// Joint `i` of the `L` states of a block (`L × n` values, row-major).
#[inline(always)]
fn lanes_of(x: &[f64], n: usize, i: usize) -> F {
    let mut r = [0.0; L];
    for l in 0..L {
        r[l] = x[l * n + i];
    }
    F(r)
}

/// The block's torques `t[i]` (lanes) into its `L × n` row-major output.
#[inline(always)]
fn scatter(t: &[F], out: &mut [f64], n: usize) {
    for (l, row) in out.chunks_exact_mut(n).enumerate() {
        for (i, x) in row.iter_mut().enumerate() {
            *x = t[i].0[l];
        }
    }
}

/// Momentum `h = I v` of a constant inertia: `h_lin = m (v − c × ω)`, `h_ang = I_c ω + c × h_lin`
/// (as `Inertia::apply`).
#[inline(always)]
fn apply_inertia(y: &Inertia, v: &S6) -> S6 {
    let lin = v
        .lin
        .sub(&V3::const_cross(&y.com, &v.ang))
        .scale(F::splat(y.mass));
    let ang = V3::const_mul(&y.inertia, &v.ang).add(&V3::const_cross(&y.com, &lin));
    S6 { lin, ang }
}

/// Forward pass (Featherstone §5.3) for one block of `L` states (`[q, q̇, q̈]`, each
/// `L × n` row-major): transforms, velocities, accelerations and body forces.
#[inline(always)]
fn forward(model: &RobotModel, sc: &mut Scratch, block: [&[f64]; 3]) {
    let n = model.dof();
    let a0 = S6 {
        lin: V3::splat(&-model.gravity),
        ang: V3::ZERO,
    };
    for (i, jc) in model.cache.iter().enumerate() {
        let q = lanes_of(block[0], n, i);
        let dq = lanes_of(block[1], n, i);
        let ddq = lanes_of(block[2], n, i);
        let (rot, pos) = match jc.kind {
            JointKind::Revolute => {
                let (mut s, mut c) = (F::splat(0.0), F::splat(0.0));
                crate::trig::sin_cos_lanes(&q.0, &mut s.0, &mut c.0);
                let t = F::splat(1.0) - c;
                (
                    M3::affine(&jc.rot0, &jc.rot1, &jc.rot2, s, t),
                    V3::splat(&jc.trans),
                )
            }
            JointKind::Prismatic => (
                M3::splat(&jc.rot0),
                V3::of_axis(&jc.trans_axis, q).add(&V3::splat(&jc.trans)),
            ),
        };
        let p = model.parents[i];
        let (vp, ap) = if p == NO_PARENT {
            (S6::ZERO, a0)
        } else {
            (sc.v[p], sc.a[p])
        };
        let mut v = act_inv(&rot, &pos, &vp);
        let mut a = act_inv(&rot, &pos, &ap);
        let axis = &jc.axis;
        match jc.kind {
            JointKind::Revolute => {
                // S = (0, a): v_J = (0, a q̇), v × v_J = (v_lin × a q̇, ω × a q̇)
                v.ang = v.ang.add(&V3::of_axis(axis, dq));
                let wj = V3::of_axis(axis, dq);
                a.lin = a.lin.add(&v.lin.cross(&wj));
                a.ang = a.ang.add(&v.ang.cross(&wj)).add(&V3::of_axis(axis, ddq));
            }
            JointKind::Prismatic => {
                // S = (a, 0): v_J = (a q̇, 0), v × v_J = (ω × a q̇, 0)
                let vj = V3::of_axis(axis, dq);
                v.lin = v.lin.add(&vj);
                a.lin = a.lin.add(&v.ang.cross(&vj)).add(&V3::of_axis(axis, ddq));
            }
        }
        let y = &model.joints[i].inertia;
        let h = apply_inertia(y, &v);
        let ia = apply_inertia(y, &a);
        // f = I a + v ×* h, with v ×* h = (ω × h_lin, ω × h_ang + v_lin × h_lin)
        sc.f[i] = S6 {
            lin: ia.lin.add(&v.ang.cross(&h.lin)),
            ang: ia.ang.add(&v.ang.cross(&h.ang)).add(&v.lin.cross(&h.lin)),
        };
        sc.rot[i] = rot;
        sc.pos[i] = pos;
        sc.v[i] = v;
        sc.a[i] = a;
    }
}

/// Motion from the parent to the body frame: `ⁱX_λ m = (Rᵀ (m_lin − p × m_ang), Rᵀ m_ang)`.
#[inline(always)]
fn act_inv(rot: &M3, pos: &V3, m: &S6) -> S6 {
    S6 {
        lin: rot.tr_mul(&m.lin.sub(&pos.cross(&m.ang))),
        ang: rot.tr_mul(&m.ang),
    }
}

/// Backward pass: `τ_i = S_iᵀ f_i` (into `sc.tau[i]`, returned), and `f_λ += λX*_i f_i =
/// (R f_lin, R f_ang + p × R f_lin)`.
#[inline(always)]
fn backward<'s>(model: &RobotModel, sc: &'s mut Scratch) -> &'s [F] {
    for i in (0..model.dof()).rev() {
        let f = sc.f[i];
        let jc = &model.cache[i];
        let t = match jc.kind {
            JointKind::Revolute => f.ang.dot_const(&jc.axis),
            JointKind::Prismatic => f.lin.dot_const(&jc.axis),
        };
        sc.tau[i] = t;
        let p = model.parents[i];
        if p != NO_PARENT {
            let fl = sc.rot[i].mul(&f.lin);
            let fa = sc.rot[i].mul(&f.ang).add(&sc.pos[i].cross(&fl));
            sc.f[p].lin = sc.f[p].lin.add(&fl);
            sc.f[p].ang = sc.f[p].ang.add(&fa);
        }
    }
    &sc.tau
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every arch this machine has gives the dispatched result to rounding (scalar: exactly the
    /// scalar `rnea`).
    #[test]
    fn each_simd_arch_agrees() {
        let model = crate::sample_models::panda().unwrap();
        let n = model.dof();
        let rows = 21;
        let val = |k: usize, s: f64| s * (((k as f64) * 0.618_034).fract() * 2.0 - 1.0);
        let q: Vec<f64> = (0..rows * n).map(|k| val(k, 3.0)).collect();
        let dq: Vec<f64> = (0..rows * n).map(|k| val(k + 3, 2.0)).collect();
        let st = BatchStates {
            q: &q,
            dq: &dq,
            ddq: &dq,
        };
        let mut want = vec![0.0; rows * n];
        rnea_batch(&model, st, &mut want).unwrap();
        let run = |arch: &dyn Fn(Blocks<'_, '_>) -> Result<()>| {
            let mut tau = vec![0.0; rows * n];
            let b = Blocks {
                model: &model,
                st,
                tau: &mut tau,
                sc: Scratch::new(n),
            };
            arch(b).unwrap();
            tau.iter()
                .zip(&want)
                .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs() / b.abs().max(1.0)))
        };
        assert!(run(&|b| pulp::WithSimd::with_simd(b, pulp::Scalar::new())) <= 1e-14);
        #[cfg(target_arch = "x86_64")]
        {
            if let Some(v3) = pulp::x86::V3::try_new() {
                assert!(run(&|b| pulp::Simd::vectorize(v3, b)) <= 1e-14);
            }
        }
    }
}
