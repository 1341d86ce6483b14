//! Grain storage: a structure of arrays, one array per physical quantity.
//!
//! The hot loops touch a grain's frame (x, y, cos θ, sin θ) and velocity (v_x, v_y, ω) together,
//! so those are packed as small fixed arrays inside their own columns ([`Grains::pos`],
//! [`Grains::vel`], [`Grains::acc`]); the per-grain constants (radius, shape, mass, inertia,
//! area) are separate columns.

use super::config::{GrainInit, MaterialParams};
use crate::geometry::angle::wrap_angle;
use crate::geometry::{polygon_area, polygon_inertia, PolygonRef, UnitPolygon};

/// All grains of a world (index = grain id).
#[derive(Clone, Debug, Default)]
pub struct Grains {
    /// (x, y, cos θ, sin θ): centre of mass \[m\] and orientation frame.
    pub pos: Vec<[f64; 4]>,
    /// Orientation θ \[rad\], wrapped to (−π, π].
    pub theta: Vec<f64>,
    /// (v_x, v_y, ω) [m/s, m/s, rad/s].
    pub vel: Vec<[f64; 3]>,
    /// (F_x/m, F_y/m, τ/I) at the current positions [m/s², m/s², rad/s²].
    pub acc: Vec<[f64; 3]>,
    /// Circum-radius r \[m\].
    pub radius: Vec<f64>,
    /// Number of sides N.
    pub sides: Vec<u32>,
    /// Index into [`Grains::shapes`].
    pub shape: Vec<u32>,
    /// Mass m = ρ·A_grain \[kg\] and 1/m.
    pub mass: Vec<f64>,
    pub inv_mass: Vec<f64>,
    /// Moment of inertia I [kg m²] and 1/I.
    pub inertia: Vec<f64>,
    pub inv_inertia: Vec<f64>,
    /// Grain area \[m²\].
    pub area: Vec<f64>,
    /// Unit polygons, one per distinct N.
    pub shapes: Vec<UnitPolygon>,
}

impl Grains {
    /// Grain `k` as a polygon for the overlap geometry: centre, circum-radius, orientation,
    /// its cached (cos θ, sin θ) and its unit shape.
    #[inline(always)]
    pub fn polygon(&self, k: usize) -> PolygonRef<'_> {
        let p = self.pos[k];
        PolygonRef { c: [p[0], p[1]], r: self.radius[k], theta: self.theta[k], cs: [p[2], p[3]], unit: &self.shapes[self.shape[k] as usize] }
    }

    /// Create grains at rest from their descriptions (already validated).
    pub fn new(init: &[GrainInit], params: &MaterialParams) -> Grains {
        let mut g = Grains::default();
        for gi in init {
            let shape = match g.shapes.iter().position(|u| u.sides() == gi.sides) {
                Some(k) => k,
                None => {
                    g.shapes.push(UnitPolygon::new(gi.sides));
                    g.shapes.len() - 1
                }
            };
            let th = wrap_angle(gi.angle);
            let (s, c) = th.sin_cos();
            let area = polygon_area(gi.sides, gi.radius);
            let mass = params.density * area;
            let inertia = polygon_inertia(gi.sides, gi.radius, mass);
            g.pos.push([gi.x, gi.y, c, s]);
            g.theta.push(th);
            g.vel.push([0.0; 3]);
            g.acc.push([0.0; 3]);
            g.radius.push(gi.radius);
            g.sides.push(gi.sides);
            g.shape.push(shape as u32);
            g.mass.push(mass);
            g.inv_mass.push(1.0 / mass);
            g.inertia.push(inertia);
            g.inv_inertia.push(1.0 / inertia);
            g.area.push(area);
        }
        g
    }

    /// Number of grains.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Largest circum-radius \[m\].
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().cloned().fold(0.0, f64::max)
    }

    /// Smallest circum-radius \[m\].
    pub fn min_radius(&self) -> f64 {
        self.radius.iter().cloned().fold(f64::INFINITY, f64::min)
    }

    /// Kinetic energy Σ ½ m v² + ½ I ω² \[J\].
    pub fn kinetic_energy(&self) -> f64 {
        self.vel
            .iter()
            .zip(self.mass.iter().zip(&self.inertia))
            .map(|(v, (m, i))| 0.5 * m * (v[0] * v[0] + v[1] * v[1]) + 0.5 * i * v[2] * v[2])
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_are_shared_and_mass_is_density_times_area() {
        let init: Vec<GrainInit> = [6, 64, 6, 5]
            .iter()
            .enumerate()
            .map(|(k, &n)| GrainInit {
                sides: n,
                radius: 0.0025,
                x: k as f64,
                y: 0.0,
                angle: 4.0,
            })
            .collect();
        let g = Grains::new(&init, &MaterialParams::default());
        assert_eq!(g.shapes.len(), 3);
        assert_eq!(g.shape, vec![0, 1, 0, 2]);
        assert!((g.mass[0] - 2830.0 * polygon_area(6, 0.0025)).abs() < 1e-15);
        assert!(g.theta[0] <= std::f64::consts::PI && g.theta[0] > -std::f64::consts::PI);
        assert_eq!(g.kinetic_energy(), 0.0);
    }
}
