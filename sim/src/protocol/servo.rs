//! Holding walls at P0 while they move: an integral outer loop around the engine's servo.
//!
//! The engine's servo (Cundall 1988) is proportional: the wall's outward speed is
//! v = α·(P − T)·L/(k_wall·Δt) for a target T. A wall that must keep moving therefore lags by
//! a steady error P − T = v·k_wall·Δt/(α·L), which for the paper's parameters is of the order
//! of P0 itself at shear speeds. Two cases need the walls to keep moving:
//! * during shear the side walls move out at ≈ v_y·w/(2h) plus dilatancy;
//! * during isotropic compression the frictionless pile keeps creeping inwards long after it
//!   has jammed (it densifies from φ ≈ 0.80 after deposition to ≈ 0.87), so the walls follow
//!   it at a slowly decaying speed and the pressures approach P0 from below on the time scale
//!   of the creep: in the `paper` domain the proportional servo alone spent ≈ 400 000 steps
//!   within 5 % of P0 before every wall was within the 1 % tolerance.
//!
//! This loop removes the lag by integrating the pressure error into the servo target:
//!
//!   dT/dt = −(P̄ − P0)/τ_i,   T(0) = P0,
//!
//! so that in steady motion T settles at P0 − lag and the measured pressure at P0. τ_i is
//! `servo.integral_time`; it must be long against the inner servo's response (~1/α steps) and
//! short against the motion it follows (ε_max·h0/v_y in shear).
//!
//! **The side walls share one target**, integrated with their mean pressure
//! P̄ = (P_left + P_right)/2. A rigid sideways translation of the pile leaves both pressures at
//! their targets if each wall integrates its own error, so nothing stops it: with separate
//! targets a `paper`-domain pile drifted sideways at 12 mm/s through the whole relaxation.
//! With one target, the walls' common motion (compression, dilatancy) is integrated and their
//! differential motion keeps the proportional servo's restoring lag (the trailing wall pushes
//! less than the leading one), which brakes the drift.
//!
//! Anti-windup (conditional integration): a target is integrated only while each of its walls
//! touches grains (P > 0) and moves slower than the servo's v_max. A wall closing on a pile at
//! v_max through empty space would otherwise accumulate T ≫ P0 and ram the packing once it
//! arrives.

use quadron::model::Wall;

use crate::world::{WallControl, World};

/// Integral target adaptation of the servos of groups of walls, each group with one target.
#[derive(Clone, Debug, PartialEq)]
pub struct PressureHold {
    p0: f64,
    /// Δt/τ_i [-].
    rate: f64,
    /// The held groups of walls and their current servo targets T [N/m].
    groups: Vec<(&'static [Wall], f64)>,
}

/// The side walls: one group during shear.
pub const SIDES: &[&[Wall]] = &[&[Wall::Left, Wall::Right]];
/// The walls held during isotropic compression and relaxation (the bottom wall is fixed):
/// the side pair and the top wall.
pub const ISOTROPIC: &[&[Wall]] = &[&[Wall::Left, Wall::Right], &[Wall::Top]];

impl PressureHold {
    /// Hold the walls of `groups` at P0 [N/m] with integral time τ_i \[s\] at the world's Δt;
    /// sets each of them to `Servo{P0}`.
    pub fn new(world: &mut World, groups: &[&'static [Wall]], p0: f64, integral_time: f64) -> PressureHold {
        for w in groups.iter().flat_map(|g| g.iter()) {
            world.set_wall_control(*w, WallControl::Servo { pressure: p0 });
        }
        PressureHold { p0, rate: world.dt() / integral_time, groups: groups.iter().map(|&g| (g, p0)).collect() }
    }

    /// After a step: integrate each group's mean pressure error into its target (see the
    /// module docs for when a group's integration pauses).
    pub fn update(&mut self, world: &mut World) {
        // the clamp in the servo is exact, so a saturated wall moves at exactly ±v_max
        let vmax = world.servo_params().max_velocity;
        for (walls, target) in &mut self.groups {
            let active = walls
                .iter()
                .all(|&w| world.wall_pressure(w) > 0.0 && world.wall_velocity(w).abs() < vmax);
            if !active {
                continue;
            }
            let mean = walls.iter().map(|&w| world.wall_pressure(w)).sum::<f64>() / walls.len() as f64;
            *target -= (mean - self.p0) * self.rate;
            for &w in walls.iter() {
                world.set_wall_control(w, WallControl::Servo { pressure: *target });
            }
        }
    }

    /// Current servo targets T [N/m], one per group, in the order the groups were given.
    pub fn targets(&self) -> Vec<f64> {
        self.groups.iter().map(|&(_, t)| t).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Preset;
    use crate::protocol::{generate::generate_grains, world_config};
    use crate::world::ServoParams;

    fn tiny_world() -> World {
        let cfg = Preset::Tiny.config();
        World::new(world_config(&cfg, 1), &generate_grains(&cfg)).unwrap()
    }

    #[test]
    fn targets_integrate_the_mean_pressure_error_of_walls_in_contact() {
        let mut world = tiny_world();
        world.set_gravity(9.81);
        let p0 = 2e4;
        let tau = 100.0 * world.dt();
        // The bottom wall stays fixed whatever it is asked to do, so holding it only exercises
        // the integration: let the grains fall onto it, then check one update to the bit.
        const BOTTOM: &[Wall] = &[Wall::Bottom];
        let mut hold = PressureHold::new(&mut world, &[BOTTOM, SIDES[0]], p0, tau);
        assert_eq!(world.wall_control(Wall::Left), WallControl::Servo { pressure: p0 });
        let mut n = 0;
        while world.wall_pressure(Wall::Bottom) == 0.0 {
            world.step().unwrap();
            n += 1;
            assert!(n < 100_000, "the grains never reached the floor");
        }
        let p = world.wall_pressure(Wall::Bottom);
        assert_eq!(world.wall_pressure(Wall::Left), 0.0);
        hold.update(&mut world);
        // in contact and at rest: integrated; the side walls touch nothing: paused
        let t = p0 - (p - p0) * (world.dt() / tau);
        assert_eq!(hold.targets(), vec![t, p0]);
        assert_eq!(world.wall_control(Wall::Right), WallControl::Servo { pressure: p0 });
    }

    #[test]
    fn a_saturated_wall_does_not_wind_up() {
        let mut world = tiny_world();
        world.set_servo_params(ServoParams { relaxation: 0.05, max_velocity: 0.01 });
        let (p0, tau) = (2e4, 100.0 * world.dt());
        let mut hold = PressureHold::new(&mut world, ISOTROPIC, p0, tau);
        // the walls close on the pile at v_max for a while: no target may move
        for _ in 0..50 {
            world.step().unwrap();
            hold.update(&mut world);
            assert_eq!(world.wall_velocity(Wall::Top).abs(), 0.01);
        }
        assert_eq!(hold.targets(), vec![p0; 2]);
    }
}
