//! The reference workload (../shared/bench/README.md) on the shared scenes, 1 and 2 threads.
//! Run: `cargo bench -p quadron-sim --bench engine_workload [-- STEPS]`.

use quadron_sim::bench::run_bench;
use std::path::Path;

fn main() {
    let steps: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(2000);
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/bench");
    let dir = if dir.exists() {
        dir
    } else {
        Path::new("/work/shared/bench").to_path_buf()
    };
    for (file, sides) in [("settled_N6.txt", 6u32), ("settled_N64.txt", 64)] {
        for threads in [1usize, 2] {
            match run_bench(&dir.join(file), sides, steps, threads) {
                Ok(r) => println!(
                    "{file} N={sides} threads={threads}: {:.3e} particle-steps/s ({} grains x {} steps in {:.3} s wall, {} CPU s), {} contacts; prep {} steps in {:.2} s",
                    r.particle_steps_per_s,
                    r.grains,
                    r.steps,
                    r.seconds,
                    r.cpu_seconds.map(|c| format!("{c:.2}")).unwrap_or("?".into()),
                    r.contacts,
                    r.relax_steps,
                    r.relax_seconds
                ),
                Err(e) => println!("{file} N={sides} threads={threads}: error: {e}"),
            }
        }
    }
}
