//! Inputs of a [`super::World`]: grains, box, wall controls, and the tunables of the servo, the
//! broad phase and the instability checks.

use super::error::SimError;
pub use crate::contact::MaterialParams;
use std::f64::consts::PI;

/// One grain to create: a regular polygon with `sides` ≥ 3, circum-radius `radius` \[m\], centre
/// (`x`, `y`) \[m\], orientation `angle` \[rad\] (angle of vertex 0 from +x). Starts at rest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrainInit {
    pub sides: u32,
    pub radius: f64,
    pub x: f64,
    pub y: f64,
    pub angle: f64,
}

/// Wall positions \[m\]: the box is left ≤ x ≤ right, bottom ≤ y ≤ top.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxWalls {
    pub left: f64,
    pub right: f64,
    pub bottom: f64,
    pub top: f64,
}

/// How a movable wall (left, right, top) is driven. Velocities are along x for the side walls
/// and along y for the top wall [m/s], signed (e.g. `Velocity(-0.01)` moves the top wall down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WallControl {
    /// The wall does not move.
    Fixed,
    /// Prescribed velocity [m/s].
    Velocity(f64),
    /// Servo holding the wall pressure at `pressure` [N/m] (see [`ServoParams`]).
    Servo { pressure: f64 },
}

/// Everything a [`super::World`] needs besides its grains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldConfig {
    pub params: MaterialParams,
    /// Time step Δt \[s\]; must not exceed [`stable_dt_bound`].
    pub dt: f64,
    /// Magnitude of gravity g [m/s²] along −y (0 switches it off).
    pub gravity: f64,
    pub walls: BoxWalls,
    /// Step threads (a [`super::team::Team`]; 1 = serial, 0 = all available cores). Results are
    /// bit-identical for any value.
    pub threads: usize,
}

/// The servo of a wall held at pressure P (Cundall 1988, "Computer simulations of dense sphere
/// assemblies"): the outward wall velocity is proportional to the pressure error,
///
///   v = α · (P_measured − P) · L / (k_wall · Δt),  clamped to |v| ≤ v_max,
///
/// where L is the wall length and k_wall = Σ Y·w_c/l_c the current total normal stiffness of the
/// grain–wall contacts (w_c the contact width, l_c = 4|r_c|). Moving the wall by δ changes its
/// pressure by k_wall·δ/L, so α is the fraction of the error corrected per step if the grains
/// stood still. With no contact (k_wall = 0) the wall moves at v_max towards the grains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoParams {
    /// Relaxation factor α per step (0 < α ≤ 1; default 0.05, small because the packing behind
    /// the wall responds dynamically).
    pub relaxation: f64,
    /// Maximum wall speed v_max [m/s] (default 0.2 m/s).
    pub max_velocity: f64,
}

impl Default for ServoParams {
    fn default() -> Self {
        ServoParams {
            relaxation: 0.05,
            max_velocity: 0.2,
        }
    }
}

/// Thresholds of the instability checks run after every step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StabilityLimits {
    /// Maximum overlap area as a fraction of the smaller grain's area (default 0.05 = 5 %;
    /// confined packings at Y/P₀ ≈ 5e4 overlap by ~1e-4).
    pub max_overlap_fraction: f64,
    /// Maximum displacement per step as a fraction of the grain's circum-radius (default 0.05;
    /// a grain falling 1 m at Δt = 2e-6 s moves 4e-3 r per step).
    pub max_step_fraction: f64,
}

impl Default for StabilityLimits {
    fn default() -> Self {
        StabilityLimits {
            max_overlap_fraction: 0.05,
            max_step_fraction: 0.05,
        }
    }
}

/// The time-step bound of Matuttis & Chen (2014): Δt ≤ 0.1·π·√(m_min/Y) \[s\], a twentieth of the
/// period of a spring of stiffness Y on the lightest grain.
pub fn stable_dt_bound(min_mass: f64, youngs_modulus: f64) -> f64 {
    0.1 * PI * (min_mass / youngs_modulus).sqrt()
}

fn check(name: &'static str, value: f64, ok: bool, allowed: &'static str) -> Result<(), SimError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(SimError::InvalidParameter {
            name,
            value,
            allowed,
        })
    }
}

impl WorldConfig {
    /// Validate everything but the time step (which needs the grains).
    pub fn validate(&self) -> Result<(), SimError> {
        let p = &self.params;
        check(
            "youngs_modulus",
            p.youngs_modulus,
            p.youngs_modulus > 0.0,
            "> 0 N/m",
        )?;
        check("density", p.density, p.density > 0.0, "> 0 kg/m²")?;
        check("damping", p.damping, p.damping >= 0.0, ">= 0")?;
        check(
            "tangential_stiffness",
            p.tangential_stiffness,
            p.tangential_stiffness >= 0.0,
            ">= 0 N/m",
        )?;
        check("friction", p.friction, p.friction >= 0.0, ">= 0")?;
        check("dt", self.dt, self.dt > 0.0, "> 0 s")?;
        check("gravity", self.gravity, true, "finite")?;
        let w = &self.walls;
        for (n, v) in [
            ("left", w.left),
            ("right", w.right),
            ("bottom", w.bottom),
            ("top", w.top),
        ] {
            if !v.is_finite() {
                return Err(SimError::InvalidWalls(format!(
                    "{n} wall position {v} is not finite"
                )));
            }
        }
        if !(w.left < w.right && w.bottom < w.top) {
            return Err(SimError::InvalidWalls(format!(
                "need left < right and bottom < top, got left {} right {} bottom {} top {}",
                w.left, w.right, w.bottom, w.top
            )));
        }
        Ok(())
    }
}

impl GrainInit {
    /// Validate one grain (index for the message).
    pub fn validate(&self, index: usize) -> Result<(), SimError> {
        let bad = |reason: String| Err(SimError::InvalidGrain { index, reason });
        if self.sides < 3 {
            return bad(format!("sides = {} (need >= 3)", self.sides));
        }
        if !(self.radius > 0.0 && self.radius.is_finite()) {
            return bad(format!("radius = {} (need > 0)", self.radius));
        }
        if !(self.x.is_finite() && self.y.is_finite() && self.angle.is_finite()) {
            return bad("non-finite position or angle".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bound_of_table_i_small_hexagon_admits_dt() {
        let m = 2830.0 * crate::geometry::polygon_area(6, 0.0025);
        let b = stable_dt_bound(m, 1e9);
        assert!(b > 2e-6 && b < 2.2e-6, "{b}");
        let m5 = 2830.0 * crate::geometry::polygon_area(5, 0.0025);
        assert!(stable_dt_bound(m5, 1e9) > 2e-6);
    }

    #[test]
    fn validation_names_the_field() {
        let cfg = WorldConfig {
            params: MaterialParams {
                friction: -1.0,
                ..MaterialParams::default()
            },
            dt: 1e-6,
            gravity: 9.81,
            walls: BoxWalls {
                left: 0.0,
                right: 1.0,
                bottom: 0.0,
                top: 1.0,
            },
            threads: 1,
        };
        let e = cfg.validate().unwrap_err();
        assert!(e.to_string().contains("friction"), "{e}");
        let g = GrainInit {
            sides: 2,
            radius: 1.0,
            x: 0.0,
            y: 0.0,
            angle: 0.0,
        };
        assert!(g.validate(7).unwrap_err().to_string().contains("grain 7"));
    }
}
