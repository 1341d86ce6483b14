//! Bit-level fingerprint of a short run of the bench world: `cargo run --release -p quadron-sim
//! --example fingerprint -- SCENE SIDES STEPS THREADS [batch]`. Two builds that print the same
//! fingerprint integrate the scene identically to the last bit (for checking that an
//! optimisation does not change results). With `batch` the steps run through one
//! `World::run_steps` call instead of a `World::step` loop. The wall and CPU time of the steps
//! are printed too (use a relaxed scene, e.g. the one `examples/narrow` caches in /tmp).

use quadron_sim::bench::{bench_world, load_scene, process_cpu_seconds};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene = load_scene(&args[0]).unwrap();
    let sides: u32 = args[1].parse().unwrap();
    let steps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(200);
    let threads: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    let batch = args.get(4).is_some_and(|a| a == "batch");
    let mut w = bench_world(&scene, sides, threads).unwrap();
    let c0 = process_cpu_seconds().unwrap_or(0.0);
    let t0 = std::time::Instant::now();
    if batch {
        w.run_steps(steps).unwrap();
    } else {
        for _ in 0..steps {
            w.step().unwrap();
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    let cpu = process_cpu_seconds().unwrap_or(0.0) - c0;
    let g = w.grains();
    let mut h: u64 = 0xcbf29ce484222325;
    for k in 0..g.len() {
        for v in g.pos[k].iter().chain(&g.vel[k]).chain(&g.acc[k]).chain([&g.theta[k]]) {
            h = (h ^ v.to_bits()).wrapping_mul(0x100000001b3);
        }
    }
    let s = w.contact_stats();
    println!("fingerprint {h:016x} ({} contacts, {} wall contacts after {steps} steps)", s.contacts, s.wall_contacts);
    let ps = (g.len() * steps) as f64;
    eprintln!("steps: wall {wall:.3} s ({:.3e} particle-steps/s), cpu {cpu:.2} s (all threads)", ps / wall);
}
