//! What a background worker's wake costs the waking thread (docs/ONLINE.md §3.2, the default of
//! `online.background_poll_period`): a worker parks as `hrc-planner`'s background worker does, and
//! the main thread unparks it 200 times, 8 ms apart (the worker is asleep each time and then busy
//! for 3 ms, as a re-sweep is), timing each `Thread::unpark` call alone. Prints the median, the 90th
//! percentile and the maximum. A measurement, not a test: run it on the machine in question.
//!
//!   cargo run --release -p hrc-planner --example wake_cost
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

fn main() {
    let request = Arc::new(AtomicBool::new(false));
    let stop = Arc::new(AtomicBool::new(false));
    let (r, s) = (request.clone(), stop.clone());
    let worker = std::thread::spawn(move || {
        while !s.load(Ordering::Acquire) {
            std::thread::park();
            if r.swap(false, Ordering::AcqRel) {
                let busy = Instant::now();
                while busy.elapsed() < Duration::from_millis(3) {}
            }
        }
    });
    let mut us = Vec::with_capacity(200);
    for _ in 0..200 {
        std::thread::sleep(Duration::from_millis(8));
        request.store(true, Ordering::Release);
        let t = Instant::now();
        worker.thread().unpark();
        us.push(t.elapsed().as_secs_f64() * 1e6);
    }
    stop.store(true, Ordering::Release);
    worker.thread().unpark();
    worker.join().expect("the worker");
    us.sort_by(f64::total_cmp);
    println!(
        "Thread::unpark of a parked worker, 200 wakes: p50 {:.2} µs, p90 {:.2} µs, max {:.2} µs",
        us[100], us[180], us[199]
    );
}
