//! The combinatorial form of an overlap, and how long it is certain to last.
//!
//! The boundary of A ∩ B (A, B convex) is a cycle of edges, each lying on an edge of A or of
//! B. Its vertices are where consecutive edges meet: a vertex of A (two consecutive edges of
//! A), a vertex of B, or a crossing of an edge of A with an edge of B. That cycle, the
//! *topology* of the overlap ([`Topology`]), fixes the overlap polygon: its vertices follow
//! from the two polygons' placement alone, a crossing by solving for the point on both edge
//! lines ([`overlap_from_topology`]), with no clipping.
//!
//! **When it holds.** The cycle changes only when a vertex of one polygon passes through the
//! boundary of the other: a crossing can appear, vanish or move to another edge only where it
//! passes an end of its edge, i.e. where a vertex of one polygon lies on an edge of the other,
//! and the in/out status of a vertex changes only on the other's boundary. The cycle depends
//! on B's placement relative to A only; seen from A, a change of B's placement by Δc (its
//! centre) and Δφ (its turn) moves every point of B by at most |Δc| + r_B·|Δφ|, and so every
//! distance between a vertex of one polygon and the boundary of the other by at most as
//! much. So if every vertex of either polygon is at least δ from the other's boundary, the
//! cycle is unchanged while |Δc| + r_B·|Δφ| < δ. The bound used is
//! δ = min over the vertices v of both polygons of |max_l s_l(v)| ([`topology_margin`]), s_l(v)
//! being the signed distance of v from edge line l of the other polygon, positive outside:
//! for v inside, −max_l s_l is its exact distance from the boundary; for v outside, the other
//! polygon lies inside every edge line, so max_l s_l ≤ its distance.
//!
//! The pair loop ([`crate::world::pairs`]) keeps a contact's topology, δ and B's placement
//! seen from A. While the placement has moved by less than δ, it computes the overlap from the
//! topology. The measure is the relative placement, not the grains' path lengths (as for the
//! separation certificates): in a sheared packing neighbours move together at the flow
//! speed, far faster than they move against each other, and a contact vibrating in place
//! keeps its certificate. The results differ from the clipping's in the last bits only (other
//! operations on the same exact polygon), and stay independent of the thread count (each
//! pair's evaluation still depends on its own slot alone).

use super::clip::{Overlap, SmallPoly, OWNER_A, OWNER_B, SMALL_ROOM};
use super::overlap::{Chain, Facing, PolygonRef, SMALL_POLYGON};

/// Bits of an edge index in a clipping label (`owner | index << LABEL_SHIFT`) and in a
/// [`Topology`] entry.
pub const LABEL_SHIFT: u32 = 2;
/// The owner part of a clipping label.
pub const OWNER_MASK: u8 = (1 << LABEL_SHIFT) - 1;
/// Polygons of at most this many sides carry their edge indices in the clipping labels (a u8
/// holds 6 bits of index above the 2-bit owner), and so can have their topology held.
pub const MAX_HELD_SIDES: usize = 64;
/// Most edges a [`Topology`] holds (7 bits each after a 4-bit length in a u64).
pub const TOPOLOGY_ROOM: usize = 8;

/// The clipping label of edge `k` of an `n`-gon owned by `owner`: the index rides above the
/// owner where it fits ([`MAX_HELD_SIDES`]).
#[inline]
pub fn edge_label(owner: u8, k: usize, n: usize) -> u8 {
    if n <= MAX_HELD_SIDES {
        owner | ((k as u8) << LABEL_SHIFT)
    } else {
        owner
    }
}

/// The edge cycle of an overlap polygon of two polygons of at most [`MAX_HELD_SIDES`] sides,
/// in a u64: bits 0–3 the number of edges n (0: none, at most [`TOPOLOGY_ROOM`]), then per
/// edge 7 bits, bit 6 set for an edge of B and bits 0–5 its index (edge k runs from vertex k
/// to k + 1), in the polygon's counter-clockwise order.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Topology(pub u64);

impl Topology {
    /// Number of edges (0 for none).
    #[inline]
    pub fn len(self) -> usize {
        (self.0 & 0xf) as usize
    }

    /// Whether no topology is held.
    #[inline]
    pub fn is_empty(self) -> bool {
        self.len() == 0
    }

    /// Edge `k`: (is an edge of B, index).
    #[inline]
    fn edge(self, k: usize) -> (bool, usize) {
        let e = (self.0 >> (4 + 7 * k)) & 0x7f;
        (e & 0x40 != 0, (e & 0x3f) as usize)
    }

    /// The cycle of a clipped polygon of `n` vertices whose labels `label(k)` carry the edge
    /// indices (`owner | index << LABEL_SHIFT`, see [`super::overlap`]), if it is one a
    /// topology can hold: at most [`TOPOLOGY_ROOM`] edges, of A and B only (no fan radius),
    /// and consecutive edges of one polygon adjacent on it (a rounding-degenerate clip, e.g. a
    /// repeated vertex, is not held). `na`, `nb`: the sides of A and B.
    pub fn of_labels(n: usize, label: impl Fn(usize) -> u8, na: usize, nb: usize) -> Option<Topology> {
        if !(3..=TOPOLOGY_ROOM).contains(&n) || na > MAX_HELD_SIDES || nb > MAX_HELD_SIDES {
            return None;
        }
        let mut bits = n as u64;
        let entry = |k: usize| {
            let o = label(k);
            (o & OWNER_MASK, (o >> LABEL_SHIFT) as usize)
        };
        for k in 0..n {
            let (owner, idx) = entry(k);
            let (prev_owner, prev_idx) = entry(if k == 0 { n - 1 } else { k - 1 });
            let sides = match owner {
                OWNER_A => na,
                OWNER_B => nb,
                _ => return None,
            };
            if idx >= sides || (owner == prev_owner && (prev_idx + 1) % sides != idx) {
                return None;
            }
            bits |= ((((owner == OWNER_B) as u64) << 6) | idx as u64) << (4 + 7 * k);
        }
        Some(Topology(bits))
    }

    /// [`Topology::of_labels`] of a polygon clipped on the fixed buffers.
    pub fn of_clipped(p: &SmallPoly, na: usize, nb: usize) -> Option<Topology> {
        Topology::of_labels(p.len, |k| p.o[k % SMALL_ROOM], na, nb)
    }
}

/// The placed geometry of one polygon in the frame of A's centre: vertex k at
/// `off + r·R(θ)·u_k`, edge line k at x·m_k = h_k with m_k = R(θ)·n_k.
struct Placed<'a> {
    p: &'a PolygonRef<'a>,
    off: [f64; 2],
}

impl Placed<'_> {
    #[inline]
    fn vertex(&self, k: usize) -> [f64; 2] {
        let u = self.p.unit.dirs[k];
        let (rc, rs) = (self.p.r * self.p.cs[0], self.p.r * self.p.cs[1]);
        [self.off[0] + rc * u[0] - rs * u[1], self.off[1] + rs * u[0] + rc * u[1]]
    }

    /// Outward unit normal m_k and offset h_k of edge line k.
    #[inline]
    fn line(&self, k: usize) -> ([f64; 2], f64) {
        let u = self.p.unit.normals[k];
        let (c, s) = (self.p.cs[0], self.p.cs[1]);
        let m = [c * u[0] - s * u[1], s * u[0] + c * u[1]];
        (m, self.p.r * self.p.unit.apothem() + m[0] * self.off[0] + m[1] * self.off[1])
    }
}

/// The overlap of A and B whose cycle is `topo` (module docs), computed in A's frame and
/// summarised as the clipping's polygon is ([`SmallPoly::summarize`]); `None` where the cycle
/// gives no polygon of positive area (the caller then clips). `out` is scratch.
#[inline]
pub fn overlap_from_topology(
    a: &PolygonRef<'_>,
    b: &PolygonRef<'_>,
    topo: Topology,
    out: &mut SmallPoly,
) -> Option<Overlap> {
    let n = topo.len();
    if n < 3 {
        return None;
    }
    let pa = Placed { p: a, off: [0.0, 0.0] };
    let pb = Placed { p: b, off: [b.c[0] - a.c[0], b.c[1] - a.c[1]] };
    let mut prev = topo.edge(n - 1);
    for k in 0..n {
        let cur = topo.edge(k);
        out.v[k] = match (prev.0, cur.0) {
            (false, false) => pa.vertex(cur.1),
            (true, true) => pb.vertex(cur.1),
            (in_b, _) => {
                let (ea, eb) = if in_b { (cur.1, prev.1) } else { (prev.1, cur.1) };
                let ((ma, ha), (mb, hb)) = (pa.line(ea), pb.line(eb));
                // m_a·x = h_a and m_b·x = h_b by Cramer's rule
                let det = ma[0] * mb[1] - ma[1] * mb[0];
                if det == 0.0 {
                    return None;
                }
                let inv = 1.0 / det;
                [(ha * mb[1] - hb * ma[1]) * inv, (ma[0] * hb - mb[0] * ha) * inv]
            }
        };
        out.o[k] = if cur.0 { OWNER_B } else { OWNER_A };
        prev = cur;
    }
    out.len = n;
    let mut o = out.summarize()?;
    o.centroid = [o.centroid[0] + a.c[0], o.centroid[1] + a.c[1]];
    Some(o)
}

/// δ of the module docs: a lower bound on the distance of every vertex of A from ∂B and of
/// every vertex of B from ∂A \[m\]. For polygons of at most [`SMALL_POLYGON`] sides every
/// vertex is tested against every edge line; otherwise `local_margin`.
pub fn topology_margin(a: &PolygonRef<'_>, b: &PolygonRef<'_>) -> f64 {
    let (na, nb) = (a.unit.dirs.len(), b.unit.dirs.len());
    if na > SMALL_POLYGON || nb > SMALL_POLYGON {
        return local_margin(a, b);
    }
    let pa = Placed { p: a, off: [0.0, 0.0] };
    let pb = Placed { p: b, off: [b.c[0] - a.c[0], b.c[1] - a.c[1]] };
    let mut lines_a = [([0.0; 2], 0.0); SMALL_POLYGON];
    let mut lines_b = [([0.0; 2], 0.0); SMALL_POLYGON];
    for (k, l) in lines_a.iter_mut().enumerate().take(na) {
        *l = pa.line(k);
    }
    for (k, l) in lines_b.iter_mut().enumerate().take(nb) {
        *l = pb.line(k);
    }
    let far = |v: [f64; 2], lines: &[([f64; 2], f64)]| {
        lines
            .iter()
            .map(|(m, h)| m[0] * v[0] + m[1] * v[1] - h)
            .fold(f64::NEG_INFINITY, f64::max)
            .abs()
    };
    let mut delta = f64::INFINITY;
    for k in 0..na {
        delta = delta.min(far(pa.vertex(k), &lines_b[..nb]));
    }
    for k in 0..nb {
        delta = delta.min(far(pb.vertex(k), &lines_a[..na]));
    }
    delta
}

/// [`topology_margin`] of polygons whose facing chains are known: each chain's vertices
/// against the other polygon's boundary (as in `local_margin`, the edge line found by a
/// climb), and the vertices beyond a chain by their distance from the other's circumcircle.
/// A vertex of P outside its chain's window lies outside Q's circumcircle, and along P's
/// circumcircle |v − c_Q|² = r_P² + d² − 2·r_P·d·(u·d̂) grows as u·d̂ falls away from the
/// window, so the vertex just beyond each end of the chain bounds all the others there.
/// Falls back to `local_margin` where a chain is the whole polygon.
pub fn chain_margin(a: &PolygonRef<'_>, fa: &Facing, b: &PolygonRef<'_>, fb: &Facing) -> f64 {
    match (side_margin(a, fa, b, fb), side_margin(b, fb, a, fa)) {
        (Some(x), Some(y)) => x.min(y),
        _ => local_margin(a, b),
    }
}

/// The vertices of p's chain and the two just beyond it against q ([`chain_margin`]); `None`
/// where p's chain is the whole polygon or a vertex beyond it is not outside q's circumcircle.
fn side_margin(p: &PolygonRef<'_>, fp: &Facing, q: &PolygonRef<'_>, fq: &Facing) -> Option<f64> {
    let Chain::Range { start, edges } = fp.chain else {
        return None;
    };
    let (n, nq) = (p.unit.dirs.len(), q.unit.dirs.len());
    let pp = Placed { p, off: [0.0, 0.0] };
    let qq = Placed { p: q, off: [q.c[0] - p.c[0], q.c[1] - p.c[1]] };
    let side = |l: usize, v: [f64; 2]| {
        let (m, h) = qq.line(l);
        m[0] * v[0] + m[1] * v[1] - h
    };
    // s_l(v) = |v − c_q|·cos(∠m_l − ∠(v − c_q)) − h is unimodal in l: climb to its maximum,
    // from the edge at q's vertex facing p (then from the last vertex's)
    let mut l = fq.nearest.min(nq - 1);
    let mut delta = f64::INFINITY;
    for e in 0..=edges {
        let v = pp.vertex((start + e) % n);
        let mut best = side(l, v);
        loop {
            let up = if l + 1 == nq { 0 } else { l + 1 };
            let su = side(up, v);
            if su <= best {
                break;
            }
            (l, best) = (up, su);
        }
        loop {
            let down = if l == 0 { nq - 1 } else { l - 1 };
            let sd = side(down, v);
            if sd <= best {
                break;
            }
            (l, best) = (down, sd);
        }
        delta = delta.min(best.abs());
    }
    for k in [(start + n - 1) % n, (start + edges + 1) % n] {
        let v = pp.vertex(k);
        let w = [v[0] - qq.off[0], v[1] - qq.off[1]];
        let gap = (w[0] * w[0] + w[1] * w[1]).sqrt() - q.r;
        if !(gap > 0.0) {
            return None;
        }
        delta = delta.min(gap);
    }
    Some(delta)
}

/// [`topology_margin`] for many-sided polygons, without the N·M tests. For a regular polygon
/// Q with centre c, max_l s_l(v) = |v − c|·max_l cos∠(v − c, m_l) − h is reached at the edge
/// whose normal is closest in angle to v − c: that edge and its two neighbours (against an
/// angle off by rounding) give it exactly. A vertex v with |v − c| ≥ r_Q + δ is at least δ
/// from Q (Q lies in its circumcircle) and is skipped once δ is below that.
fn local_margin(a: &PolygonRef<'_>, b: &PolygonRef<'_>) -> f64 {
    let mut delta = f64::INFINITY;
    // vertices of `p` against the edge lines of `q`, both relative to p's centre
    let mut pass = |p: &PolygonRef<'_>, q: &PolygonRef<'_>| {
        let pp = Placed { p, off: [0.0, 0.0] };
        let qq = Placed { p: q, off: [q.c[0] - p.c[0], q.c[1] - p.c[1]] };
        let nq = q.unit.dirs.len();
        let pitch = std::f64::consts::TAU / nq as f64;
        for k in 0..p.unit.dirs.len() {
            let v = pp.vertex(k);
            let w = [v[0] - qq.off[0], v[1] - qq.off[1]];
            let d2 = w[0] * w[0] + w[1] * w[1];
            let reach = q.r + delta;
            if d2 >= reach * reach {
                continue;
            }
            // normal k of q points at angle θ_q + (k + ½)·pitch
            let psi = w[1].atan2(w[0]) - q.theta;
            let c = ((psi / pitch - 0.5).round() as i64).rem_euclid(nq as i64) as usize;
            let mut top = f64::NEG_INFINITY;
            for l in [c + nq - 1, c, c + 1] {
                let (m, h) = qq.line(l % nq);
                top = top.max(m[0] * v[0] + m[1] * v[1] - h);
            }
            delta = delta.min(top.abs());
        }
    };
    pass(a, b);
    pass(b, a);
    delta
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::overlap::polygon_overlap_or_gap_topology;
    use crate::geometry::{polygon_overlap, Scratch, UnitPolygon};
    use proptest::prelude::*;

    fn placed(u: &UnitPolygon, c: [f64; 2], r: f64, theta: f64) -> PolygonRef<'_> {
        PolygonRef::new(u, c, r, theta)
    }

    #[test]
    fn vertex_in_edge_triangle_has_three_edges_and_its_margin_is_the_depth() {
        // two squares: A's corner (at angle 0 after θ = 0: vertex 0 on +x) pokes 1e-4 m into
        // B's left edge
        let sq = UnitPolygon::new(4);
        let r = 0.005;
        let apo = r * sq.apothem();
        let a = placed(&sq, [0.0, 0.0], r, 0.0);
        let b = placed(&sq, [r + apo - 1e-4, 0.0], r, std::f64::consts::FRAC_PI_4);
        let mut s = Scratch::default();
        let (o, held) = polygon_overlap_or_gap_topology(&a, &b, &mut s, true, &mut Default::default()).unwrap();
        let (topo, delta) = held.expect("a held topology");
        assert_eq!(delta, topology_margin(&a, &b));
        assert_eq!(topo.len(), 3);
        // the triangle of depth h = 1e-4 and half-width h (45° edges): area h²
        assert!((o.area - 1e-8).abs() < 1e-20, "{}", o.area);
        let m = topology_margin(&a, &b);
        assert!((m - 1e-4).abs() < 1e-15, "{m}");
        let f = overlap_from_topology(&a, &b, topo, &mut SmallPoly::default()).unwrap();
        assert!((f.area - o.area).abs() < 1e-20);
        assert!((f.centroid[0] - o.centroid[0]).abs() < 1e-16);
        assert!((f.centroid[1] - o.centroid[1]).abs() < 1e-16);
    }

    /// The polygon `p` after the rigid motion x ↦ R(ψ)·x + t of the plane.
    fn carried<'a>(p: &PolygonRef<'a>, psi: f64, t: [f64; 2]) -> PolygonRef<'a> {
        let (s, c) = psi.sin_cos();
        let x = [c * p.c[0] - s * p.c[1] + t[0], s * p.c[0] + c * p.c[1] + t[1]];
        PolygonRef::new(p.unit, x, p.r, p.theta + psi)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(6000))]

        /// Within its certificate, the overlap from the held topology is the clipping's
        /// (the reference, [`polygon_overlap`], on the moved pair), up to rounding: B's
        /// placement seen from A changed by Δc and Δφ with |Δc| + r_B·|Δφ| below the margin,
        /// and the pair then carried anywhere by a common rigid motion (which changes nothing).
        #[test]
        fn held_topology_gives_the_clipped_overlap_within_its_margin(
            na in prop_oneof![3u32..=8, Just(13u32), Just(64u32)],
            nb in prop_oneof![3u32..=8, Just(13u32), Just(64u32), Just(128u32)],
            rb in 0.5f64..2.0,
            ta in -3.2f64..3.2, tb in -3.2f64..3.2,
            dir in -3.2f64..3.2, depth in 0.0f64..1.0,
            use_frac in 0.0f64..0.999,
            mx in -1.0f64..1.0, my in -1.0f64..1.0, mphi in -1.0f64..1.0,
            psi in -3.2f64..3.2, cx in -10.0f64..10.0, cy in -10.0f64..10.0,
        ) {
            let (ua, ub) = (UnitPolygon::new(na), UnitPolygon::new(nb));
            let ra = 1.0;
            // from circumcircles touching (depth 0) to coinciding centres (depth 1), mostly
            // shallow as contacts are
            let d = (ra + rb) * (1.0 - depth * depth);
            let a = placed(&ua, [0.0, 0.0], ra, ta);
            let b = placed(&ub, [d * dir.cos(), d * dir.sin()], rb, tb);
            let mut s = Scratch::default();
            let Ok((_, Some((topo, delta)))) = polygon_overlap_or_gap_topology(&a, &b, &mut s, false, &mut Default::default()) else {
                return Ok(());
            };
            // the margin from the chains is a lower bound of the one from every vertex
            prop_assert!(delta <= topology_margin(&a, &b) * (1.0 + 1e-12) + 1e-15);
            // spend a fraction of δ on a random change of B's placement
            let unit = (mx * mx + my * my).sqrt() + rb * mphi.abs();
            prop_assume!(unit > 1e-9);
            let k = use_frac * delta / unit;
            let b = PolygonRef::new(&ub, [b.c[0] + k * mx, b.c[1] + k * my], rb, b.theta + k * mphi);
            let (a2, b2) = (carried(&a, psi, [cx, cy]), carried(&b, psi, [cx, cy]));
            let reference = polygon_overlap(&a2, &b2, &mut s).expect("still in contact");
            let fast = overlap_from_topology(&a2, &b2, topo, &mut SmallPoly::default()).expect("a polygon");
            // the same exact polygon by other operations: a few ulp per vertex coordinate
            // (radii ≤ 2), times the perimeter (< 8)
            let tol = 1e-13;
            prop_assert!((fast.area - reference.area).abs() <= tol, "area {} vs {}", fast.area, reference.area);
            prop_assert!((fast.centroid[0] - reference.centroid[0]).abs() <= 1e-12);
            prop_assert!((fast.centroid[1] - reference.centroid[1]).abs() <= 1e-12);
            prop_assert_eq!(fast.points, reference.points);
            prop_assert!((fast.width - reference.width).abs() <= 1e-12, "width {} vs {}", fast.width, reference.width);
            match (fast.tangent, reference.tangent) {
                (Some(t), Some(u)) => prop_assert!((t[0] - u[0]).abs() + (t[1] - u[1]).abs() <= 1e-9, "{:?} vs {:?}", t, u),
                (None, None) => {}
                (t, u) => prop_assert!(false, "tangent {:?} vs {:?}", t, u),
            }
        }
    }
}
