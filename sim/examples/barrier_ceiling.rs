//! What two threads can gain on this machine at all, for the simulator's pattern of work: a
//! fixed amount of arithmetic per step, split evenly between two threads that meet at a
//! barrier after every step, against one thread doing both halves.
//!
//! `cargo run --release -p quadron-sim --example barrier_ceiling -- [WORK] [STEPS] [ROUNDS]`
//!
//! `WORK` is the number of 8-wide multiply–add rounds per thread and step. The default of
//! 140 000 gives steps of about 280 µs on two threads, close to a `sim bench` step of the N = 6
//! pile. The loop has no memory traffic and no imbalance, and the barrier spins (no sleeping,
//! no system call). Its ratio is therefore an upper bound for any two-thread step loop on the
//! same host at the same moment; `BENCHMARKS.md` compares it with `sim bench`'s ratio. On a
//! shared virtual machine it moves with the load on the other tenants' cores.

use std::hint::black_box;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// `n` rounds of eight independent multiply–add chains.
fn work(n: usize, seed: f64) -> f64 {
    let mut a = [1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7];
    for _ in 0..n {
        for x in &mut a {
            *x = *x * 0.9999999 + 1e-7;
        }
    }
    black_box(a[0] + a[7] + seed)
}

/// A spinning barrier for two threads: the second to arrive opens the next generation.
struct Barrier {
    arrived: AtomicUsize,
    generation: AtomicUsize,
}

impl Barrier {
    fn wait(&self) {
        let g = self.generation.load(Ordering::Acquire);
        if self.arrived.fetch_add(1, Ordering::AcqRel) == 1 {
            self.arrived.store(0, Ordering::Release);
            self.generation.fetch_add(1, Ordering::AcqRel);
        } else {
            while self.generation.load(Ordering::Acquire) == g {
                std::hint::spin_loop();
            }
        }
    }
}

fn main() {
    let args: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let per_thread = args.first().copied().unwrap_or(140_000);
    let steps = args.get(1).copied().unwrap_or(4000);
    let rounds = args.get(2).copied().unwrap_or(5);
    let mut ratios = Vec::new();
    for _ in 0..rounds {
        let t0 = Instant::now();
        let mut s = 0.0;
        for _ in 0..steps {
            s += work(2 * per_thread, s);
        }
        let one = t0.elapsed().as_secs_f64();
        black_box(s);
        let barrier = Barrier { arrived: AtomicUsize::new(0), generation: AtomicUsize::new(0) };
        let t1 = Instant::now();
        std::thread::scope(|sc| {
            for _ in 0..2 {
                sc.spawn(|| {
                    let mut s = 0.0;
                    for _ in 0..steps {
                        s += work(per_thread, s);
                        barrier.wait();
                    }
                    black_box(s);
                });
            }
        });
        let two = t1.elapsed().as_secs_f64();
        ratios.push(one / two);
        println!("1 thread {one:.3} s, 2 threads {two:.3} s ({:.0} µs a step): ratio {:.2}", two / steps as f64 * 1e6, one / two);
    }
    ratios.sort_by(f64::total_cmp);
    println!("median ratio {:.2} over {rounds} rounds", ratios[ratios.len() / 2]);
}
