//! The pressure servo on a packing, and determinism across thread counts.

use quadron_sim::world::{
    BoxWalls, GrainInit, MaterialParams, Wall, WallControl, World, WorldConfig,
};
use quadron_sim::protocol::servo::{PressureHold, ISOTROPIC};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A loose lattice of mixed polygons, deposited under gravity for `settle` steps.
fn packing(threads: usize, settle: usize) -> World {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let r = 0.0025;
    let (cols, rows) = (10, 10);
    let pitch = 2.3 * 2.0 * r;
    let width = cols as f64 * pitch;
    let mut grains = Vec::new();
    for row in 0..rows {
        for col in 0..cols {
            let rr = if rng.random_bool(0.2) { 1.8 * r } else { r };
            let sides = [5, 6, 13, 64][rng.random_range(0..4)];
            grains.push(GrainInit {
                sides,
                radius: rr,
                x: -0.5 * width + (col as f64 + 0.5) * pitch + rng.random_range(-0.2..0.2) * r,
                y: (row as f64 + 0.5) * pitch,
                angle: rng.random_range(-3.2..3.2),
            });
        }
    }
    let cfg = WorldConfig {
        params: MaterialParams::table_i(0.0),
        dt: 2e-6,
        gravity: 9.81,
        walls: BoxWalls {
            left: -0.5 * width,
            right: 0.5 * width,
            bottom: 0.0,
            top: rows as f64 * pitch + 0.01,
        },
        threads,
    };
    let mut w = World::new(cfg, &grains).unwrap();
    w.set_damping(0.8);
    for _ in 0..settle {
        w.step().unwrap();
    }
    w
}

fn top_of_pile(w: &World) -> f64 {
    let g = w.grains();
    (0..g.len())
        .map(|k| g.pos[k][1] + g.radius[k])
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The servo walls as the protocol drives them (the engine's proportional servo inside the
/// integral hold of `protocol::servo`) bring a jammed packing to P0 and hold it there.
///
/// The packing is frictional (μ = 0.5 from the compression on), so it jams instead of
/// creeping. The frictionless version of this pile keeps creeping and rearranging for long,
/// with pressure excursions of a few per cent over 10 000-step windows however the walls are
/// driven: with the proportional servo alone its top wall pressure wandered between −0.5 % and
/// −15 % of P0 over the windows after "convergence", with the integral hold by up to +1.3 %,
/// and whether one window fell within 1 % depended on the last bits of the trajectory. That
/// is the packing's noise, not the servo's; here every window of two trajectories (this
/// engine with and without held contact topologies) stays within 0.3 %.
#[test]
fn servo_walls_converge_to_target_pressure() {
    let mut w = packing(2, 40_000);
    let p0 = 2e4;
    w.set_gravity(0.0);
    let lid = top_of_pile(&w) + 1e-4;
    w.set_wall_position(Wall::Top, lid);
    w.set_friction(0.5);
    let mut hold = PressureHold::new(&mut w, ISOTROPIC, p0, 0.005);
    w.set_wall_control(Wall::Bottom, WallControl::Velocity(1.0)); // ignored: the floor is fixed
    let servo = [Wall::Left, Wall::Right, Wall::Top];
    let mut window = |w: &mut World, n: usize| {
        let mut mean = [0.0; 4]; // left, right, top, bottom
        for _ in 0..n {
            w.step().unwrap();
            hold.update(w);
            for (k, wall) in servo.iter().chain(&[Wall::Bottom]).enumerate() {
                mean[k] += w.wall_pressure(*wall) / n as f64;
            }
        }
        mean
    };
    // converged: two consecutive windows of 2000 steps with every servo wall within 1 % of P0
    let mut hits = 0;
    let mut chunks = 0;
    while hits < 2 {
        let m = window(&mut w, 2000);
        chunks += 1;
        hits = if m[..3].iter().all(|p| (p - p0).abs() < 0.01 * p0) {
            hits + 1
        } else {
            0
        };
        assert!(
            chunks < 100,
            "servo did not converge to within 1 % in 200 000 steps: {m:?}"
        );
    }
    assert_eq!(w.wall_position(Wall::Bottom), 0.0);
    assert_eq!(w.wall_velocity(Wall::Bottom), 0.0);
    // held: over three further windows the servo walls stay within 1 % of P0, and the fixed
    // floor balances the top wall (no gravity: equal force on equal width) within 1 % of P0
    for _ in 0..3 {
        let m = window(&mut w, 10_000);
        for k in 0..3 {
            assert!(
                (m[k] - p0).abs() < 0.01 * p0,
                "{:?} at {} N/m (after {chunks} windows)",
                servo[k],
                m[k]
            );
        }
        assert!(
            (m[3] - m[2]).abs() < 0.01 * p0,
            "floor {} vs top {}",
            m[3],
            m[2]
        );
    }
    assert!(w.contact_stats().max_overlap < 0.01);
}

#[test]
fn one_and_two_threads_are_bit_identical() {
    let run = |threads: usize| {
        let mut w = packing(threads, 3000);
        w.set_friction(0.5);
        w.set_wall_control(Wall::Top, WallControl::Velocity(-0.05));
        w.set_wall_control(Wall::Left, WallControl::Servo { pressure: 1e3 });
        w.set_wall_control(Wall::Right, WallControl::Servo { pressure: 1e3 });
        for _ in 0..3000 {
            w.step().unwrap();
        }
        let mut p = quadron::Particles::default();
        let mut c = quadron::Contacts::default();
        w.fill_particles(&mut p);
        w.fill_contacts(&mut c);
        let g = w.grains();
        let bits: Vec<u64> = g
            .pos
            .iter()
            .flatten()
            .chain(g.vel.iter().flatten())
            .map(|v| v.to_bits())
            .collect();
        let walls: Vec<u64> = Wall::ALL
            .iter()
            .map(|&x| w.wall_position(x).to_bits() ^ w.wall_force(x).to_bits())
            .collect();
        (bits, walls, p, c, w.kinetic_energy().to_bits())
    };
    let a = run(1);
    let b = run(2);
    assert!(!a.3.i.is_empty(), "no contacts: the test would be vacuous");
    assert_eq!(a.0, b.0, "grain state differs");
    assert_eq!(a.1, b.1, "walls differ");
    assert_eq!(a.2, b.2, "/particles differ");
    assert_eq!(a.3, b.3, "/contacts differ");
    assert_eq!(a.4, b.4);
}
