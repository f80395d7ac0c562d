//! The paper plan's flop floor (issue #29 item 4; docs/BENCHMARKS.md, "Planner against its flop
//! floor"): the count of `tests/common/flops.rs` at the steps the paper solve takes, and the
//! figures the docs state. The bench `benches/flop_floor.rs` divides it by the core's measured
//! peak rate.

mod common;
#[path = "common/flops.rs"]
mod flops;
use common::paper_plan;
use hrc_planner::{time_grid, Method};

#[test]
fn the_paper_plans_flop_count_is_the_documented_one() {
    let plan = paper_plan(Method::Forward);
    let st = plan.stats();
    let steps = (st.forward_steps, st.costate_steps, st.rejected_steps);
    assert_eq!(steps, (260, 399, 5), "{st:?}");
    // The count's right-hand sides are the solver's own: six per trial step, and two at the start
    // of each of the two integrations (k1 and HINIT's).
    assert_eq!(st.rhs_evals, 6 * (260 + 399 + 5) + 2 * 2);
    let samples = time_grid(0.0, 10.0, 1e-3).unwrap().len();
    assert_eq!(samples, 10_001);
    // The per-operation figures of the docs' table.
    assert_eq!(flops::sweep_rhs(), 1434);
    assert_eq!(flops::costate_rhs(), 732);
    assert_eq!(
        flops::trial(flops::SWEEP, flops::SWEEP, flops::sweep_rhs()),
        11_000
    );
    assert_eq!(flops::trial(flops::COSTATE, 6, flops::costate_rhs()), 5048);
    assert_eq!(flops::sample(), 166);
    assert_eq!(flops::accepted_extra(flops::SWEEP, 30), 954);
    assert_eq!(flops::accepted_extra(flops::COSTATE, 0), 264);
    let c = flops::count(260, 399, 5, samples as u64);
    assert_eq!(
        (c.solve_min, c.solve_max, c.sampling),
        (5_258_048, 5_287_808, 1_660_166)
    );
    // The docs' whole plan, 6.92–6.95 M.
    let whole = (c.solve_min + c.sampling, c.solve_max + c.sampling);
    assert_eq!(whole, (6_918_214, 6_947_974));
}
