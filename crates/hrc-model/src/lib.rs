//! # hrc-model
//!
//! The unified human–robot interaction model of the paper "Adaptive Trajectory Optimization for
//! Task-Specific Human-Robot Collaboration" (Rahimi Nohooji & Voos), Section III: the human impedance
//! model (eq. `4`) and the robot impedance model (eq. `impedance_model`) merged into one linear
//! time-varying system `Ẋ = A(t) X + B(t) u` (eq. `xdot`), with `X = [x_imp; ẋ_imp; f_h]`.
//!
//! The crate knows nothing of files or robots. It provides
//! - [`MatrixSchedule`]: constant or time-varying parameter matrices;
//! - [`InteractionModel`]: the validated model, and [`InteractionSystem`], its fixed-size form;
//! - [`LtvSystem`]: the interface the planner integrates;
//! - [`Boundary`]: start and goal states with free terminal components;
//! - [`linalg`]: allocation-free fixed-size LU;
//! - [`bounded`]: the representable range of parameters and iteration-bounded decompositions.
#![allow(non_snake_case)]

pub mod bounded;
mod error;
mod interaction;
pub mod linalg;
pub mod rk4;
mod schedule;
pub mod simd;
mod system;

pub use error::ModelError;
pub use interaction::{
    Boundary, Cost, Human, Impedance, InteractionModel, InteractionSystem, StateBlock,
    MAX_CONDITION,
};
pub use schedule::{Interp, MatrixSchedule};
pub use system::{Coefficients, Gains, LtvSystem};
