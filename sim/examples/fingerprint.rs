//! Bit-level fingerprint of a short run of the bench world: `cargo run --release -p quadron-sim
//! --example fingerprint -- SCENE SIDES STEPS THREADS`. Two builds that print the same
//! fingerprint integrate the scene identically to the last bit (for checking that an
//! optimisation does not change results).

use quadron_sim::bench::{bench_world, load_scene};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene = load_scene(&args[0]).unwrap();
    let sides: u32 = args[1].parse().unwrap();
    let steps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(200);
    let threads: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    let mut w = bench_world(&scene, sides, threads).unwrap();
    for _ in 0..steps {
        w.step().unwrap();
    }
    let g = w.grains();
    let mut h: u64 = 0xcbf29ce484222325;
    for k in 0..g.len() {
        for v in g.pos[k].iter().chain(&g.vel[k]).chain(&g.acc[k]).chain([&g.theta[k]]) {
            h = (h ^ v.to_bits()).wrapping_mul(0x100000001b3);
        }
    }
    let s = w.contact_stats();
    println!("fingerprint {h:016x} ({} contacts, {} wall contacts after {steps} steps)", s.contacts, s.wall_contacts);
}
