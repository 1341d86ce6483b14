//! Overlap of a regular polygon with a wall, i.e. with the half-plane {x : x·n ≥ s_w}.
//!
//! n is the unit wall normal pointing from the grains into the wall and s_w = n·x_w for any
//! point x_w on the wall line. The vertex of deepest penetration is the one whose direction is
//! closest to n, k* = round((φ_n − θ)·N/2π) mod N (φ_n = angle of n); the penetrating vertices
//! form the contiguous chain around k*, found by walking both ways while the depth
//! s_k = v_k·n − s_w is positive. The overlap polygon is that chain closed by its two crossing
//! points q_in, q_out on the wall line; the cost is O(chain), not O(N).

use super::shape::UnitPolygon;
use std::f64::consts::PI;

/// Overlap of a grain with a wall.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallOverlap {
    /// Overlap area A \[m²\].
    pub area: f64,
    /// Centroid P of the overlap \[m\], world coordinates.
    pub centroid: [f64; 2],
    /// Contact width w = |q_out − q_in| \[m\] along the wall.
    pub width: f64,
}

/// Overlap of the polygon (centre c, radius r, orientation θ with (cos θ, sin θ) = cs) with the
/// half-plane x·n ≥ s_w; `normal_angle` is the angle φ_n of n. `None` if they do not overlap.
#[allow(clippy::too_many_arguments)]
pub fn halfplane_overlap(
    unit: &UnitPolygon,
    c: [f64; 2],
    r: f64,
    theta: f64,
    cs: [f64; 2],
    n: [f64; 2],
    normal_angle: f64,
    s_w: f64,
) -> Option<WallOverlap> {
    let sc = c[0] * n[0] + c[1] * n[1] - s_w; // signed depth of the centre (negative outside)
    if sc + r <= 0.0 {
        return None;
    }
    let nv = unit.dirs.len();
    let (rc, rs) = (r * cs[0], r * cs[1]);
    let rel = |k: usize| {
        let u = unit.dirs[k];
        [rc * u[0] - rs * u[1], rs * u[0] + rc * u[1]]
    };
    let depth = |v: [f64; 2]| v[0] * n[0] + v[1] * n[1] + sc;
    // nearest vertex to n: round((φ_n − θ)·N/2π) mod N, with φ_n − θ ∈ [−3π, 3π]
    let x = (normal_angle - theta) * (nv as f64 / (2.0 * PI)) + (2 * nv) as f64 + 0.5;
    let mut kstar = x as usize; // in [0, 4N): reduce without an integer division
    while kstar >= nv {
        kstar -= nv;
    }
    if depth(rel(kstar)) <= 0.0 {
        return None;
    }
    let next = |k: usize| if k + 1 == nv { 0 } else { k + 1 };
    let prev = |k: usize| if k == 0 { nv - 1 } else { k - 1 };
    let mut first = kstar;
    let mut count = 1;
    while count < nv && depth(rel(prev(first))) > 0.0 {
        first = prev(first);
        count += 1;
    }
    let mut last = kstar;
    while count < nv && depth(rel(next(last))) > 0.0 {
        last = next(last);
        count += 1;
    }
    if count == nv {
        // the whole grain is inside the wall
        let a = super::shape::polygon_area(unit.sides(), r);
        return Some(WallOverlap {
            area: a,
            centroid: c,
            width: 0.0,
        });
    }
    let cross_point = |inside: usize, outside: usize| {
        let (p, q) = (rel(inside), rel(outside));
        let (sp, sq) = (depth(p), depth(q));
        let f = sp / (sp - sq);
        [p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1])]
    };
    let q_in = cross_point(first, prev(first));
    let q_out = cross_point(last, next(last));
    // shoelace of q_in, v_first..v_last, q_out relative to q_in
    let (mut a2, mut cx, mut cy) = (0.0, 0.0, 0.0);
    let mut add = |u: [f64; 2], v: [f64; 2]| {
        let (ux, uy, vx, vy) = (
            u[0] - q_in[0],
            u[1] - q_in[1],
            v[0] - q_in[0],
            v[1] - q_in[1],
        );
        let cr = ux * vy - uy * vx;
        a2 += cr;
        cx += cr * (ux + vx);
        cy += cr * (uy + vy);
    };
    let mut k = first;
    let mut pv = rel(k);
    while k != last {
        k = next(k);
        let v = rel(k);
        add(pv, v);
        pv = v;
    }
    add(pv, q_out);
    if a2 <= 0.0 {
        return None;
    }
    let centroid = [
        c[0] + q_in[0] + cx / (3.0 * a2),
        c[1] + q_in[1] + cy / (3.0 * a2),
    ];
    let width = ((q_out[0] - q_in[0]).powi(2) + (q_out[1] - q_in[1]).powi(2)).sqrt();
    Some(WallOverlap {
        area: 0.5 * a2,
        centroid,
        width,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_on_floor() {
        // square of side s = r√2 with flat bottom (θ = π/4), sunk by δ into the floor y ≤ 0
        let u = UnitPolygon::new(4);
        let r = 1.0;
        let half = r / 2f64.sqrt();
        let delta = 1e-4;
        let th = PI / 4.0;
        let c = [0.3, half - delta];
        let o = halfplane_overlap(
            &u,
            c,
            r,
            th,
            [th.cos(), th.sin()],
            [0.0, -1.0],
            -PI / 2.0,
            0.0,
        )
        .unwrap();
        assert!((o.area - 2.0 * half * delta).abs() < 1e-12, "{}", o.area);
        assert!((o.centroid[0] - 0.3).abs() < 1e-12 && (o.centroid[1] + delta / 2.0).abs() < 1e-12);
        assert!((o.width - 2.0 * half).abs() < 1e-12);
    }

    #[test]
    fn hexagon_corner_into_right_wall() {
        // vertex 0 points along +x; wall x ≥ 1; penetration δ gives a triangle of height δ and
        // base 2δ·tan(60°)
        let u = UnitPolygon::new(6);
        let delta = 1e-3;
        let c = [1.0 - 0.5 + delta, 0.0];
        let o = halfplane_overlap(&u, c, 0.5, 0.0, [1.0, 0.0], [1.0, 0.0], 0.0, 1.0).unwrap();
        let base = 2.0 * delta * (PI / 3.0).tan();
        assert!((o.area - 0.5 * base * delta).abs() < 1e-15);
        assert!((o.centroid[0] - (1.0 + delta / 3.0)).abs() < 1e-12);
        assert!(
            halfplane_overlap(&u, [0.4, 0.0], 0.5, 0.0, [1.0, 0.0], [1.0, 0.0], 0.0, 1.0).is_none()
        );
    }
}
