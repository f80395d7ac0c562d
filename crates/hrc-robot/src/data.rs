//! [`RobotData`]: the preallocated work buffers that every algorithm writes into.

use nalgebra::{DMatrix, DVector, Matrix6};

use crate::spatial::{Force, InertiaO, Motion, Se3, Sym6};
use crate::trig::ANGLE_LANES;

/// Work buffers for one [`crate::RobotModel`] with `n` joints (Pinocchio's `Data`).
///
/// Created by [`crate::RobotModel::create_data`]; after that no algorithm allocates. Results are
/// returned as references into these buffers and stay valid until the next call that overwrites
/// them. Public fields hold the latest results of the algorithm named in their doc.
#[derive(Debug, Clone)]
pub struct RobotData {
    pub(crate) n: usize,
    /// `ᵖᵃʳᵉⁿᵗM_i(q)` of each body, from the last kinematics pass.
    pub li_m_i: Vec<Se3>,
    /// World placement `ᵒM_i(q)` of each body, from the last kinematics pass.
    pub o_m_i: Vec<Se3>,
    /// Body spatial velocities (RNEA: local frames; ABA: world axes about the first joint's origin).
    pub(crate) v: Vec<Motion>,
    /// Body spatial accelerations (as `v`).
    pub(crate) a: Vec<Motion>,
    /// Body forces (RNEA, local frames).
    pub(crate) f: Vec<Force>,
    /// Joint motion subspaces in world coordinates.
    pub(crate) o_s: Vec<Motion>,
    /// Their time derivatives `ᵒv_i × ᵒS_i`.
    pub(crate) o_sdot: Vec<Motion>,
    /// World-frame composite inertias (CRBA).
    pub(crate) o_ycrb: Vec<InertiaO>,
    /// 6×6 scratch: world composite inertias (Coriolis).
    pub(crate) composite_inertia: Vec<Matrix6<f64>>,
    /// 6×6 scratch: composite `B` matrices (Coriolis).
    pub(crate) composite_coriolis: Vec<Matrix6<f64>>,
    /// ABA articulated-body inertias `I^A_i` (3×3 blocks, world axes).
    pub(crate) ia: Vec<Sym6>,
    /// ABA bias forces.
    pub(crate) pa: Vec<Force>,
    /// ABA `U_i = I^A_i S_i`. `o_s` also holds ABA's world subspaces (about the first joint's origin).
    pub(crate) ia_s: Vec<Force>,
    /// ABA `D_i`, `u_i`.
    pub(crate) d: Vec<f64>,
    pub(crate) bias_torque: Vec<f64>,
    /// ABA velocity-product accelerations `c_i`.
    pub(crate) c: Vec<Motion>,
    /// `sin q_i`, `cos q_i` of the last forward pass, in groups of lanes (`algorithms::Angles`).
    pub(crate) sin: Vec<[f64; ANGLE_LANES]>,
    pub(crate) cos: Vec<[f64; ANGLE_LANES]>,
    /// Joint torques `τ` from [`crate::rnea`] (N·m or N), length n.
    pub tau: DVector<f64>,
    /// Gravity vector `G(q)` from [`crate::gravity`], length n.
    pub g: DVector<f64>,
    /// Nonlinear effects `C q̇ + G` from [`crate::nonlinear_effects`], length n.
    pub nle: DVector<f64>,
    /// Joint accelerations `q̈` from [`crate::aba`] (rad/s² or m/s²), length n.
    pub ddq: DVector<f64>,
    /// Joint-space mass matrix `M(q)` from [`crate::crba`] ([`RobotData::mass`]). Only CRBA
    /// writes it, and only the entries of each column's support path: the others are zero from
    /// creation, for the topology in `mass_parents`.
    pub(crate) mass: DMatrix<f64>,
    /// The parents of the model whose zero pattern `mass` holds (at creation `usize::MAX`, the
    /// base's marker, for every body: all of `mass` is zero then, which is every pattern).
    pub(crate) mass_parents: Vec<usize>,
    /// Coriolis matrix `C(q, q̇)` from [`crate::coriolis_matrix`] (n×n).
    pub coriolis: DMatrix<f64>,
    /// Frame Jacobian from [`crate::frame_jacobian`] (6×n, rows `[v; ω]`, LOCAL_WORLD_ALIGNED).
    pub jacobian: DMatrix<f64>,
}

impl RobotData {
    /// Buffers for `n` joints.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            li_m_i: vec![Se3::identity(); n],
            o_m_i: vec![Se3::identity(); n],
            v: vec![Motion::zero(); n],
            a: vec![Motion::zero(); n],
            f: vec![Force::zero(); n],
            o_s: vec![Motion::zero(); n],
            o_sdot: vec![Motion::zero(); n],
            o_ycrb: vec![InertiaO::default(); n],
            composite_inertia: vec![Matrix6::zeros(); n],
            composite_coriolis: vec![Matrix6::zeros(); n],
            ia: vec![Sym6::default(); n],
            pa: vec![Force::zero(); n],
            ia_s: vec![Force::zero(); n],
            d: vec![0.0; n],
            bias_torque: vec![0.0; n],
            c: vec![Motion::zero(); n],
            sin: vec![[0.0; ANGLE_LANES]; n.div_ceil(ANGLE_LANES)],
            cos: vec![[1.0; ANGLE_LANES]; n.div_ceil(ANGLE_LANES)],
            tau: DVector::zeros(n),
            g: DVector::zeros(n),
            nle: DVector::zeros(n),
            ddq: DVector::zeros(n),
            mass: DMatrix::zeros(n, n),
            mass_parents: vec![usize::MAX; n],
            coriolis: DMatrix::zeros(n, n),
            jacobian: DMatrix::zeros(6, n),
        }
    }

    /// Joint-space mass matrix `M(q)` of the last [`crate::crba`] (n×n, symmetric, both halves
    /// filled; kg·m², kg·m or kg), zero before the first.
    pub fn mass(&self) -> &DMatrix<f64> {
        &self.mass
    }

    /// Number of joints these buffers are sized for.
    pub fn dof(&self) -> usize {
        self.n
    }
}
