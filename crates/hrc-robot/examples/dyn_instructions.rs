//! Fixed dynamics workloads for the instruction-count regression check (`scripts/instructions.sh`
//! runs this under `valgrind --tool=callgrind --toggle-collect='*measured_*'`, like
//! `crates/hrc-sim/examples/instructions.rs`): only the instructions inside a `measured_*`
//! function count. Each workload is deterministic (fixed inputs, no clock, no randomness) and runs
//! a fixed number of iterations; the script divides by it.
//!
//! `cargo run --release -p hrc-robot --example dyn_instructions -- <workload>` prints the
//! iteration count and a checksum. Workloads: `panda_crba`, `panda_aba`, `panda_taskinertia`
//! (Panda, 1 000 varying states; `panda_rnea` is the `rnea` workload of hrc-sim's example),
//! `tree_rnea`, `tree_crba`, `tree_aba`, `tree_taskinertia` (the 33-DOF
//! `fixtures/robot/trees/urdf/tree100.urdf`, 200 varying states; `taskinertia` is
//! `InverseTaskInertia::update`, `J M⁻¹ Jᵀ` of the end-effector frame's position rows), and
//! `<model>_rnea`, `<model>_crba`, `<model>_aba` for the generated scaling models
//! `chainN` / `branchN`, N in 7, 15, 30, 45, 60 (`fixtures/robot/scaling/urdf`, 100 varying states).

use std::hint::black_box;
use std::process::ExitCode;

use hrc_robot::{aba, crba, rnea, InverseTaskInertia, RobotData, RobotModel};

/// `count` states `[q, q̇, q̈]` of `n` joints that vary deterministically.
fn states(n: usize, count: usize) -> Vec<[Vec<f64>; 3]> {
    let val = |k: usize, s: f64| s * ((k as f64) * 0.618_034).fract().mul_add(2.0, -1.0);
    (0..count)
        .map(|c| {
            let v = |off: usize, s: f64| (0..n).map(|i| val(c * n + i + off, s)).collect();
            [v(0, 2.5), v(7, 2.0), v(13, 3.0)]
        })
        .collect()
}

#[inline(never)]
fn measured_rnea(m: &RobotModel, d: &mut RobotData, st: &[[Vec<f64>; 3]]) -> f64 {
    st.iter()
        .map(|[q, dq, ddq]| black_box(rnea(m, d, q, dq, ddq).expect("rnea"))[0])
        .sum()
}

#[inline(never)]
fn measured_crba(m: &RobotModel, d: &mut RobotData, st: &[[Vec<f64>; 3]]) -> f64 {
    st.iter()
        .map(|[q, _, _]| black_box(crba(m, d, q).expect("crba"))[(0, 0)])
        .sum()
}

#[inline(never)]
fn measured_aba(m: &RobotModel, d: &mut RobotData, st: &[[Vec<f64>; 3]]) -> f64 {
    st.iter()
        .map(|[q, dq, tau]| black_box(aba(m, d, q, dq, tau).expect("aba"))[0])
        .sum()
}

/// `Λ⁻¹ = J M⁻¹ Jᵀ` of the end-effector frame's position rows (the safety check's effective
/// mass).
#[inline(never)]
fn measured_taskinertia(m: &RobotModel, d: &mut RobotData, st: &[[Vec<f64>; 3]]) -> f64 {
    let mut t = InverseTaskInertia::new(m, m.ee_frame(), 3).expect("task inertia");
    st.iter()
        .map(|[q, _, _]| {
            t.update(m, d, q).expect("update");
            black_box(t.matrix())[(0, 0)]
        })
        .sum()
}

/// `dump`: every output of RNEA, `nonlinear_effects`, CRBA and ABA at 20 states of each model,
/// at full precision (to compare two builds' numbers bit for bit).
fn dump(models: &[(&str, RobotModel)]) {
    for (name, m) in models {
        let mut d = m.create_data();
        for (k, [q, dq, ddq]) in states(m.dof(), 20).iter().enumerate() {
            let tau = rnea(m, &mut d, q, dq, ddq).expect("rnea").clone();
            let nle = hrc_robot::nonlinear_effects(m, &mut d, q, dq)
                .expect("nle")
                .clone();
            let mass = crba(m, &mut d, q).expect("crba").clone();
            let acc = aba(m, &mut d, q, dq, ddq).expect("aba").clone();
            for (what, v) in [("rnea", tau.as_slice()), ("nle", nle.as_slice())] {
                println!("{name} {k} {what} {v:?}");
            }
            println!("{name} {k} crba {:?}", mass.as_slice());
            println!("{name} {k} aba {:?}", acc.as_slice());
        }
    }
}

const WORKLOADS: &str = "expected MODEL_ALG with MODEL one of panda, tree, chainN, branchN \
    (N in 7, 15, 30, 45, 60) and ALG one of rnea, crba, aba, taskinertia";

/// The model and state count of a workload `MODEL_ALG`, `None` for an unknown name.
fn workload_model(w: &str) -> Option<(RobotModel, usize)> {
    let (name, alg) = w.rsplit_once('_')?;
    if !matches!(alg, "rnea" | "crba" | "aba" | "taskinertia") {
        return None;
    }
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/robot");
    match name {
        "panda" => Some((hrc_robot::sample_models::panda().expect("panda"), 1000)),
        "tree" => Some((
            RobotModel::from_urdf_file(format!("{dir}/trees/urdf/tree100.urdf")).expect("tree100"),
            200,
        )),
        _ => {
            let size = name
                .strip_prefix("chain")
                .or_else(|| name.strip_prefix("branch"))?;
            if !["7", "15", "30", "45", "60"].contains(&size) {
                return None;
            }
            let path = format!("{dir}/scaling/urdf/{name}.urdf");
            Some((
                RobotModel::from_urdf_file(&path).expect("scaling model"),
                100,
            ))
        }
    }
}

fn main() -> ExitCode {
    let w = std::env::args().nth(1).unwrap_or_default();
    if w == "dump" {
        let tree = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../fixtures/robot/trees/urdf/tree100.urdf"
        );
        dump(&[
            ("panda", hrc_robot::sample_models::panda().expect("panda")),
            ("tree", RobotModel::from_urdf_file(tree).expect("tree100")),
        ]);
        return ExitCode::SUCCESS;
    }
    let Some((model, count)) = workload_model(&w) else {
        eprintln!("dyn_instructions: unknown workload {w:?}; {WORKLOADS}");
        return ExitCode::from(2);
    };
    let st = states(model.dof(), count);
    let mut d = model.create_data();
    let sum = match w.rsplit('_').next() {
        Some("rnea") => measured_rnea(&model, &mut d, &st),
        Some("crba") => measured_crba(&model, &mut d, &st),
        Some("aba") => measured_aba(&model, &mut d, &st),
        Some("taskinertia") => measured_taskinertia(&model, &mut d, &st),
        _ => {
            eprintln!("dyn_instructions: unknown workload {w:?}; {WORKLOADS}");
            return ExitCode::from(2);
        }
    };
    println!("{w}: iterations {count} checksum {sum:.6e}");
    ExitCode::SUCCESS
}
