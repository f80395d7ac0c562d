//! # hrc-planner
//!
//! Optimal human–robot collaboration trajectories by the inverse differential Riccati equation (iDRE),
//! paper Section III, eqs. `X_optimal`, `P`, `V`, with the corrections and robustness measures described
//! in `docs/DERIVATION.md`:
//! - the typo in eq. `P` is corrected (`−B R⁻¹ Bᵀ`, not `−P B R⁻¹ Bᵀ P`);
//! - `P⁻¹` is never formed where `P` vanishes: the costate is integrated in the stable direction from
//!   the unpinned end ([`Method::Forward`], the default, and [`Method::Backward`]), or a forward and a
//!   backward sweep are combined algebraically (`λ = (P_f − P_b)⁻¹ (V_b − V_f)`, [`Method::TwoSweep`]),
//!   all stable for any horizon, including the paper's open-loop unstable scenario;
//! - terminal components may be free (`λ_i(tf) = 0`), and the cost may have a cross term `S`.
//!
//! ```
//! use std::sync::Arc;
//! use hrc_model::{Boundary, Coefficients, LtvSystem};
//! use hrc_planner::{solve, LtvProblem, RiccatiSettings};
//! use nalgebra::{DVector, Matrix1, Matrix2, Vector2};
//!
//! // A double integrator ẍ = u, from rest at 0 to rest at 1 in 1 s, minimizing ½∫u².
//! struct DoubleIntegrator;
//! impl LtvSystem<2, 1> for DoubleIntegrator {
//!     fn coefficients(&self, _t: f64, _t_ref: f64) -> Coefficients<2, 1> {
//!         Coefficients { A: Matrix2::new(0.0, 1.0, 0.0, 0.0), B: Vector2::new(0.0, 1.0),
//!                        Q: Matrix2::zeros(), R: Matrix1::new(1.0), S: Vector2::zeros() }
//!     }
//!     fn breakpoints(&self) -> &[f64] { &[] }
//!     fn is_time_invariant(&self) -> bool { true }
//! }
//! let problem = LtvProblem {
//!     system: Arc::new(DoubleIntegrator),
//!     boundary: Boundary { t0: 0.0, tf: 1.0, x0: DVector::from_vec(vec![0.0, 0.0]),
//!                          xf: DVector::from_vec(vec![1.0, 0.0]), free_terminal: vec![false; 2] },
//! };
//! let plan = solve(&problem, &RiccatiSettings::default()).unwrap();
//! assert!(plan.status().is_ok());
//! // Closed form: x(t) = 3t² − 2t³, u(t) = 6 − 12t, E = ½∫u² = 6.
//! let p = plan.eval(0.25, &mut Default::default());
//! assert!((p.x[0] - (3.0 * 0.0625 - 2.0 * 0.015625)).abs() < 1e-9);
//! assert!((plan.cost() - 6.0).abs() < 1e-9);
//! ```
#![allow(non_snake_case)]

mod checkpoint;
mod dopri5;
mod dynamic;
mod error;
mod grid;
mod integrator;
mod memory;
mod online;
mod plan;
mod products;
mod settings;
mod sliced;
mod solve;
mod sweep;
mod work;

pub use dynamic::{plan_interaction, AnyPlan, PlanSample, TaskPoint, TaskSeries};
pub use error::PlanError;
pub use grid::SampleGrid;
pub use memory::{solve_memory, SolveMemory};
pub use online::{
    BackgroundWake, OnlinePlanner, ResweepProgress, Tick, TickMode, DEFAULT_RESWEEP_CAPACITY,
};
pub use plan::{
    time_grid, Cursor, FeedbackLaw, Horizon, LtvProblem, Plan, PlanPoint, PlanPointWithRate,
    PlanStats, PlanStatus,
};
pub use settings::{Method, RiccatiSettings, StepControl};
pub use solve::{solve, solve_into};
