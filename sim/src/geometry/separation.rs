//! Separating-axis rejection on the facing edges of two regular polygons.
//!
//! Two convex polygons are disjoint iff the normal of one of their edges separates them (the
//! separating-axis theorem). Testing every edge costs O(N·M); but when two polygons have
//! overlapping circumcircles and are still apart, the separating edge is almost always the
//! edge of one of them facing the other (of the two edges at the vertex nearest the direction
//! d̂ of the line of centres, the one turned more towards d̂; found by
//! [`super::overlap::select_chain`]). So [`facing_edges_separate`] tests just those two axes
//! and returns `true` only when one of them separates:
//! a conservative test, never a false rejection, after which the exact clipping handles
//! everything else.
//!
//! Edge k of a regular N-gon (vertex k → k+1) has the outward unit normal
//! m_k = (cos((k+½)·2π/N), sin((k+½)·2π/N)) in the polygon's frame and lies at the apothem
//! a = r·cos(π/N) from the centre. Along m (world frame, outward from A), the gap between A
//! and B is g = (c_B − c_A)·m − a_A − h_B(−m), with h_B(w) = r_B·max_j u_j·w the support of B
//! (its extent from c_B along w); g ≥ 0 means no area overlap (touching counts as apart, as
//! in the centre-line test).
//!
//! The test is applied to polygons of at most [`super::overlap::SMALL_POLYGON`] sides (see
//! [`Facing::has_edge`]): on the hexagon pile it rejects every pair that the centre-line test
//! leaves and the clipping finds apart (27 % of the Verlet pairs), which then cost ~50 ns instead
//! of ~105 ns; for 64-gons such pairs are rare (4 %) and the test would cost more on the
//! contacts than it saves. Since it costs ~20 ns on a pair in contact, the engine skips it for
//! the pairs in contact at the previous step ([`super::overlap::polygon_overlap_hinted`]).

use super::overlap::{Chain, Facing, PolygonRef};

/// Support h(w) = r·max_j u_j·w of polygon `p` along the world direction `w` (brute force:
/// the test is used for polygons of at most [`super::overlap::SMALL_POLYGON`] sides only).
#[inline]
fn support(p: &PolygonRef<'_>, w: [f64; 2]) -> f64 {
    // w in the polygon's own frame
    let (c, s) = (p.cs[0], p.cs[1]);
    let (lx, ly) = (w[0] * c + w[1] * s, w[1] * c - w[0] * s);
    let best = p
        .unit
        .dirs
        .iter()
        .map(|u| u[0] * lx + u[1] * ly)
        .fold(f64::NEG_INFINITY, |m, v| if v > m { v } else { m });
    p.r * best
}

/// The gap g = (c_q − c_p)·m − a_p − h_q(−m) along the outward normal m of edge `k` of `p`
/// (world frame) if that normal separates `p` from `q` (g ≥ 0), `None` otherwise; `dc` is
/// c_q − c_p.
#[inline]
fn edge_gap(p: &PolygonRef<'_>, k: usize, q: &PolygonRef<'_>, dc: [f64; 2]) -> Option<f64> {
    let u = p.unit.normals[k];
    let (c, s) = (p.cs[0], p.cs[1]);
    let m = [c * u[0] - s * u[1], s * u[0] + c * u[1]];
    let reach = p.r * p.unit.apothem() + support(q, [-m[0], -m[1]]);
    let along = dc[0] * m[0] + dc[1] * m[1];
    (reach <= along).then_some(along - reach)
}

/// `true` if the facing edge of `a` or of `b` ([`Facing::edge`]) separates them (module
/// docs); `fa`, `fb` are their facings towards each other ([`Facing::has_edge`] must hold).
pub fn facing_edges_separate(a: &PolygonRef<'_>, fa: &Facing, b: &PolygonRef<'_>, fb: &Facing) -> bool {
    facing_edges_gap(a, fa, b, fb).is_some()
}

/// [`facing_edges_separate`] returning the gap g ≥ 0 along the first separating normal found
/// (that of `a`'s facing edge is tried first): no point of A and no point of B come closer
/// than g along it, so the two stay apart while their points move by less than g in total.
#[inline]
pub fn facing_edges_gap(a: &PolygonRef<'_>, fa: &Facing, b: &PolygonRef<'_>, fb: &Facing) -> Option<f64> {
    let dab = [b.c[0] - a.c[0], b.c[1] - a.c[1]];
    edge_gap(a, fa.edge, b, dab).or_else(|| edge_gap(b, fb.edge, a, [-dab[0], -dab[1]]))
}

/// Support h(w) = r·max_j u_j·w of `p` along the world direction `w`, by a climb from vertex
/// `start`: u_j·w is unimodal in j on a regular polygon, so the climb ends at the maximum.
#[inline]
fn support_from(p: &PolygonRef<'_>, w: [f64; 2], start: usize) -> f64 {
    let (c, s) = (p.cs[0], p.cs[1]);
    let (lx, ly) = (w[0] * c + w[1] * s, w[1] * c - w[0] * s);
    let dirs = &p.unit.dirs;
    let n = dirs.len();
    let dot = |k: usize| dirs[k][0] * lx + dirs[k][1] * ly;
    let (mut k, mut best) = (start, dot(start));
    loop {
        let at = k;
        for j in [if at == 0 { n - 1 } else { at - 1 }, if at + 1 == n { 0 } else { at + 1 }] {
            let v = dot(j);
            if v > best {
                best = v;
                k = j;
            }
        }
        if k == at {
            return p.r * best;
        }
    }
}

/// The largest gap g ≥ 0 along the outward normal of an edge of `p`'s chain that separates `p`
/// from `q` (see [`edge_gap`]), or `None`; `dc` = c_q − c_p.
fn chain_gap(p: &PolygonRef<'_>, fp: &Facing, q: &PolygonRef<'_>, fq: &Facing, dc: [f64; 2]) -> Option<f64> {
    let Chain::Range { start, edges } = fp.chain else {
        return None;
    };
    let n = p.unit.normals.len();
    let (c, s) = (p.cs[0], p.cs[1]);
    let mut found: Option<f64> = None;
    for e in 0..edges {
        let k = (start + e) % n;
        let u = p.unit.normals[k];
        let m = [c * u[0] - s * u[1], s * u[0] + c * u[1]];
        let reach = p.r * p.unit.apothem() + support_from(q, [-m[0], -m[1]], fq.nearest);
        let along = dc[0] * m[0] + dc[1] * m[1];
        if reach <= along {
            found = Some(found.map_or(along - reach, |g| g.max(along - reach)));
        }
    }
    found
}

/// A gap for a pair that the clipping found apart, for its separation certificate: the
/// largest separating gap along the edge normals of the two chains (polygons with edge
/// ranges, i.e. more than [`super::overlap::SMALL_POLYGON`] sides; by the separating-axis
/// theorem one of the edges bounding the near sides separates them), 0 where none is found.
/// Called only on that rare path (4 % of the pairs of the N = 64 bench pile), so the edge
/// loop costs little, and the certificate then spares the clipping for many steps.
pub fn chains_gap(a: &PolygonRef<'_>, fa: &Facing, b: &PolygonRef<'_>, fb: &Facing) -> f64 {
    let dab = [b.c[0] - a.c[0], b.c[1] - a.c[1]];
    let ga = chain_gap(a, fa, b, fb, dab);
    let gb = chain_gap(b, fb, a, fa, [-dab[0], -dab[1]]);
    ga.unwrap_or(0.0).max(gb.unwrap_or(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::naive::{area_centroid, clip_polygons};
    use crate::geometry::overlap::select_chain;
    use crate::geometry::UnitPolygon;

    /// Over random near-contacts: whenever the test rejects, the naive full clipping finds no
    /// overlap; and it rejects most of the pairs that are apart.
    #[test]
    fn rejection_is_never_wrong_and_usually_found() {
        let mut s = 0x2545f4914f6cdd1du64;
        let mut rnd = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut apart, mut rejected) = (0, 0);
        for &(na, nb) in &[(3u32, 3u32), (4, 6), (6, 6), (5, 7), (8, 8), (3, 8)] {
            let (ua, ub) = (UnitPolygon::new(na), UnitPolygon::new(nb));
            for _ in 0..4000 {
                let (ra, rb) = (0.002 + 0.004 * rnd(), 0.002 + 0.004 * rnd());
                let phi = 2.0 * std::f64::consts::PI * rnd();
                let d = (ra + rb) * (0.75 + 0.25 * rnd());
                let a = PolygonRef::new(&ua, [0.01, -0.02], ra, 20.0 * rnd() - 10.0);
                let b = PolygonRef::new(&ub, [0.01 + d * phi.cos(), -0.02 + d * phi.sin()], rb, 20.0 * rnd() - 10.0);
                let (dx, dy) = (b.c[0] - a.c[0], b.c[1] - a.c[1]);
                let dd = (dx * dx + dy * dy).sqrt();
                let fa = select_chain(&a, [dx, dy], dd, b.r);
                let fb = select_chain(&b, [-dx, -dy], dd, a.r);
                assert!(fa.has_edge || dd <= b.r);
                if !(fa.has_edge && fb.has_edge) {
                    continue;
                }
                let va = ua.vertices(a.c, a.r, a.theta);
                let vb = ub.vertices(b.c, b.r, b.theta);
                let (area, _) = area_centroid(&clip_polygons(&va, &vb));
                let scale = ra.max(rb);
                let sep = facing_edges_separate(&a, &fa, &b, &fb);
                if sep {
                    assert!(area <= 1e-14 * scale * scale, "N={na},{nb}: rejected an overlap of {area}");
                }
                if area <= 0.0 {
                    apart += 1;
                    rejected += sep as usize;
                }
            }
        }
        assert!(apart > 1000, "{apart} pairs apart");
        assert!(rejected * 10 >= apart * 9, "only {rejected} of {apart} separated pairs rejected");
    }

    #[test]
    fn support_is_the_extent() {
        for n in [3u32, 6, 8] {
            let u = UnitPolygon::new(n);
            let p = PolygonRef::new(&u, [0.3, 0.1], 0.7, 1.3);
            for k in 0..200 {
                let phi = 0.0314 * k as f64;
                let w = [phi.cos(), phi.sin()];
                let exact = u
                    .vertices([0.0, 0.0], 0.7, 1.3)
                    .iter()
                    .map(|v| v[0] * w[0] + v[1] * w[1])
                    .fold(f64::MIN, f64::max);
                assert!((support(&p, w) - exact).abs() < 1e-14, "N={n} phi={phi}");
            }
        }
    }

    /// The edge normals are those of the actual polygon: every vertex lies at or inside the
    /// apothem along each of them, and both ends of edge k lie on it.
    #[test]
    fn normals_and_apothem_match_the_vertices() {
        for n in [3u32, 6, 7, 64] {
            let u = UnitPolygon::new(n);
            let v = u.vertices([0.0, 0.0], 1.0, 0.0);
            for k in 0..n as usize {
                let m = u.normals[k];
                let on = |p: [f64; 2]| p[0] * m[0] + p[1] * m[1];
                assert!((on(v[k]) - u.apothem()).abs() < 1e-15);
                assert!((on(v[(k + 1) % n as usize]) - u.apothem()).abs() < 1e-15);
                assert!(v.iter().all(|&p| on(p) <= u.apothem() + 1e-15));
            }
        }
    }
}
