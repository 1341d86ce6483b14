//! Exact overlap of two regular polygons from their local edge chains.
//!
//! Every point of A ∩ B lies in the lens L = D_A ∩ D_B of the two circumcircles. Seen from the
//! centre c_A, L lies within the angular window ψ ± β around the direction ψ of c_B, with
//!
//! * β = asin(r_B/d) (the tangent cone to D_B) when the tangent points lie inside D_A, i.e.
//!   d² − r_B² ≤ r_A²;
//! * β = α with cos α = (r_A² + d² − r_B²)/(2 r_A d) (the circle intersection points) otherwise;
//! * β = π (no restriction) when c_A ∈ D_B (d ≤ r_B).
//!
//! An edge k of A spans the angles [θ_A + 2πk/N, θ_A + 2π(k+1)/N] seen from c_A, and its
//! circular segment lies in that sector; so the only edges of A that can bound A ∩ B are those
//! whose span meets the window. With the chain k_lo..k_hi of those edges, the *fan*
//! Ã = conv{c_A, v_klo, …, v_khi+1} = A ∩ sector satisfies A ∩ L ⊂ Ã ⊂ A, hence
//! Ã ∩ B̃ = A ∩ B exactly, as long as the fan is convex (chain span ≤ π; otherwise the whole
//! polygon is used). The fan's two radii are labelled artificial and never produce contact
//! points. The window uses [`fast_atan2`] widened by [`SELECT_MARGIN`], so it is conservative.
//! For touching 64-gons of equal size the chain holds 2–4 edges instead of 64, so the cost is
//! O(chain_A · chain_B) instead of O(N_A · N_B).

use super::angle::{fast_atan2, SELECT_MARGIN};
use super::clip::{clip_by_line, summarize, ClipPoly, Overlap, ARTIFICIAL, OWNER_A, OWNER_B};
use super::shape::UnitPolygon;
use std::f64::consts::PI;

/// A placed regular polygon: centre c [m], circum-radius r [m], orientation (θ, cos θ, sin θ).
#[derive(Clone, Copy, Debug)]
pub struct PolygonRef<'a> {
    pub c: [f64; 2],
    pub r: f64,
    /// Orientation θ [rad] (any range) and its cosine and sine.
    pub theta: f64,
    pub cs: [f64; 2],
    pub unit: &'a UnitPolygon,
}

impl<'a> PolygonRef<'a> {
    /// A polygon at `c` with radius `r` and orientation `theta`.
    pub fn new(unit: &'a UnitPolygon, c: [f64; 2], r: f64, theta: f64) -> PolygonRef<'a> {
        let (s, co) = theta.sin_cos();
        PolygonRef { c, r, theta, cs: [co, s], unit }
    }
}

/// Reusable buffers for [`polygon_overlap`] (one per thread; no allocation once warm).
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    clip: ClipPoly,
    work: [ClipPoly; 2],
}

/// The edges of a polygon that can touch its neighbour: `edges` edges starting at vertex `start`,
/// or all of them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Chain {
    Full,
    Range { start: usize, edges: usize },
}

/// Select the chain of polygon `p` facing a circle of radius `r_other` whose centre is at offset
/// `dir` (length `d`) from p's centre (module docs).
pub fn select_chain(p: &PolygonRef<'_>, dir: [f64; 2], d: f64, r_other: f64) -> Chain {
    let n = p.unit.dirs.len();
    if d <= r_other {
        return Chain::Full;
    }
    let rs = p.r;
    let c2 = d * d - r_other * r_other;
    let beta = if c2 <= rs * rs {
        fast_atan2(r_other, c2.sqrt())
    } else {
        let ca = ((rs * rs + c2) / (2.0 * rs * d)).clamp(-1.0, 1.0);
        fast_atan2((1.0 - ca * ca).max(0.0).sqrt(), ca)
    } + SELECT_MARGIN;
    let psi = fast_atan2(dir[1], dir[0]) - p.theta;
    let inv_pitch = n as f64 / (2.0 * PI);
    let lo = ((psi - beta) * inv_pitch).floor();
    let hi = ((psi + beta) * inv_pitch).floor();
    let edges = (hi - lo) as usize + 1;
    if 2 * edges > n || !lo.is_finite() {
        return Chain::Full;
    }
    let start = (lo as i64).rem_euclid(n as i64) as usize;
    Chain::Range { start, edges }
}

/// Write the fan (or the whole polygon) of `p` into `out`, in coordinates relative to `origin`,
/// labelling real edges with `owner`.
fn build_fan(p: &PolygonRef<'_>, chain: Chain, origin: [f64; 2], owner: u8, out: &mut ClipPoly) {
    let n = p.unit.dirs.len();
    let (ox, oy) = (p.c[0] - origin[0], p.c[1] - origin[1]);
    let (rc, rs) = (p.r * p.cs[0], p.r * p.cs[1]);
    out.clear();
    match chain {
        Chain::Full => {
            out.ensure(n);
            for u in &p.unit.dirs {
                out.push(ox + rc * u[0] - rs * u[1], oy + rs * u[0] + rc * u[1], owner);
            }
        }
        Chain::Range { start, edges } => {
            out.ensure(edges + 2);
            let mut k = start;
            for e in 0..=edges {
                let u = p.unit.dirs[k];
                let lab = if e == edges { ARTIFICIAL } else { owner };
                out.push(ox + rc * u[0] - rs * u[1], oy + rs * u[0] + rc * u[1], lab);
                k += 1;
                if k == n {
                    k = 0;
                }
            }
            out.push(ox, oy, ARTIFICIAL);
        }
    }
}

/// Exact overlap A ∩ B of two regular polygons: area, centroid (world coordinates) and tangent
/// (n = (t_y, −t_x) from A into B). `None` if they do not overlap.
pub fn polygon_overlap(a: &PolygonRef<'_>, b: &PolygonRef<'_>, s: &mut Scratch) -> Option<Overlap> {
    let dx = b.c[0] - a.c[0];
    let dy = b.c[1] - a.c[1];
    let d2 = dx * dx + dy * dy;
    let rsum = a.r + b.r;
    if d2 >= rsum * rsum {
        return None;
    }
    let d = d2.sqrt();
    let ca = select_chain(a, [dx, dy], d, b.r);
    let cb = select_chain(b, [-dx, -dy], d, a.r);
    let [w0, w1] = &mut s.work;
    build_fan(a, ca, a.c, OWNER_A, w0);
    build_fan(b, cb, a.c, OWNER_B, &mut s.clip);
    let clip = &s.clip;
    let m = clip.len;
    let (mut cur, mut nxt) = (w0, w1);
    for k in 0..m {
        let k1 = if k + 1 == m { 0 } else { k + 1 };
        let pa = [clip.x[k], clip.y[k]];
        let pb = [clip.x[k1], clip.y[k1]];
        if clip_by_line(cur, pa, pb, clip.o[k], nxt) {
            std::mem::swap(&mut cur, &mut nxt);
            if cur.len < 3 {
                return None;
            }
        }
    }
    let mut o = summarize(cur)?;
    o.centroid = [o.centroid[0] + a.c[0], o.centroid[1] + a.c[1]];
    Some(o)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_of_touching_64gons_is_short() {
        let u = UnitPolygon::new(64);
        let r = 0.0025;
        let a = PolygonRef::new(&u, [0.0, 0.0], r, 0.3);
        let d = 2.0 * r * (PI / 64.0).cos() - 1e-6;
        match select_chain(&a, [d, 0.0], d, r) {
            Chain::Range { edges, .. } => assert!(edges <= 5, "{edges} edges"),
            Chain::Full => panic!("full polygon for a light contact"),
        }
        // deep overlap of a small grain: centre inside the other's circumcircle
        assert_eq!(select_chain(&a, [0.001, 0.0], 0.001, r), Chain::Full);
    }

    #[test]
    fn chain_window_contains_direction() {
        let u = UnitPolygon::new(13);
        let a = PolygonRef::new(&u, [0.0, 0.0], 1.0, -2.0);
        for k in 0..100 {
            let phi = k as f64 * 0.0731;
            let dir = [1.9 * phi.cos(), 1.9 * phi.sin()];
            if let Chain::Range { start, edges } = select_chain(&a, dir, 1.9, 1.0) {
                let pitch = u.pitch();
                let rel = (phi - (-2.0) - start as f64 * pitch).rem_euclid(2.0 * PI);
                assert!(rel < edges as f64 * pitch, "phi={phi} start={start} edges={edges}");
            }
        }
    }
}
