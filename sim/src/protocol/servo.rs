//! Holding the side walls at P0 while they move: an integral outer loop around the engine's
//! servo.
//!
//! The engine's servo (Cundall 1988) is proportional: the wall's outward speed is
//! v = α·(P − T)·L/(k_wall·Δt) for a target T. A wall that must keep moving — the side walls
//! during shear move out at ≈ v_y·w/(2h) plus dilatancy — therefore lags by a steady error
//! P − T = v·k_wall·Δt/(α·L), which for the paper's parameters is of the order of P0 itself.
//! This loop removes that lag by integrating the pressure error into the servo target:
//!
//!   dT/dt = −(P − P0)/τ_i,   T(0) = P0,
//!
//! so that in steady motion T settles at P0 − lag and the measured pressure P at P0. τ_i is
//! `servo.integral_time`; it must be long against the inner servo's response (~1/α steps) and
//! short against the shear (ε_max·h0/v_y).

use quadron::model::Wall;

use crate::world::{WallControl, World};

/// Integral target adaptation of the left and right walls' servos.
#[derive(Clone, Debug, PartialEq)]
pub struct SideWallHold {
    p0: f64,
    /// Δt/τ_i [-].
    rate: f64,
    /// Current servo targets T of the left and right walls [N/m].
    targets: [f64; 2],
}

const SIDES: [Wall; 2] = [Wall::Left, Wall::Right];

impl SideWallHold {
    /// Hold P0 [N/m] with integral time τ_i [s] at time step Δt [s]; sets both side walls to
    /// `Servo{P0}`.
    pub fn new(world: &mut World, p0: f64, integral_time: f64) -> SideWallHold {
        for w in SIDES {
            world.set_wall_control(w, WallControl::Servo { pressure: p0 });
        }
        SideWallHold { p0, rate: world.dt() / integral_time, targets: [p0; 2] }
    }

    /// After a step: integrate the pressure errors into the servo targets.
    pub fn update(&mut self, world: &mut World) {
        for (k, w) in SIDES.into_iter().enumerate() {
            let err = world.wall_pressure(w) - self.p0;
            self.targets[k] -= err * self.rate;
            world.set_wall_control(w, WallControl::Servo { pressure: self.targets[k] });
        }
    }

    /// Current servo targets (left, right) [N/m].
    pub fn targets(&self) -> [f64; 2] {
        self.targets
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Preset;
    use crate::protocol::{generate::generate_grains, world_config};

    #[test]
    fn targets_integrate_the_pressure_error() {
        let cfg = Preset::Tiny.config();
        let mut world = World::new(world_config(&cfg, 1), &generate_grains(&cfg)).unwrap();
        let p0 = 2e4;
        let tau = 100.0 * world.dt();
        let mut hold = SideWallHold::new(&mut world, p0, tau);
        assert_eq!(world.wall_control(Wall::Left), WallControl::Servo { pressure: p0 });
        // The freshly placed grains do not touch the side walls: P = 0, error −P0, so each
        // update raises the targets by P0·Δt/τ_i.
        assert_eq!(world.wall_pressure(Wall::Left), 0.0);
        hold.update(&mut world);
        hold.update(&mut world);
        for t in hold.targets() {
            assert!((t - p0 * 1.02).abs() < 1e-9 * p0, "{t}");
        }
        assert_eq!(world.wall_control(Wall::Right), WallControl::Servo { pressure: hold.targets()[1] });
    }
}
