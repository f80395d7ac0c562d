//! JSON-Schema types of the planning sections (`[task]`, `[impedance]`, `[human]`, `[cost]`,
//! `[planner]`): they mirror what the parser (`convert.rs`, `build.rs`) accepts, key for key, and
//! are used for the schema only (the parser keeps its span-carrying raw structs). The `hrc` facade
//! assembles the schema of the whole scenario from these and the later stages' settings types.
//!
//! Only simple bounds are in the schema; sizes against `task.dim` and the matrix conditions
//! (invertible, definite, controllable) are checked by `hrc check` alone.

#![allow(dead_code)] // the fields exist for their schema

use std::borrow::Cow;

use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};

/// `[task]`: the horizon, the start and goal states and the task frame.
#[derive(JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TaskSection {
    /// Task-space dimension `n_e`: 1, 2 or 3.
    #[schemars(range(min = 1, max = 3))]
    dim: i64,
    /// Start time, s.
    #[schemars(extend("default" = 0.0))]
    t0: Option<f64>,
    /// End time, s; greater than `t0`.
    tf: f64,
    /// Start position `x_imp(t0)`, m (`n_e` numbers, world frame).
    x0: Vec<f64>,
    /// Goal position `x_imp(tf)`, m (`n_e` numbers, world frame).
    xf: Vec<f64>,
    /// Start velocity, m/s (`n_e` numbers; default zeros).
    v0: Option<Vec<f64>>,
    /// Goal velocity, m/s (`n_e` numbers; default zeros).
    vf: Option<Vec<f64>>,
    /// Start human force, N (`n_e` numbers; default zeros).
    fh0: Option<Vec<f64>>,
    /// Goal human force, N (`n_e` numbers; default zeros).
    fhf: Option<Vec<f64>>,
    /// State blocks left free at `tf` (their goal values are ignored). Default none.
    free_terminal: Option<Vec<StateBlockName>>,
    /// World position of the task frame's origin, m (`n_e` numbers; default zeros), or `"goal"`
    /// (= `xf`).
    origin: Option<Origin>,
}

/// A block of the state `X = [x, v, f_h]`.
#[derive(JsonSchema)]
#[serde(rename_all = "snake_case")]
enum StateBlockName {
    /// Position.
    X,
    /// Velocity.
    V,
    /// Human force.
    Fh,
}

/// `task.origin`: a position or the goal.
#[derive(JsonSchema)]
#[serde(untagged)]
enum Origin {
    /// World position, m.
    Position(Vec<f64>),
    /// The goal `task.xf`.
    Goal(GoalWord),
}

/// The word `"goal"`.
#[derive(JsonSchema)]
#[serde(rename_all = "snake_case")]
enum GoalWord {
    /// `origin = "goal"`.
    Goal,
}

/// `[impedance]`: the robot impedance `M_imp ẍ + B_imp ẋ + K_imp x = f_h` (paper eq. 3).
#[derive(JsonSchema)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
pub struct ImpedanceSection {
    /// Apparent mass `M_imp`, kg (`n_e×n_e`, invertible).
    M: Matrix,
    /// Damping `B_imp`, N·s/m (`n_e×n_e`).
    B: Matrix,
    /// Stiffness `K_imp`, N/m (`n_e×n_e`).
    K: Matrix,
}

/// `[human]`: the human model `K_d ḟ_h + K_p f_h = k_e x_d` (paper eq. 5).
#[derive(JsonSchema)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
pub struct HumanSection {
    /// Human damping gain `K_d`, s (`n_e×n_e`, invertible).
    Kd: Matrix,
    /// Human stiffness gain `K_p`, dimensionless (`n_e×n_e`).
    Kp: Matrix,
    /// Human control gain `k_e`, N/m (`n_e×n_e`).
    ke: Matrix,
}

/// `[cost]`: `E = ½∫(XᵀQX + uᵀRu + 2XᵀSu) dt` (paper eq. 9).
#[derive(JsonSchema)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
pub struct CostSection {
    /// State weight `Q` (`3n_e×3n_e`, symmetric positive semidefinite).
    Q: Matrix,
    /// Input weight `R` (`n_e×n_e`, symmetric positive definite).
    R: Matrix,
    /// Cross weight `S` (`3n_e×n_e`). Default none.
    S: Option<Matrix>,
}

/// `[planner]`: the iDRE integration (all optional).
#[derive(JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlannerSection {
    /// Sweep direction (docs/DERIVATION.md §4).
    #[schemars(extend("default" = "forward"))]
    method: Option<PlannerMethod>,
    /// Relative tolerance of the error control, in (0, 0.1] (unchecked with `fixed_step`).
    #[schemars(extend("default" = 1e-10))]
    rtol: Option<f64>,
    /// Absolute tolerance of the error control, > 0 (unchecked with `fixed_step`).
    #[schemars(extend("default" = 1e-12))]
    atol: Option<f64>,
    /// A fixed step instead of error control, s. Default none.
    #[schemars(extend("exclusiveMinimum" = 0))]
    fixed_step: Option<f64>,
    /// Step budget per integration (status `max-steps-reached` beyond it).
    #[schemars(range(min = 1), extend("default" = 1_000_000))]
    max_steps: Option<i64>,
    /// Worst allowed condition number of the costate solve.
    #[schemars(extend("exclusiveMinimum" = 1, "default" = 1e13))]
    max_condition: Option<f64>,
}

/// `planner.method`.
#[derive(JsonSchema)]
#[serde(rename_all = "kebab-case")]
enum PlannerMethod {
    /// Backward sweep.
    Backward,
    /// Forward sweep (default).
    Forward,
    /// Both sweeps.
    TwoSweep,
}

/// A matrix key: constant (rows, `{ diag = [...] }` or a scalar meaning scalar × I) or
/// time-varying (`{ times, values, interp }`), as `convert.rs` reads it.
pub(crate) struct Matrix;

impl JsonSchema for Matrix {
    fn schema_name() -> Cow<'static, str> {
        "Matrix".into()
    }

    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let constant = generator.subschema_for::<ConstantMatrix>();
        json_schema!({
            "description": "A matrix: constant (rows, { diag = [...] } or a number meaning number × I), or time-varying { times = [...], values = [...], interp = ... }.",
            "anyOf": [
                constant,
                {
                    "description": "Time-varying: strictly increasing knot times (s), one constant matrix per knot; the end values are held outside the knots.",
                    "type": "object",
                    "properties": {
                        "times": { "description": "Knot times, s.", "type": "array", "items": { "type": "number" } },
                        "values": { "description": "One constant matrix per knot.", "type": "array", "items": constant },
                        "interp": {
                            "description": "Interpolation between knots: linear (default), hold (zero-order hold) or smooth (quintic smoothstep, C²).",
                            "enum": ["linear", "hold", "smooth"],
                            "default": "linear"
                        }
                    },
                    "required": ["times", "values"],
                    "additionalProperties": false
                }
            ]
        })
    }
}

/// A constant matrix.
struct ConstantMatrix;

impl JsonSchema for ConstantMatrix {
    fn schema_name() -> Cow<'static, str> {
        "ConstantMatrix".into()
    }

    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": "A constant matrix: a number (number × I, square only), rows [[...], ...] or { diag = [...] } (square only).",
            "anyOf": [
                { "type": "number" },
                {
                    "type": "array",
                    "minItems": 1,
                    "items": { "type": "array", "minItems": 1, "items": { "type": "number" } }
                },
                {
                    "type": "object",
                    "properties": { "diag": { "type": "array", "minItems": 1, "items": { "type": "number" } } },
                    "required": ["diag"],
                    "additionalProperties": false
                }
            ]
        })
    }
}
