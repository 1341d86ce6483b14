//! Regular N-gons: vertices, exact area and moment of inertia.
//!
//! A grain is a regular polygon with N ≥ 3 sides, circum-radius r \[m\], centre of mass c and
//! orientation θ \[rad\]; vertex k sits at c + r·(cos(θ + 2πk/N), sin(θ + 2πk/N)), k = 0..N−1,
//! counter-clockwise. The unit table (cos 2πk/N, sin 2πk/N) is computed once per N; a world
//! vertex is then a rotation by (cos θ, sin θ) — four multiplications, no trigonometry.

use std::f64::consts::PI;

/// Exact area of a regular N-gon of circum-radius r: A = (N/2)·r²·sin(2π/N) \[m²\].
pub fn polygon_area(sides: u32, radius: f64) -> f64 {
    let n = sides as f64;
    0.5 * n * radius * radius * (2.0 * PI / n).sin()
}

/// Moment of inertia about the centroid of a uniform regular N-gon of mass m and circum-radius
/// r: I = (m r²/6)·(1 + 2 cos²(π/N)) [kg m²]. Limits: square m r²/3 (= m s²/6), disc m r²/2.
pub fn polygon_inertia(sides: u32, radius: f64, mass: f64) -> f64 {
    let c = (PI / sides as f64).cos();
    mass * radius * radius / 6.0 * (1.0 + 2.0 * c * c)
}

/// The unit regular N-gon: vertex directions (cos 2πk/N, sin 2πk/N), k = 0..N−1.
#[derive(Clone, Debug, PartialEq)]
pub struct UnitPolygon {
    sides: u32,
    /// Vertex directions, counter-clockwise from angle 0.
    pub dirs: Vec<[f64; 2]>,
    /// Outward unit normal of edge k (vertex k → k+1): (cos((k+½)·2π/N), sin((k+½)·2π/N)).
    pub normals: Vec<[f64; 2]>,
    /// cos(π/N): the apothem (distance of every edge from the centre) per unit circum-radius.
    apothem: f64,
}

impl UnitPolygon {
    /// Table of a regular N-gon; `sides` must be ≥ 3.
    pub fn new(sides: u32) -> UnitPolygon {
        assert!(sides >= 3, "a polygon needs at least 3 sides");
        let h = 2.0 * PI / sides as f64;
        let dirs = (0..sides)
            .map(|k| {
                let (s, c) = (h * k as f64).sin_cos();
                [c, s]
            })
            .collect();
        let normals = (0..sides)
            .map(|k| {
                let (s, c) = (h * (k as f64 + 0.5)).sin_cos();
                [c, s]
            })
            .collect();
        UnitPolygon {
            sides,
            dirs,
            normals,
            apothem: (0.5 * h).cos(),
        }
    }

    /// Apothem per unit circum-radius, cos(π/N).
    #[inline]
    pub fn apothem(&self) -> f64 {
        self.apothem
    }

    /// Number of sides N.
    pub fn sides(&self) -> u32 {
        self.sides
    }

    /// Angular pitch 2π/N of the vertices \[rad\].
    pub fn pitch(&self) -> f64 {
        2.0 * PI / self.sides as f64
    }

    /// World coordinates of vertex k for a polygon at `c` with radius r and (cos θ, sin θ).
    #[inline]
    pub fn vertex(&self, k: usize, c: [f64; 2], r: f64, cs: [f64; 2]) -> [f64; 2] {
        let u = self.dirs[k];
        [
            c[0] + r * (cs[0] * u[0] - cs[1] * u[1]),
            c[1] + r * (cs[1] * u[0] + cs[0] * u[1]),
        ]
    }

    /// All N vertices in world coordinates, counter-clockwise.
    pub fn vertices(&self, c: [f64; 2], r: f64, theta: f64) -> Vec<[f64; 2]> {
        let (s, co) = theta.sin_cos();
        (0..self.dirs.len())
            .map(|k| self.vertex(k, c, r, [co, s]))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Area and second moment of a polygon by decomposition into triangles (0, v_k, v_k+1).
    fn numeric_area_inertia(v: &[[f64; 2]], c: [f64; 2], rho: f64) -> (f64, f64) {
        let (mut a, mut j) = (0.0, 0.0);
        for k in 0..v.len() {
            let p = [v[k][0] - c[0], v[k][1] - c[1]];
            let q = [
                v[(k + 1) % v.len()][0] - c[0],
                v[(k + 1) % v.len()][1] - c[1],
            ];
            let cr = p[0] * q[1] - p[1] * q[0];
            a += 0.5 * cr;
            // polar moment of the triangle (0, p, q) about the origin
            j += cr / 12.0
                * (p[0] * p[0]
                    + p[0] * q[0]
                    + q[0] * q[0]
                    + p[1] * p[1]
                    + p[1] * q[1]
                    + q[1] * q[1]);
        }
        (a, rho * j)
    }

    #[test]
    fn area_and_inertia_match_triangle_decomposition() {
        for &n in &[3u32, 4, 5, 6, 13, 64, 128, 1000] {
            let r = 0.0025 + n as f64 * 1e-5;
            let unit = UnitPolygon::new(n);
            let c = [0.3, -0.2];
            let v = unit.vertices(c, r, 0.7);
            let rho = 2830.0;
            let (a, i) = numeric_area_inertia(&v, c, rho);
            let exact_a = polygon_area(n, r);
            assert!(
                (a - exact_a).abs() < 1e-12 * exact_a,
                "N={n}: {a} vs {exact_a}"
            );
            let exact_i = polygon_inertia(n, r, rho * exact_a);
            assert!(
                (i - exact_i).abs() < 1e-10 * exact_i,
                "N={n}: {i} vs {exact_i}"
            );
        }
    }

    #[test]
    fn limits_square_and_disc() {
        let r = 2.0;
        // square: side s = r√2, I = m s²/6
        assert!((polygon_inertia(4, r, 1.0) - 2.0 * r * r / 6.0).abs() < 1e-12);
        assert!((polygon_area(4, r) - 2.0 * r * r).abs() < 1e-12);
        let big = 1_000_000;
        assert!((polygon_inertia(big, r, 1.0) - r * r / 2.0).abs() < 1e-9);
        assert!((polygon_area(big, r) - PI * r * r).abs() < 1e-9);
    }

    #[test]
    fn vertices_are_ccw_on_circumcircle() {
        let unit = UnitPolygon::new(7);
        let v = unit.vertices([1.0, 2.0], 0.5, -1.1);
        for k in 0..7 {
            let d = ((v[k][0] - 1.0).powi(2) + (v[k][1] - 2.0).powi(2)).sqrt();
            assert!((d - 0.5).abs() < 1e-15);
            let p = v[k];
            let q = v[(k + 1) % 7];
            assert!((p[0] - 1.0) * (q[1] - 2.0) - (p[1] - 2.0) * (q[0] - 1.0) > 0.0);
        }
        let a0 = (v[0][1] - 2.0).atan2(v[0][0] - 1.0);
        assert!((a0 + 1.1).abs() < 1e-14);
    }
}
