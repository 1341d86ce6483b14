//! A pile settled under gravity between frictionless walls: the bottom wall carries the whole
//! weight (the side walls are vertical and frictionless, so they carry none).

use quadron_sim::world::{BoxWalls, GrainInit, MaterialParams, Wall, World, WorldConfig};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn settled_world(sides: &[u32], columns: usize, rows: usize, threads: usize) -> World {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let r_small = 0.0025;
    let pitch = 2.2 * 2.0 * r_small;
    let width = columns as f64 * pitch;
    let mut grains = Vec::new();
    for row in 0..rows {
        for col in 0..columns {
            let big = rng.random_bool(0.2);
            let r = if big { 2.0 * r_small * 0.9 } else { r_small };
            let sides = sides[rng.random_range(0..sides.len())];
            let x =
                -0.5 * width + (col as f64 + 0.5) * pitch + rng.random_range(-0.1..0.1) * r_small;
            let y = (row as f64 + 0.5) * pitch;
            grains.push(GrainInit {
                sides,
                radius: r,
                x,
                y,
                angle: rng.random_range(-3.2..3.2),
            });
        }
    }
    let cfg = WorldConfig {
        params: MaterialParams::table_i(0.3),
        dt: 2e-6,
        gravity: 9.81,
        walls: BoxWalls {
            left: -0.5 * width,
            right: 0.5 * width,
            bottom: 0.0,
            top: 1.0,
        },
        threads,
    };
    let mut w = World::new(cfg, &grains).unwrap();
    w.set_damping(0.8); // faster settling; the static force balance does not depend on γ
    w
}

#[test]
fn settled_pile_bottom_force_equals_weight() {
    let mut w = settled_world(&[5, 6, 13, 64], 8, 8, 2);
    let weight = w.total_mass() * 9.81;
    let mut steps = 0;
    // settle: until the kinetic energy is negligible against the potential energy scale
    loop {
        for _ in 0..5000 {
            w.step().unwrap();
        }
        steps += 5000;
        let ke = w.kinetic_energy();
        if ke < 1e-9 * weight * 0.0025 * w.grain_count() as f64 || steps >= 400_000 {
            break;
        }
    }
    eprintln!("settled after {steps} steps, KE {:.3e} J", w.kinetic_energy());
    // average over a window to remove the residual ringing
    let (mut fb, mut fl, mut fr) = (0.0, 0.0, 0.0);
    let n = 2000;
    for _ in 0..n {
        w.step().unwrap();
        fb += w.wall_force(Wall::Bottom);
        fl += w.wall_force(Wall::Left);
        fr += w.wall_force(Wall::Right);
    }
    let (fb, fl, fr) = (fb / n as f64, fl / n as f64, fr / n as f64);
    let rel = (fb - weight).abs() / weight;
    assert!(
        rel < 5e-3,
        "bottom force {fb} N vs weight {weight} N ({:.3} %, after {steps} steps)",
        rel * 100.0
    );
    // the side walls push horizontally: equal and opposite on average
    assert!((fl - fr).abs() < 5e-3 * weight, "left {fl} right {fr}");
    assert!(w.wall_pressure(Wall::Bottom) > 0.0);
    assert_eq!(w.wall_force(Wall::Top), 0.0);
}
