//! The flop floor of a plan without free components (docs/BENCHMARKS.md, "Planner against its
//! flop floor"): the floating-point operations of the method's formulas, at the steps a solve
//! took, for `N = 6` states and `M = 2` inputs (the paper scenario, `n_e = 2`).
//!
//! Counted: every multiply, add, subtract, divide and square root of the formulas as
//! `crates/hrc-planner/src/{sweep,dopri5,integrator}.rs` evaluate them (a dense `r×k` by `k×c`
//! product is `r·c·(2k − 1)`). Not counted: negations, `abs`, `max`, comparisons, the mapping of
//! the integration variable to time, the sign flip of a backward integration, the step-size
//! controller's few scalars, and the costate solve at `tf` (one 6×6 LU, under 0.02 %).

/// States `N` and inputs `M` of the paper scenario.
const N: u64 = 6;
const M: u64 = 2;

/// A dense `r×k` by `k×c` product.
pub const fn matmul(r: u64, k: u64, c: u64) -> u64 {
    r * c * (2 * k - 1)
}

/// `Ṗ = ÃP + (ÃP)ᵀ + (PQ̃)P − G` (three products, three sums) and `V̇ = ÃV + (PQ̃)V`.
pub const fn sweep_rhs() -> u64 {
    3 * matmul(N, N, N) + 3 * N * N + 2 * matmul(N, N, 1) + N
}

/// Hairer's dense output at `θ`: `θ` itself (2), the weights `1 − θ`, `θ(1 − θ)`, `·θ`, `·²` (4), and
/// `r0 + θ r1 + a r2 + aθ r3 + a² r4` over the `d` entries (5 multiplies and 4 adds each).
pub const fn dense_eval(d: u64) -> u64 {
    2 + 4 + 9 * d
}

/// Entries of the sweep state `(P, V)` and of the costate pair `(λ, X)`.
pub const SWEEP: u64 = N * N + N;
pub const COSTATE: u64 = 2 * N;

/// `ŷ = Pλ + V`, `λ̇ = −Q̃ŷ − Ãᵀλ`, `Ẋ = Ãŷ − Gλ`, with `(P, V)` from the sweep's dense output at the
/// stage's time.
pub const fn costate_rhs() -> u64 {
    dense_eval(SWEEP) + (matmul(N, N, 1) + N) + 2 * (2 * matmul(N, N, 1) + N)
}

/// One Dormand–Prince trial on `d` entries with the error norm over `e` of them: the inputs of
/// stages 2–6 and `y1` (20 terms of a multiply and an add per entry), the embedded error (6 terms),
/// its weighted norm (`atol + rtol·|y|`, a divide, a square and a sum per entry; the mean and the
/// root), and six right-hand sides (FSAL: `k7` is the next step's `k1`).
pub const fn trial(d: u64, e: u64, rhs: u64) -> u64 {
    40 * d + 12 * d + (5 * e + 2) + 6 * rhs
}

/// An accepted step's dense-output coefficients (`y1 − y`, `h k1 − Δ`, `Δ − h k7 − b`, and the
/// 6-term `r5`: 22 flops per entry), plus `project` (the symmetric part of `P`) for the sweep.
pub const fn accepted_extra(d: u64, project: u64) -> u64 {
    22 * d + project
}

/// The start of an integration: `k1`, Hairer's `HINIT` (three norms, `y + h0 f0`, `f1 − f0`, one
/// more right-hand side).
pub const fn start(d: u64, e: u64, rhs: u64) -> u64 {
    2 * rhs + 3 * (5 * e + 2) + 4 * d
}

/// One sample: the costate pair's dense output and `u = −R⁻¹(Bᵀλ + SᵀX)`.
pub const fn sample() -> u64 {
    dense_eval(COSTATE) + 2 * matmul(M, N, 1) + M + matmul(M, M, 1)
}

/// The flops of a solve and of its sampling. The plan's statistics give the rejected trials of
/// both integrations together, so the solve is a range: all of them in the costate integration
/// (`solve_min`) or all in the sweep (`solve_max`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FlopCount {
    pub solve_min: u64,
    pub solve_max: u64,
    pub sampling: u64,
}

/// The count for a forward-convention solve with these step counts, sampled `samples` times.
pub fn count(forward_steps: u64, costate_steps: u64, rejected: u64, samples: u64) -> FlopCount {
    let sweep_trial = trial(SWEEP, SWEEP, sweep_rhs());
    let costate_trial = trial(COSTATE, N, costate_rhs());
    let accepted = forward_steps * (sweep_trial + accepted_extra(SWEEP, N * (N - 1)))
        + costate_steps * (costate_trial + accepted_extra(COSTATE, 0))
        + start(SWEEP, SWEEP, sweep_rhs())
        + start(COSTATE, N, costate_rhs());
    FlopCount {
        solve_min: accepted + rejected * costate_trial,
        solve_max: accepted + rejected * sweep_trial,
        sampling: samples * sample(),
    }
}
