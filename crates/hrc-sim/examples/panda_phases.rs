//! Wall-time breakdown of the 10 s Panda hand-over run (plan, reference, closed loop):
//! `cargo run --release -p hrc-sim --example panda_phases`.
use std::time::Instant;

use hrc_control::build_controller;
use hrc_sim::{run_closed_loop, JointTrajectory, ReferenceOptions};

#[path = "../benches/common/panda10.rs"]
mod panda10;

fn main() {
    let p = panda10::panda10();
    let (sc, cs, ss) = (&p.scenario, &p.controller, &p.sim);
    let robot = p.robot.build().unwrap();
    let reps = 30;
    let (mut tp, mut tr, mut tl) = (vec![], vec![], vec![]);
    for _ in 0..reps {
        let t = Instant::now();
        let plan = sc.plan().unwrap();
        tp.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let r = JointTrajectory::build(
            &plan,
            &robot,
            ss.dt,
            10_001,
            &ReferenceOptions::from_sim(ss),
        )
        .unwrap();
        tr.push(t.elapsed().as_secs_f64());
        std::hint::black_box(r);
        let t = Instant::now();
        let mut ctl = build_controller(cs, &robot, ss.dt).unwrap();
        let res = run_closed_loop(&plan, &robot, &robot, ctl.as_mut(), ss).unwrap();
        tl.push(t.elapsed().as_secs_f64());
        std::hint::black_box(res);
    }
    let med = |v: &mut Vec<f64>| {
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        v[v.len() / 2] * 1e3
    };
    let (p, r, l) = (med(&mut tp), med(&mut tr), med(&mut tl));
    println!("plan {p:.2} ms, reference {r:.2} ms, closed loop incl. reference {l:.2} ms, loop only {:.2} ms", l - r);
}
