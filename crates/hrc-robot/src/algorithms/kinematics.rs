//! Forward kinematics, frame placements, Jacobians and `J̇q̇` (Pinocchio's `forwardKinematics`,
//! `computeFrameJacobian`, `getFrameClassicalAcceleration`), allocation-free.

use nalgebra::{DMatrix, Vector3};

use super::{check_data, check_q, fk_pass};
use crate::data::RobotData;
use crate::error::{check_len, Result, RobotError};
use crate::model::{FrameId, RobotModel, NO_PARENT};
use crate::spatial::{Motion, Se3};

/// Forward kinematics: fills `data.li_m_i` and `data.o_m_i` (world placements `ᵒM_i(q)` of all bodies).
pub fn forward_kinematics(model: &RobotModel, data: &mut RobotData, q: &[f64]) -> Result<()> {
    check_q(model, data, q)?;
    fk_pass(model, data, q);
    Ok(())
}

#[inline(always)]
fn frame_placement_after_fk(model: &RobotModel, data: &RobotData, frame: FrameId) -> Se3 {
    let f = &model.frames[frame.0];
    match f.body {
        None => f.placement,
        Some(b) => data.o_m_i[b].compose(&f.placement),
    }
}

/// World placement `ᵒM_f(q)` of a frame (rotation and position in metres). Runs forward kinematics.
pub fn frame_placement(
    model: &RobotModel,
    data: &mut RobotData,
    q: &[f64],
    frame: FrameId,
) -> Result<Se3> {
    model.frame(frame)?;
    forward_kinematics(model, data, q)?;
    Ok(frame_placement_after_fk(model, data, frame))
}

/// World position `p_f(q)` (m) of a frame origin.
pub fn frame_position(
    model: &RobotModel,
    data: &mut RobotData,
    q: &[f64],
    frame: FrameId,
) -> Result<Vector3<f64>> {
    Ok(frame_placement(model, data, q, frame)?.trans)
}

/// Frame Jacobian `J_f(q)` (6×n), LOCAL_WORLD_ALIGNED: `[ṗ_f; ω_f] = J_f q̇` with `ṗ_f` the velocity
/// of the frame origin (m/s) and `ω_f` the angular velocity (rad/s), both in world axes. Rows 0–2
/// are linear, rows 3–5 angular. Stored in `data.jacobian`.
pub fn frame_jacobian<'a>(
    model: &RobotModel,
    data: &'a mut RobotData,
    q: &[f64],
    frame: FrameId,
) -> Result<&'a DMatrix<f64>> {
    model.frame(frame)?;
    check_q(model, data, q)?;
    jacobian_pass(model, data, q, frame);
    Ok(&data.jacobian)
}

/// Column `j` of the frame Jacobian at the world point `p` (after a kinematics pass):
/// `(ᵒS_j,lin + ᵒS_j,ang × p, ᵒS_j,ang)`, the velocity of `p` and the angular velocity per unit `q̇_j`.
#[inline(always)]
pub(crate) fn jacobian_column(
    model: &RobotModel,
    data: &RobotData,
    j: usize,
    p: &Vector3<f64>,
) -> Motion {
    let s = model.cache[j].world_subspace(&data.o_m_i[j]);
    Motion::new(s.lin + s.ang.cross(p), s.ang)
}

pub(crate) fn jacobian_pass(model: &RobotModel, data: &mut RobotData, q: &[f64], frame: FrameId) {
    fk_pass(model, data, q);
    jacobian_after_fk(model, data, frame);
}

/// [`jacobian_pass`] with `data` already holding the kinematics pass of `q` (`data.o_m_i`): fills
/// `data.jacobian` and returns the frame position `p_f` (m).
pub(crate) fn jacobian_after_fk(
    model: &RobotModel,
    data: &mut RobotData,
    frame: FrameId,
) -> Vector3<f64> {
    let p = frame_placement_after_fk(model, data, frame).trans;
    let body = model.frames[frame.0].body;
    data.jacobian.as_mut_slice().fill(0.0);
    let mut b = body.unwrap_or(NO_PARENT);
    while b != NO_PARENT {
        let s = jacobian_column(model, data, b, &p);
        for r in 0..3 {
            data.jacobian[(r, b)] = s.lin[r];
            data.jacobian[(r + 3, b)] = s.ang[r];
        }
        b = model.parents[b];
    }
    p
}

/// The position rows of [`frame_jacobian`] as columns `cols[j] = ∂p_f/∂q_j` (m/rad or m/m; zero
/// for joints that do not move the frame), and the frame position `p_f` (m), from one kinematics
/// pass ([`jacobian_column`]). Sizes are the caller's responsibility (crate-internal hot path).
pub(crate) fn position_jacobian_cols(
    model: &RobotModel,
    data: &mut RobotData,
    q: &[f64],
    frame: FrameId,
    cols: &mut [Vector3<f64>],
) -> Vector3<f64> {
    fk_pass(model, data, q);
    position_jacobian_cols_after_fk(model, data, frame, cols)
}

/// [`position_jacobian_cols`] with `data` already holding the kinematics pass of `q`.
#[inline(always)]
pub(crate) fn position_jacobian_cols_after_fk(
    model: &RobotModel,
    data: &RobotData,
    frame: FrameId,
    cols: &mut [Vector3<f64>],
) -> Vector3<f64> {
    let p = frame_placement_after_fk(model, data, frame).trans;
    cols.fill(Vector3::zeros());
    let mut b = model.frames[frame.0].body.unwrap_or(NO_PARENT);
    while b != NO_PARENT {
        cols[b] = jacobian_column(model, data, b, &p).lin;
        b = model.parents[b];
    }
    p
}

/// The frame position `p_f(q)` (m, [`frame_position`]) and the position rows of
/// [`frame_jacobian`] as columns `cols[j] = ∂p_f/∂q_j` (m/rad or m/m, [`frame_task_jacobian`]
/// with `n_e = 3`, transposed) from one kinematics pass, without allocation. `cols` has length n.
pub fn frame_position_jacobian_into(
    model: &RobotModel,
    data: &mut RobotData,
    q: &[f64],
    frame: FrameId,
    cols: &mut [Vector3<f64>],
) -> Result<Vector3<f64>> {
    model.frame(frame)?;
    check_q(model, data, q)?;
    check_cols(model, cols)?;
    Ok(position_jacobian_cols(model, data, q, frame, cols))
}

/// `cols` has one column per joint.
pub(crate) fn check_cols(model: &RobotModel, cols: &[Vector3<f64>]) -> Result<()> {
    if cols.len() != model.dof() {
        return Err(RobotError::DimensionMismatch {
            what: "cols",
            expected: model.dof(),
            found: cols.len(),
        });
    }
    Ok(())
}

/// Task-space Jacobian `J ∈ ℝ^{n_e×n}`: the first `n_e` rows of [`frame_jacobian`]
/// (`n_e = 2` → `ẋ, ẏ`, as for the planar arm; `n_e = 3` → the full linear velocity).
/// `n_e` must be in `1..=6`.
pub fn frame_task_jacobian<'a>(
    model: &RobotModel,
    data: &'a mut RobotData,
    q: &[f64],
    frame: FrameId,
    n_e: usize,
) -> Result<nalgebra::DMatrixView<'a, f64>> {
    check_task_dim(n_e)?;
    let j = frame_jacobian(model, data, q, frame)?;
    Ok(j.rows(0, n_e))
}

pub(crate) fn check_task_dim(n_e: usize) -> Result<()> {
    if !(1..=6).contains(&n_e) {
        return Err(RobotError::InvalidParameter {
            name: "n_e",
            value: n_e as f64,
            reason: "task dimension must be in 1..=6",
        });
    }
    Ok(())
}

/// Acceleration drift `J̇(q, q̇) q̇` of a frame (world axes): `lin` is the *classical* acceleration
/// of the frame origin (m/s²) and `ang` the angular acceleration (rad/s²) obtained with `q̈ = 0`
/// and no gravity, so that `[p̈; ω̇] = J q̈ + J̇ q̇`.
pub fn frame_jdot_qdot(
    model: &RobotModel,
    data: &mut RobotData,
    q: &[f64],
    dq: &[f64],
    frame: FrameId,
) -> Result<Motion> {
    model.frame(frame)?;
    check_data(model, data)?;
    let n = model.dof();
    check_len("q", q, n)?;
    check_len("dq", dq, n)?;
    let f = &model.frames[frame.0];
    let Some(b) = f.body else {
        return Ok(Motion::zero());
    };
    // Bodies 0..=b in depth-first order contain b's support path (parents come first).
    for i in 0..=b {
        let j = &model.joints[i];
        let x = model.cache[i].transform(q[i]);
        let p = model.parents[i];
        let (op, vp, ap) = if p == NO_PARENT {
            (Se3::identity(), Motion::zero(), Motion::zero())
        } else {
            (data.o_m_i[p], data.v[p], data.a[p])
        };
        data.o_m_i[i] = op.compose(&x);
        let vj = j.subspace().scale(dq[i]);
        let v = x.act_inv_motion(&vp).add(&vj);
        data.a[i] = x.act_inv_motion(&ap).add(&v.cross(&vj));
        data.v[i] = v;
    }
    let vf = f.placement.act_inv_motion(&data.v[b]);
    let af = f.placement.act_inv_motion(&data.a[b]);
    let rot = data.o_m_i[b].rot * f.placement.rot;
    let lin = af.lin + vf.ang.cross(&vf.lin);
    Ok(Motion::new(rot * lin, rot * af.ang))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn position_jacobian_columns_are_the_frame_jacobian_rows() {
        for model in [
            crate::sample_models::panda().unwrap(),
            crate::sample_models::ur5().unwrap(),
        ] {
            let mut data = model.create_data();
            let n = model.dof();
            let mut cols = vec![Vector3::zeros(); n];
            for (k, q0) in [0.3, -1.1, 2.0].iter().enumerate() {
                let q: Vec<f64> = (0..n).map(|i| q0 + 0.37 * (i + k) as f64).collect();
                for f in 0..model.frames.len() {
                    let frame = FrameId(f);
                    let p = position_jacobian_cols(&model, &mut data, &q, frame, &mut cols);
                    let want = frame_position(&model, &mut data, &q, frame).unwrap();
                    assert!((p - want).amax() < 1e-15);
                    let j = frame_jacobian(&model, &mut data, &q, frame).unwrap();
                    for (i, c) in cols.iter().enumerate() {
                        for r in 0..3 {
                            assert!((c[r] - j[(r, i)]).abs() < 1e-14, "frame {f} joint {i}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn dynamics_with_jacobian_are_the_two_calls_bit_for_bit() {
        use crate::algorithms::{
            forward_dynamics_with_force, forward_dynamics_with_force_and_jacobian,
        };
        for model in [
            crate::sample_models::panda().unwrap(),
            crate::sample_models::ur5().unwrap(),
        ] {
            let (mut d1, mut d2) = (model.create_data(), model.create_data());
            let n = model.dof();
            let (mut cols, mut want_cols) = (vec![Vector3::zeros(); n], vec![Vector3::zeros(); n]);
            let frame = model.ee_frame();
            for k in 0..3 {
                let q: Vec<f64> = (0..n).map(|i| 0.3 - 0.41 * (i + k) as f64).collect();
                let dq: Vec<f64> = (0..n).map(|i| 0.2 * i as f64 - 0.5).collect();
                let tau: Vec<f64> = (0..n).map(|i| 1.5 - i as f64).collect();
                let f = [2.0, -1.0, 0.5 * k as f64];
                let r = forward_dynamics_with_force_and_jacobian(
                    &model, &mut d1, &q, &dq, &tau, frame, &f, &mut cols,
                )
                .unwrap();
                let ddq = r.ddq.clone();
                let p = r.position;
                let want = forward_dynamics_with_force(&model, &mut d2, &q, &dq, &tau, frame, &f)
                    .unwrap()
                    .clone();
                let want_p =
                    frame_position_jacobian_into(&model, &mut d2, &q, frame, &mut want_cols)
                        .unwrap();
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(ddq.as_slice()), bits(want.as_slice()));
                assert_eq!(bits(p.as_slice()), bits(want_p.as_slice()));
                for (c, w) in cols.iter().zip(&want_cols) {
                    assert_eq!(bits(c.as_slice()), bits(w.as_slice()));
                }
            }
            let mut short = vec![Vector3::zeros(); n - 1];
            let e = forward_dynamics_with_force_and_jacobian(
                &model,
                &mut d1,
                &vec![0.0; n],
                &vec![0.0; n],
                &vec![0.0; n],
                frame,
                &[0.0; 3],
                &mut short,
            )
            .unwrap_err();
            assert!(
                matches!(e, RobotError::DimensionMismatch { what: "cols", .. }),
                "{e:?}"
            );
        }
    }
}
