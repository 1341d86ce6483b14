//! Head-on collisions of two free grains (no gravity, walls far away, μ = 0).
//!
//! With γ = 0 the contact law is elastic, so the kinetic energy after the collision must equal
//! the energy before up to the integration error of velocity Verlet, which is O((ωΔt)²) for a
//! contact oscillation frequency ω; with γ > 0 the coefficient of restitution must fall as γ rises.

use quadron_sim::world::{BoxWalls, GrainInit, MaterialParams, World, WorldConfig};
use std::f64::consts::PI;

/// Collide two `sides`-gons at ±v along x; returns (restitution, KE_after/KE_before).
fn collide(sides: u32, angle: f64, gamma: f64, dt: f64, v: f64) -> (f64, f64) {
    let r = 0.0025;
    let gap = 2e-5;
    let grains = [
        GrainInit {
            sides,
            radius: r,
            x: -r - gap,
            y: 0.5,
            angle,
        },
        GrainInit {
            sides,
            radius: r,
            x: r + gap,
            y: 0.5,
            angle: angle + PI,
        },
    ];
    let cfg = WorldConfig {
        params: MaterialParams {
            damping: gamma,
            friction: 0.0,
            ..MaterialParams::table_i(0.0)
        },
        dt,
        gravity: 0.0,
        walls: BoxWalls {
            left: -1.0,
            right: 1.0,
            bottom: 0.0,
            top: 1.0,
        },
        threads: 1,
    };
    let mut w = World::new(cfg, &grains).unwrap();
    w.set_velocity(0, [v, 0.0, 0.0]);
    w.set_velocity(1, [-v, 0.0, 0.0]);
    let e0 = w.kinetic_energy();
    let mut touched = false;
    for _ in 0..2_000_000 {
        w.step().unwrap();
        let c = w.contact_stats().contacts;
        touched |= c > 0;
        if touched && c == 0 {
            break;
        }
    }
    assert!(touched, "grains never met");
    assert_eq!(w.contact_stats().contacts, 0, "collision did not end");
    let g = w.grains();
    let rel = g.vel[1][0] - g.vel[0][0];
    (rel / (2.0 * v), w.kinetic_energy() / e0)
}

/// Hexagons face to face: A = w·δ with w = r (the side), so the contact is a linear spring
/// k = Y·w/l, l = 2·r·cos(π/6) (P midway between the centres), of frequency ω = √(k/m_eff).
/// Velocity Verlet then conserves the energy of the collision to O((ωΔt)²); the error depends on
/// the phase of the contact onset within a step and stays below (ωΔt)²/8 in practice (1.06e-2 at
/// the dt bound, ωΔt = 0.32); the test allows (ωΔt)²/4.
#[test]
fn elastic_collision_conserves_energy_to_verlet_accuracy() {
    let r = 0.0025;
    let m = 2830.0 * quadron_sim::geometry::polygon_area(6, r);
    let bound = quadron_sim::world::stable_dt_bound(m, 1e9);
    let k = 1e9 * r / (2.0 * r * (PI / 6.0).cos());
    let omega = (k / (0.5 * m)).sqrt();
    for dt in [bound, bound / 2.0, bound / 4.0, bound / 8.0] {
        for v in [0.5, 0.05] {
            let (e, ratio) = collide(6, PI / 6.0, 0.0, dt, v);
            let tol = (omega * dt).powi(2) / 4.0;
            assert!(
                (ratio - 1.0).abs() < tol,
                "dt={dt:e} v={v}: KE ratio {ratio} (tol {tol:e}), e = {e}"
            );
        }
    }
}

/// 64-gons: the area law is not exactly a potential force (n follows the chord, l follows P),
/// so a small residual remains as Δt → 0 (1.4e-4 at 0.05 m/s); the test allows 5e-4 at any
/// Δt up to the bound.
#[test]
fn elastic_collision_of_64gons_conserves_energy() {
    let r = 0.0025;
    let m = 2830.0 * quadron_sim::geometry::polygon_area(64, r);
    let bound = quadron_sim::world::stable_dt_bound(m, 1e9);
    for dt in [bound, bound / 4.0] {
        for v in [0.5, 0.05] {
            let (e, ratio) = collide(64, 0.1, 0.0, dt, v);
            assert!(
                (ratio - 1.0).abs() < 5e-4,
                "dt={dt:e} v={v}: KE ratio {ratio}, e = {e}"
            );
        }
    }
}

#[test]
fn restitution_falls_as_damping_rises() {
    let dt = 2.5e-7;
    for (sides, angle) in [(6u32, PI / 6.0), (64, 0.1)] {
        let mut last = 1.0 + 1e-3;
        for gamma in [0.0, 0.1, 0.3, 1.0] {
            let (e, _) = collide(sides, angle, gamma, dt, 0.5);
            assert!(
                e < last,
                "N={sides}: restitution {e} at γ={gamma} not below {last}"
            );
            assert!(
                e > 0.0,
                "N={sides}: grains stuck together at γ={gamma} (e = {e})"
            );
            last = e;
        }
        assert!(last < 0.8, "N={sides}: γ=1 barely dissipates (e = {last})");
    }
}

#[test]
fn momentum_is_conserved_in_oblique_collisions() {
    let r = 0.0025;
    let grains = [
        GrainInit {
            sides: 5,
            radius: r,
            x: -r - 1e-5,
            y: 0.5,
            angle: 0.3,
        },
        GrainInit {
            sides: 13,
            radius: 1.5 * r,
            x: 1.5 * r,
            y: 0.5 + 0.6 * r,
            angle: -1.0,
        },
    ];
    let cfg = WorldConfig {
        params: MaterialParams::table_i(0.5),
        dt: 1e-6,
        gravity: 0.0,
        walls: BoxWalls {
            left: -1.0,
            right: 1.0,
            bottom: 0.0,
            top: 1.0,
        },
        threads: 1,
    };
    let mut w = World::new(cfg, &grains).unwrap();
    w.set_velocity(0, [1.0, 0.1, 5.0]);
    let g = w.grains();
    let p0 = [
        g.mass[0] * g.vel[0][0] + g.mass[1] * g.vel[1][0],
        g.mass[0] * g.vel[0][1] + g.mass[1] * g.vel[1][1],
    ];
    for _ in 0..20_000 {
        w.step().unwrap();
    }
    let g = w.grains();
    let p1 = [
        g.mass[0] * g.vel[0][0] + g.mass[1] * g.vel[1][0],
        g.mass[0] * g.vel[0][1] + g.mass[1] * g.vel[1][1],
    ];
    assert!(g.vel[1][0] > 0.0, "no collision happened");
    assert!(
        (p1[0] - p0[0]).abs() < 1e-12 && (p1[1] - p0[1]).abs() < 1e-12,
        "{p0:?} -> {p1:?}"
    );
}
