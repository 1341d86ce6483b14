//! `World::run_steps(k)` integrates exactly as k calls of `World::step()` (one pool entry for
//! all k steps instead of one per step), on one and on two threads.

use quadron_sim::world::{BoxWalls, GrainInit, MaterialParams, World, WorldConfig};

/// A lattice of hexagons and 64-gons dropped into a box (contacts form within the run).
fn world(threads: usize) -> World {
    let r = 0.0025;
    let (cols, rows) = (8, 8);
    let pitch = 2.05 * r;
    let width = cols as f64 * pitch;
    let grains: Vec<GrainInit> = (0..rows * cols)
        .map(|k| GrainInit {
            sides: if k % 3 == 0 { 64 } else { 6 },
            radius: if k % 5 == 0 { 1.3 * r } else { r },
            x: -0.5 * width + ((k % cols) as f64 + 0.5) * pitch,
            y: ((k / cols) as f64 + 0.5) * pitch * 1.2,
            angle: 0.37 * k as f64,
        })
        .collect();
    let cfg = WorldConfig {
        params: MaterialParams::table_i(0.5),
        dt: 2e-6,
        gravity: 9.81,
        walls: BoxWalls {
            left: -0.5 * width - r,
            right: 0.5 * width + r,
            bottom: 0.0,
            top: rows as f64 * pitch * 1.3 + 0.01,
        },
        threads,
    };
    World::new(cfg, &grains).unwrap()
}

fn state_bits(w: &World) -> Vec<u64> {
    let g = w.grains();
    g.pos
        .iter()
        .flatten()
        .chain(g.vel.iter().flatten())
        .chain(g.acc.iter().flatten())
        .chain(&g.theta)
        .map(|v| v.to_bits())
        .collect()
}

#[test]
fn run_steps_equals_single_steps() {
    for threads in [1, 2] {
        let mut a = world(threads);
        let mut b = world(threads);
        for _ in 0..1500 {
            a.step().unwrap();
        }
        b.run_steps(1000).unwrap();
        b.run_steps(0).unwrap();
        b.run_steps(500).unwrap();
        assert!(a.contact_stats().contacts > 0, "no contacts: the test would be vacuous");
        assert_eq!(a.step_count(), b.step_count());
        assert_eq!(a.time().to_bits(), b.time().to_bits());
        assert_eq!(state_bits(&a), state_bits(&b), "{threads} threads");
    }
}
