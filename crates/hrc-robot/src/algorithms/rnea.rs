//! The passes of the recursive Newton–Euler inverse dynamics (`super::rnea`, and through it
//! `super::nonlinear_effects`).

use nalgebra::Vector3;

use super::Angles;
use crate::data::RobotData;
use crate::model::{RobotModel, NO_PARENT};
use crate::spatial::Motion;

/// [`super::rnea`]'s passes, compiled into each arch of the dispatch (`simd.rs`). Every array is sliced
/// to `n` once, so the loops index without bounds checks or reloads of the vectors' pointers;
/// only a parent's index is checked.
#[inline(always)]
pub(super) fn rnea_pass_body(
    model: &RobotModel,
    data: &mut RobotData,
    q: &[f64],
    dq: &[f64],
    ddq: Option<&[f64]>,
    with_gravity: bool,
) {
    let n = model.dof();
    let a0 = if with_gravity {
        Motion::new(-model.gravity, Vector3::zeros())
    } else {
        Motion::zero()
    };
    let (q, cache, parents, joints) = (
        &q[..n],
        &model.cache[..n],
        &model.parents[..n],
        &model.joints[..n],
    );
    let dq = &dq[..n];
    let ddq = ddq.map(|v| &v[..n]);
    let li_m_i = &mut data.li_m_i[..n];
    let (vs, accs, fs) = (&mut data.v[..n], &mut data.a[..n], &mut data.f[..n]);
    let tau = &mut data.tau.as_mut_slice()[..n];
    let mut angles = Angles::new(cache, q, &mut data.sin, &mut data.cos);
    for i in 0..n {
        let jc = &cache[i];
        let x = angles.transform(i);
        li_m_i[i] = x;
        let p = parents[i];
        let dqi = dq[i];
        let ddqi = ddq.map_or(0.0, |v| v[i]);
        // The parent's motion in this body's frame. A child of the base has v = 0 and
        // a = ᵢX₀ (−g, 0) = (Rᵀ(−g), 0): the general transform's products with zero left out.
        let (v0, a0i) = if p == NO_PARENT {
            (
                Motion::zero(),
                Motion::new(x.rot.transpose() * a0.lin, Vector3::zeros()),
            )
        } else {
            (x.act_inv_motion(&vs[p]), x.act_inv_motion(&accs[p]))
        };
        let (v, a) = if jc.rev_z {
            // S = (0, e_z): v = v₀ + S q̇, a = a₀ + v × S q̇ + S q̈ with only the non-zero
            // products (the same sums as the general branch).
            let mut v = v0;
            v.ang.z += dqi;
            let mut a = a0i;
            a.lin.x += v.lin.y * dqi;
            a.lin.y -= v.lin.x * dqi;
            a.ang.x += v.ang.y * dqi;
            a.ang.y -= v.ang.x * dqi;
            if ddq.is_some() {
                a.ang.z += ddqi;
            }
            (v, a)
        } else {
            let s = joints[i].subspace();
            let vj = s.scale(dqi);
            let v = v0.add(&vj);
            let mut a = a0i.add(&v.cross(&vj));
            if ddq.is_some() {
                a = a.add(&s.scale(ddqi));
            }
            (v, a)
        };
        let inertia = &joints[i].inertia;
        let h = inertia.apply(&v);
        fs[i] = inertia.apply(&a).add(&v.cross_force(&h));
        vs[i] = v;
        accs[i] = a;
    }
    for i in (0..n).rev() {
        let fi = fs[i];
        tau[i] = if cache[i].rev_z {
            fi.ang.z
        } else {
            joints[i].subspace().dot(&fi)
        };
        let p = parents[i];
        if p != NO_PARENT {
            let fp = li_m_i[i].act_force(&fi);
            fs[p] = fs[p].add(&fp);
        }
    }
}
