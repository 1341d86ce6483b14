//! The cost of handing a parallel loop to the step threads: [`Team::run`] against a rayon
//! `join` inside the pool, for loops of no work, ~5 µs and ~50 µs per thread.
//!
//! `cargo run --release -p quadron-sim --example team_latency`
//!
//! Each line prints the time per loop on two threads and the time of one thread's half alone;
//! the difference is what a hand-off costs. (Session 8, 2-core host: 0.4 µs for the team and
//! 1.9 µs for rayon at 5 µs of work.)

use quadron_sim::world::team::Team;
use std::hint::black_box;
use std::time::Instant;
/// `n` dependent multiply–adds.
fn work(n: usize) -> f64 { let mut a = 1.0f64; for _ in 0..n { a = black_box(a * 0.999999 + 1e-7); } a }
fn main() {
    let team = Team::new(2).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    for n in [0usize, 1000, 10000] {
        let reps = 20000;
        let t0 = Instant::now();
        for _ in 0..reps { team.run(&|_| { black_box(work(n)); }); }
        let tt = t0.elapsed().as_secs_f64() / reps as f64 * 1e6;
        let t0 = Instant::now();
        pool.install(|| for _ in 0..reps { rayon::join(|| black_box(work(n)), || black_box(work(n))); });
        let tr = t0.elapsed().as_secs_f64() / reps as f64 * 1e6;
        let t0 = Instant::now();
        for _ in 0..reps { black_box(work(n)); }
        let t1 = t0.elapsed().as_secs_f64() / reps as f64 * 1e6;
        println!("work {n}: team {tt:.2} us, rayon {tr:.2} us, one thread one half {t1:.2} us");
    }
}
