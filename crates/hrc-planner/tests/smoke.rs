mod common;
use common::*;
use hrc_planner::*;

#[test]
fn smoke_paper() {
    for tf in [2.0, 10.0, 100.0] {
        for method in [Method::TwoSweep, Method::Forward, Method::Backward] {
            let s = RiccatiSettings { method, ..Default::default() };
            let t = std::time::Instant::now();
            let p = plan_interaction(&paper_model(), &paper_boundary(tf), &s).unwrap();
            let ts = time_grid(0.0, tf, 0.001).unwrap();
            let rows = p.sample(&ts);
            eprintln!("tf {tf} {method:?}: {:?} cost {} stats {:?} time {:?} finite {}", p.status(), p.cost(), p.stats(), t.elapsed(), rows.iter().all(|x| x.is_finite()));
        }
    }
}
