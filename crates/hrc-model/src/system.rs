//! The linear time-varying (LTV) system seen by the planner.

use nalgebra::SMatrix;

/// The coefficients of an LTV optimal control problem at one instant:
/// `Ẋ = A X + B u` with running cost `½ (Xᵀ Q X + 2 Xᵀ S u + uᵀ R u)`.
///
/// Sizes: `A, Q` are `N×N`, `B, S` are `N×M`, `R` is `M×M`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(non_snake_case)]
pub struct Coefficients<const N: usize, const M: usize> {
    /// State matrix `A(t)` (paper eq. `xdot`).
    pub A: SMatrix<f64, N, N>,
    /// Input matrix `B(t)` (paper eq. `xdot`).
    pub B: SMatrix<f64, N, M>,
    /// State weight `Q(t)`, symmetric positive semidefinite (paper eq. `ZEqnNum481895`).
    pub Q: SMatrix<f64, N, N>,
    /// Input weight `R(t)`, symmetric positive definite.
    pub R: SMatrix<f64, M, M>,
    /// Cross weight `S(t)` (the first arXiv version's `2 Xᵀ S u` term); zero when absent.
    pub S: SMatrix<f64, N, M>,
}

/// A linear time-varying system with quadratic cost, of state dimension `N` and input dimension `M`.
///
/// Implementors must be cheap to evaluate: the planner calls [`LtvSystem::coefficients`] at every
/// Runge–Kutta stage.
pub trait LtvSystem<const N: usize, const M: usize>: Send + Sync {
    /// The coefficients at time `t` (seconds), evaluated with the formula of the parameter piece that
    /// contains `t_ref`. An integrator passes the midpoint of its current step, so that a parameter that
    /// jumps at a knot is seen from the correct side at the step's end points.
    fn coefficients(&self, t: f64, t_ref: f64) -> Coefficients<N, M>;

    /// [`LtvSystem::coefficients`] by reference: the same values, without returning them by copy
    /// (800 bytes for `N = 6, M = 2`). A system that holds them (time-invariant, or a cached
    /// region) returns its own; the default writes them into `scratch` and returns that.
    ///
    /// **Contract:** coefficients returned from the system's own storage (any reference other
    /// than `scratch`) keep their values for as long as the system lives. The online planner's
    /// tick relies on it: a stage whose coefficients come from the same address of the same
    /// system as in the previous tick reuses its Hamiltonian data without comparing them. Safe
    /// Rust gives this for storage that is not behind a cell; a system whose coefficients change
    /// (e.g. tuned at run time) writes them into `scratch`.
    #[inline]
    fn coefficients_ref<'a>(
        &'a self,
        t: f64,
        t_ref: f64,
        scratch: &'a mut Coefficients<N, M>,
    ) -> &'a Coefficients<N, M> {
        *scratch = self.coefficients(t, t_ref);
        scratch
    }

    /// Times (seconds) at which a coefficient may jump or have a kink. Integrators never step across one.
    fn breakpoints(&self) -> &[f64];

    /// True when the coefficients do not depend on time; callers may then evaluate them once.
    fn is_time_invariant(&self) -> bool {
        false
    }
}

/// The human's impedance at a time: `K_d` (s), `K_p` (1), `k_h = −k_e` (N/m), in the human model
/// `K_d ḟ_h + K_p f_h = k_h (x* − x)` (eq. `4` with `x_d = x − x*`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains<const NE: usize> {
    /// `K_d`.
    pub kd: SMatrix<f64, NE, NE>,
    /// `K_p`.
    pub kp: SMatrix<f64, NE, NE>,
    /// `k_h`.
    pub kh: SMatrix<f64, NE, NE>,
}
