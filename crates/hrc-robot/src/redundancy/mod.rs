//! Redundancy resolution: a differential-IK joint reference `q_d(t), q̇_d(t), q̈_d(t)` for a
//! position task of dimension `n_e` (1–3) on an `n`-joint arm (`n > n_e`: Panda 7 − 3 = 4 and
//! UR5 6 − 3 = 3 redundant degrees of freedom). The math is in `docs/PANDA.md` §1.
//!
//! **Velocity law** (closed-loop inverse kinematics, Siciliano 1990; null-space projection,
//! Liégeois 1977):
//!
//! ```text
//! q̇_d = F(t, q_d) = J⁺ (ẋ_d + K_p (x_d − p(q_d))) + (I − J⁺J) q̇_0,    q̇_0 = −k_null Λ ∇H(q_d)
//! J⁺  = Jᵀ (J Jᵀ + λ² I)⁻¹,   λ² = 0 if σ_min ≥ ε,  λ² = (1 − (σ_min/ε)²) λ_max² otherwise
//! H   = ½ Σ w_i ((q_i − q_rest,i)/r_i)²  +  ½ w_lim Σ ((q_i − b_i)/δ_i)² on the limit bands
//! ```
//!
//! with `J` the `n_e×n` position Jacobian of the task frame, `p(q)` its position, `r_i` the range
//! of joint `i`, `δ_i = limit_band · r_i` the width of the band next to each limit where the
//! limit term is active (`b_i` the inner edge of the band), and `Λ = diag(r_i²)`, so that
//! `k_null` is a rate (1/s): far from the limits `q̇_0,i = −k_null w_i (q_i − q_rest,i)`.
//! The damping `λ` ramps up continuously below `σ_min = ε` (Nakamura & Hanafusa 1986,
//! Chiaverini 1997), so `F` is continuous and never NaN.
//!
//! **Integration and consistency.** `q_d` solves the ODE `q̇_d = F(t, q_d)` with classical RK4
//! at the sample step `Δt` (local error `O(Δt⁵)`), the task `x_d, ẋ_d` between samples taken from
//! the quintic Hermite interpolant of the samples `(x_d, ẋ_d, ẍ_d)`. The returned velocity is
//! the ODE's right-hand side at the sample, `q̇_d,k = F(t_k, q_d,k)`, and the acceleration its
//! exact total time derivative along the flow, `q̈_d = ∂F/∂t + (∂F/∂q) q̇_d`, evaluated as the
//! central directional difference
//! `q̈_d,k = [F(t_k + h, q_k + h q̇_k) − F(t_k − h, q_k − h q̇_k)] / (2h)` (`h = 10⁻⁵ s`,
//! truncation `O(h²)`, rounding `O(ε_mach/h)`). It therefore includes every term that the
//! textbook formula `J⁺(ẍ_d − J̇q̇ + K_p(ẋ_d − Jq̇)) + d/dt[(I − J⁺J) q̇_0]` has, also the
//! derivatives of the damping and of the projector. The three signals are mutually consistent:
//! the central difference of `q_d` matches `q̇_d` and that of `q̇_d` matches `q̈_d` to `O(Δt²)`.
//!
//! **Limits.** The null-space limit term keeps joints away from the URDF position limits;
//! any excursion beyond a limit is recorded in [`RedundancyStats::limit_violations`] (never
//! clamped, which would break the task and the consistency). Velocities above the URDF limits
//! are recorded, or — with [`VelocityLimitPolicy::Scale`] — `F` is scaled uniformly by
//! `s = min(1, min_i v_max,i / |F_i|)` (a continuous map, so consistency holds), at the price of
//! task error, which is then reported.
//!
//! **Resumable.** [`RedundancyResolver`] takes the task samples a chunk at a time and returns each
//! knot as soon as the samples it reads are in (up to two samples ahead), keeping only those task
//! pieces, `q_d` and the running statistics: a long reference in bounded memory, bit-identical to
//! [`resolve_redundancy`] (which is the resolver fed sample by sample).

mod law;
mod record;
mod resolve;
mod resolver;
mod result;
mod samples;
mod settings;
mod stepping;
mod tick;

pub use law::posture_cost;
pub use resolve::resolve_redundancy;
pub use resolver::{KnotSeries, RedundancyResolver, RedundancySummary, ResolverProblem};
pub use result::{
    LimitKind, LimitViolation, RedundancyProblem, RedundancyResult, RedundancyStats,
    RedundancyStatus,
};
pub use samples::TaskReferenceSamples;
pub use settings::{RedundancySettings, VelocityLimitPolicy};
pub use tick::{RedundancyStep, TaskReferencePoint, TaskReferenceStep};
