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
//! points. The window is applied with dot products against cos β − m, the margin
//! m = [`super::angle::SELECT_MARGIN`] making it conservative against rounding; a separating-axis
//! test along the line of centres (the supports of both polygons) rejects most near misses
//! before any clipping, and the normals of the edges at the two facing vertices
//! ([`super::separation`]) reject nearly all the remaining pairs that are apart. When B is
//! used whole, a clip line of B that A's whole circumcircle lies inside (for hexagons in
//! contact, the edges turned away from A: about half of them) cannot cut A and is skipped on
//! one cross product.
//! For touching 64-gons of equal size the chain holds 2–4 edges instead of 64, so the cost is
//! O(chain_A · chain_B) instead of O(N_A · N_B).
//!
//! Two polygons of at most [`SMALL_POLYGON`] sides (always whole) take the same clipping on
//! fixed, stack-sized buffers (`small_overlap`), where the skip of B's lines is one dot
//! product with the edge normal and only the vertices of the lines kept are placed; its
//! result is that of the general path (`clip_overlap`) to the bit.

use super::angle::{coarse_atan2, SELECT_MARGIN};
use super::clip::{
    clip_by_line, clip_small, summarize, ClipPoly, Overlap, SmallPoly, ARTIFICIAL, OWNER_A, OWNER_B, SMALL_ROOM,
};
use super::separation::{chains_gap, facing_edges_gap};
use super::shape::UnitPolygon;
use super::topology::{chain_margin, edge_label, topology_margin, Topology};
use std::f64::consts::PI;

/// A placed regular polygon: centre c \[m\], circum-radius r \[m\], orientation (θ, cos θ, sin θ).
#[derive(Clone, Copy, Debug)]
pub struct PolygonRef<'a> {
    pub c: [f64; 2],
    pub r: f64,
    /// Orientation θ \[rad\] (any range) and its cosine and sine.
    pub theta: f64,
    pub cs: [f64; 2],
    pub unit: &'a UnitPolygon,
}

impl<'a> PolygonRef<'a> {
    /// A polygon at `c` with radius `r` and orientation `theta`.
    pub fn new(unit: &'a UnitPolygon, c: [f64; 2], r: f64, theta: f64) -> PolygonRef<'a> {
        let (s, co) = theta.sin_cos();
        PolygonRef {
            c,
            r,
            theta,
            cs: [co, s],
            unit,
        }
    }
}

/// Reusable buffers for [`polygon_overlap`] (one per thread; no allocation once warm).
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    clip: ClipPoly,
    work: [ClipPoly; 2],
    /// The clipped polygon and the work polygon of [`small_overlap`].
    small: [SmallPoly; 2],
}

impl Scratch {
    /// A polygon buffer for [`super::topology::overlap_from_topology`].
    #[inline]
    pub fn polygon(&mut self) -> &mut SmallPoly {
        &mut self.small[0]
    }
}

/// The edges of a polygon that can touch its neighbour: `edges` edges starting at vertex `start`,
/// or all of them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Chain {
    Full,
    Range { start: usize, edges: usize },
}

/// The chain of a polygon facing its neighbour, and its support h(d̂) = max_k r·u_k·d̂ along the
/// direction d̂ to the neighbour (the polygon's extent towards it; r where not computed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Facing {
    pub chain: Chain,
    pub support: f64,
    /// Index of the vertex nearest the direction d̂ (0 where not computed).
    pub nearest: usize,
    /// The edge at `nearest` facing d̂ most (edge k runs from vertex k to k+1): of the two
    /// edges at `nearest`, the one whose other end has the larger u·d̂ (0 where not computed).
    pub edge: usize,
    /// Whether `edge` was computed, i.e. whether [`super::separation`] is used: only for
    /// polygons of at most [`SMALL_POLYGON`] sides, where it pays (for many-sided polygons the
    /// centre-line test already rejects most near misses; on the N = 64 bench pile the edge
    /// test saved no more than it cost, even when skipped for the previous step's contacts).
    pub has_edge: bool,
}

/// Polygons with at most this many sides are clipped whole (their chains would save little),
/// with the clip edges ordered from the one facing the other polygon.
pub const SMALL_POLYGON: usize = 8;

/// Select the chain of polygon `p` facing a circle of radius `r_other` whose centre is at offset
/// `dir` (length `d`) from p's centre (module docs). The window ψ ± β is applied without
/// angles: a vertex direction u_k is taken when u_k·d̂ ≥ cos β − margin (a window of at least
/// β + margin), with cos β from the
/// circle geometry; polygons of at most [`SMALL_POLYGON`] sides are used whole (brute-force
/// support); for larger N the vertex nearest d̂ is found by a climb from the guess of
/// [`coarse_atan2`].
pub fn select_chain(p: &PolygonRef<'_>, dir: [f64; 2], d: f64, r_other: f64) -> Facing {
    select_chain_hinted(p, dir, d, r_other, None)
}

/// [`select_chain`] starting its search for the vertex nearest d̂ at `hint` (e.g. that
/// vertex at the previous step, see [`NearestHints`]) instead of at a guess from the angle (N >
/// [`SMALL_POLYGON`]) or a scan of all N vertices (N ≤ [`SMALL_POLYGON`]). u_k·d̂ is unimodal
/// in k on a regular polygon, so the climb ends at the same vertex from any start (only an
/// exact tie of two vertices, a set of measure zero, could end it at the other one); with a
/// hint from the last step it takes one or two comparisons. A hint ≥ N is ignored.
pub fn select_chain_hinted(p: &PolygonRef<'_>, dir: [f64; 2], d: f64, r_other: f64, hint: Option<usize>) -> Facing {
    let dirs = &p.unit.dirs;
    let n = dirs.len();
    let full = Facing {
        chain: Chain::Full,
        support: p.r,
        nearest: 0,
        edge: 0,
        has_edge: false,
    };
    if d <= r_other {
        return full;
    }
    let rs = p.r;
    let inv_d = 1.0 / d;
    let (ux, uy) = (dir[0] * inv_d, dir[1] * inv_d);
    // d̂ in the polygon's own frame
    let (c, s) = (p.cs[0], p.cs[1]);
    let (lx, ly) = (ux * c + uy * s, uy * c - ux * s);
    let dot = |k: usize| dirs[k][0] * lx + dirs[k][1] * ly;
    let next = |k: usize| if k + 1 == n { 0 } else { k + 1 };
    let prev = |k: usize| if k == 0 { n - 1 } else { k - 1 };
    let facing_edge = |k0: usize| {
        let km = prev(k0);
        // a select, not a branch: which of the two edges faces d̂ is unpredictable
        if dot(next(k0)) >= dot(km) {
            k0
        } else {
            km
        }
    };
    // climb from k0 to the maximum of u_k·d̂ (unimodal in k on a regular polygon)
    let climb = |mut k0: usize| {
        let mut best = dot(k0);
        loop {
            let start = k0;
            for k in [prev(start), next(start)] {
                let v = dot(k);
                if v > best {
                    best = v;
                    k0 = k;
                }
            }
            if k0 == start {
                break;
            }
        }
        (k0, best)
    };
    let hint = hint.filter(|&h| h < n);
    if n <= SMALL_POLYGON {
        let (k0, best) = match hint {
            Some(h) => climb(h),
            None => {
                let mut k0 = 0;
                let mut best = dot(0);
                for k in 1..n {
                    let v = dot(k);
                    if v > best {
                        best = v;
                        k0 = k;
                    }
                }
                (k0, best)
            }
        };
        return Facing {
            chain: Chain::Full,
            support: rs * best,
            nearest: k0,
            edge: facing_edge(k0),
            has_edge: true,
        };
    }
    let c2 = d * d - r_other * r_other;
    let cb = if c2 <= rs * rs {
        c2.sqrt() * inv_d
    } else {
        ((rs * rs + c2) * inv_d / (2.0 * rs)).clamp(-1.0, 1.0)
    };
    // threshold for u_k·d̂: since |d arccos x/dx| ≥ 1, arccos(cos β − m) ≥ β + m
    let cos_w = cb - SELECT_MARGIN;
    if cos_w <= 0.0 {
        return full;
    }
    // without a hint, guess the vertex nearest d̂ from its angle (off by one vertex only near
    // the middle of an edge, for N < ~800); the climb ends at the true maximum whatever the guess
    let (k0, best) = climb(hint.unwrap_or_else(|| {
        let x = coarse_atan2(ly, lx) * (n as f64 / (2.0 * PI)) + (n as f64 + 0.5);
        let k0 = x as usize; // in [n/2, 3n/2]
        if k0 >= n {
            k0 - n
        } else {
            k0
        }
    }));
    let support = rs * best;
    let (lo, edges) = if best < cos_w {
        // the window lies within one of the two edges at k0
        (prev(k0), 2)
    } else {
        let (mut lo, mut hi, mut count) = (k0, k0, 1);
        while count < n && dot(prev(lo)) >= cos_w {
            lo = prev(lo);
            count += 1;
        }
        while count < n && dot(next(hi)) >= cos_w {
            hi = next(hi);
            count += 1;
        }
        (prev(lo), count + 1)
    };
    if 2 * edges > n {
        return Facing {
            chain: Chain::Full,
            support,
            nearest: k0,
            edge: 0,
            has_edge: false,
        };
    }
    Facing {
        chain: Chain::Range { start: lo, edges },
        support,
        nearest: k0,
        edge: 0,
        has_edge: false,
    }
}

/// Relative margin on r_A² in the skip of a clip line that A's circumcircle lies inside: the
/// skipped clip must be a no-op also in rounded arithmetic. Rounding moves the clip sides of
/// A's vertices by a few 1e-16 of |e|·r_A, the incrementally rotated frame (cos θ, sin θ) may
/// drift from unit length by ~1e-16 per step between neighbour-list rebuilds; 1e-6 covers
/// both with room and still skips every line that is not near A.
const CLIP_SKIP_MARGIN: f64 = 1e-6;

/// Write the fan (or the whole polygon) of `p` into `out`, in coordinates relative to `origin`,
/// labelling real edges with `owner`.
fn build_fan(p: &PolygonRef<'_>, f: &Facing, origin: [f64; 2], owner: u8, out: &mut ClipPoly) {
    let chain = f.chain;
    let n = p.unit.dirs.len();
    let (ox, oy) = (p.c[0] - origin[0], p.c[1] - origin[1]);
    let (rc, rs) = (p.r * p.cs[0], p.r * p.cs[1]);
    let dirs = &p.unit.dirs[..];
    let vertex = |u: &[f64; 2]| (ox + rc * u[0] - rs * u[1], oy + rs * u[0] + rc * u[1]);
    match chain {
        Chain::Full => {
            // start one vertex before the one facing the neighbour, so that the facing edges
            // come first when this polygon supplies the clip lines
            out.ensure(n);
            let start = if f.nearest == 0 { n - 1 } else { f.nearest - 1 };
            let (xs, ys, os) = (&mut out.x[..n], &mut out.y[..n], &mut out.o[..n]);
            // vertices start..n, then 0..start: one loop of fixed length N with a wrapped
            // index (two loops split at `start` would end at an unpredictable count)
            let mut k = start;
            for ((x, y), o) in xs.iter_mut().zip(ys.iter_mut()).zip(os.iter_mut()) {
                (*x, *y) = vertex(&dirs[k]);
                *o = edge_label(owner, k, n);
                k += 1;
                if k == n {
                    k = 0;
                }
            }
            out.len = n;
        }
        Chain::Range { start, edges } => {
            // vertices start..=start+edges (cyclically), then the centre; the last chain
            // vertex and the centre start the two artificial radii
            let len = edges + 2;
            out.ensure(len);
            let (xs, ys, os) = (&mut out.x[..len], &mut out.y[..len], &mut out.o[..len]);
            let mut k = start;
            for e in 0..=edges {
                (xs[e], ys[e]) = vertex(&dirs[k]);
                os[e] = edge_label(owner, k, n);
                k += 1;
                if k == n {
                    k = 0;
                }
            }
            os[edges] = ARTIFICIAL;
            (xs[edges + 1], ys[edges + 1], os[edges + 1]) = (ox, oy, ARTIFICIAL);
            out.len = len;
        }
    }
}

/// Exact overlap A ∩ B of two regular polygons: area, centroid (world coordinates) and tangent
/// (n = (t_y, −t_x) from A into B). `None` if they do not overlap.
pub fn polygon_overlap(a: &PolygonRef<'_>, b: &PolygonRef<'_>, s: &mut Scratch) -> Option<Overlap> {
    polygon_overlap_hinted(a, b, s, false)
}

/// [`polygon_overlap`] for a pair expected to overlap (`likely_overlap`, e.g. in contact at the
/// previous step): the facing-edge separation test ([`super::separation`]), which only pays
/// for pairs that turn out to be apart, is skipped. The result is the same either way (the
/// test only rejects pairs that the clipping finds apart), only the cost differs.
pub fn polygon_overlap_hinted(
    a: &PolygonRef<'_>,
    b: &PolygonRef<'_>,
    s: &mut Scratch,
    likely_overlap: bool,
) -> Option<Overlap> {
    polygon_overlap_or_gap(a, b, s, likely_overlap).ok()
}

/// [`polygon_overlap_hinted`] that, for a pair found apart, returns a gap g ≥ 0 instead of
/// nothing: a lower bound on the separation of A and B along some axis (the line of centres,
/// for the circumcircles or the supports, or a facing-edge normal), i.e. the pair stays apart
/// while the points of A and B move by less than g in total. For a pair found apart only by
/// the clipping, the gap comes from the edges of the two chains ([`chains_gap`]; 0 if none
/// separates, e.g. for whole polygons).
#[inline]
pub fn polygon_overlap_or_gap(
    a: &PolygonRef<'_>,
    b: &PolygonRef<'_>,
    s: &mut Scratch,
    likely_overlap: bool,
) -> Result<Overlap, f64> {
    polygon_overlap_or_gap_hinted(a, b, s, likely_overlap, &mut NearestHints::default())
}

/// The vertices of A and B nearest each other's centre found by the last evaluation of a pair
/// ([`Facing::nearest`]), kept with the pair as the starting points of the next step's search
/// ([`select_chain_hinted`]): the grains turn by far less than a vertex pitch per step, so the
/// search then ends after one or two comparisons. Each entry is the vertex index + 1, 0 for
/// none (a new pair, or a polygon of more than `u16::MAX − 1` vertices). They only speed up
/// the search: the overlap is the same with or without them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NearestHints(pub [u16; 2]);

impl NearestHints {
    fn get(self, k: usize) -> Option<usize> {
        (self.0[k] as usize).checked_sub(1)
    }

    fn set(&mut self, k: usize, nearest: usize) {
        self.0[k] = u16::try_from(nearest + 1).unwrap_or(0);
    }
}

/// [`polygon_overlap_or_gap`] whose chain selection starts at `hints` and leaves there the
/// vertices it found (see [`NearestHints`]); same result.
#[inline]
pub fn polygon_overlap_or_gap_hinted(
    a: &PolygonRef<'_>,
    b: &PolygonRef<'_>,
    s: &mut Scratch,
    likely_overlap: bool,
    hints: &mut NearestHints,
) -> Result<Overlap, f64> {
    overlap_or_gap(a, b, s, likely_overlap, hints, false).map(|(o, _)| o)
}

/// [`polygon_overlap_or_gap_hinted`] that also returns the overlap's edge cycle
/// ([`Topology`]) and its margin δ ([`super::topology`]) where the clipping found one a
/// topology can hold (both polygons of at most
/// [`super::topology::MAX_HELD_SIDES`] sides); same overlap.
#[inline]
pub fn polygon_overlap_or_gap_topology(
    a: &PolygonRef<'_>,
    b: &PolygonRef<'_>,
    s: &mut Scratch,
    likely_overlap: bool,
    hints: &mut NearestHints,
) -> Result<(Overlap, Option<(Topology, f64)>), f64> {
    overlap_or_gap(a, b, s, likely_overlap, hints, true)
}

#[inline(always)]
fn overlap_or_gap(
    a: &PolygonRef<'_>,
    b: &PolygonRef<'_>,
    s: &mut Scratch,
    likely_overlap: bool,
    hints: &mut NearestHints,
    topology: bool,
) -> Result<(Overlap, Option<(Topology, f64)>), f64> {
    let dx = b.c[0] - a.c[0];
    let dy = b.c[1] - a.c[1];
    let d2 = dx * dx + dy * dy;
    let rsum = a.r + b.r;
    if d2 >= rsum * rsum {
        return Err(d2.sqrt() - rsum);
    }
    let d = d2.sqrt();
    let fa = select_chain_hinted(a, [dx, dy], d, b.r, hints.get(0));
    let fb = select_chain_hinted(b, [-dx, -dy], d, a.r, hints.get(1));
    // `nearest` is 0 where the chain did not compute it (a polygon used whole because the
    // other's circle holds its centre, or its window is wider than a half-plane): the next
    // search then starts at vertex 0, which only makes it longer
    hints.set(0, fa.nearest);
    hints.set(1, fb.nearest);
    // separating axis along the line of centres
    let reach = fa.support + fb.support;
    if reach <= d {
        return Err(d - reach);
    }
    // separating axes along the facing edges (no false rejections, see `separation`)
    if !likely_overlap && fa.has_edge && fb.has_edge {
        if let Some(gap) = facing_edges_gap(a, &fa, b, &fb) {
            return Err(gap);
        }
    }
    if a.unit.dirs.len() <= SMALL_POLYGON && b.unit.dirs.len() <= SMALL_POLYGON {
        if let Some(r) = small_overlap(a, &fa, b, &fb, &mut s.small, topology) {
            return r.map(|(o, t)| (o, t.map(|t| (t, topology_margin(a, b)))));
        }
    }
    clip_overlap(a, &fa, b, &fb, s, topology).map(|(o, t)| (o, t.map(|t| (t, chain_margin(a, &fa, b, &fb)))))
}

/// Vertices of the whole polygon `p` relative to `origin`, labelled `owner`, in the order of
/// [`build_fan`] (from the vertex before `nearest`), into fixed buffers.
#[inline]
fn place_small(p: &PolygonRef<'_>, nearest: usize, origin: [f64; 2], owner: u8, out: &mut SmallPoly) {
    let dirs = &p.unit.dirs[..];
    let n = dirs.len();
    let (ox, oy) = (p.c[0] - origin[0], p.c[1] - origin[1]);
    let (rc, rs) = (p.r * p.cs[0], p.r * p.cs[1]);
    let mut k = if nearest == 0 { n - 1 } else { nearest - 1 };
    for e in 0..n.min(SMALL_ROOM) {
        let u = dirs[k];
        out.v[e] = [ox + rc * u[0] - rs * u[1], oy + rs * u[0] + rc * u[1]];
        // the outgoing edge of vertex k is edge k: its index rides in the label
        out.o[e] = edge_label(owner, k, n);
        k += 1;
        if k == n {
            k = 0;
        }
    }
    out.len = n;
}

/// The overlap of two whole polygons of at most [`SMALL_POLYGON`] sides: the clipping of
/// [`clip_overlap`] (A clipped by the lines of B from the one facing A on, the lines that A's
/// disc lies inside skipped) on the fixed buffers of [`SmallPoly`] with the two-pass
/// [`clip_small`], so the same operations in the same order and the same result to the bit,
/// at less bookkeeping per vertex. The skip is decided before B's vertices are placed: edge k
/// of B lies on the line (x − c_B)·m_k = r_B·cos(π/N_B) (outward unit normal m_k), so A's disc
/// lies inside it when (c_A − c_B)·m_k + r_A < r_B·cos(π/N_B), one dot product in B's frame;
/// only the vertices of the lines kept are placed (for hexagons in contact about half).
/// `None` (then the caller uses [`clip_overlap`]) if a rounding-degenerate clip ever grew the
/// polygon past [`SMALL_ROOM`]/2 vertices, which the buffers could not clip (in exact
/// arithmetic it has at most N_A + N_B ≤ 16).
#[inline]
fn small_overlap(
    a: &PolygonRef<'_>,
    fa: &Facing,
    b: &PolygonRef<'_>,
    fb: &Facing,
    small: &mut [SmallPoly; 2],
    topology: bool,
) -> Option<Result<(Overlap, Option<Topology>), f64>> {
    let [pa, pw] = small;
    place_small(a, fa.nearest, a.c, OWNER_A, pa);
    let (mut cur, mut nxt) = (pa, pw);
    // c_A − c_B in B's frame, and the largest distance along m_k that keeps A's disc inside
    let (c, s) = (b.cs[0], b.cs[1]);
    let (gx, gy) = (a.c[0] - b.c[0], a.c[1] - b.c[1]);
    let (lx, ly) = (gx * c + gy * s, gy * c - gx * s);
    let inside = b.r * b.unit.apothem() - a.r * (1.0 + CLIP_SKIP_MARGIN);
    let (dirs, normals) = (&b.unit.dirs[..], &b.unit.normals[..]);
    let m = dirs.len();
    let (ox, oy) = (b.c[0] - a.c[0], b.c[1] - a.c[1]);
    let (rc, rs) = (b.r * c, b.r * s);
    let vertex = |k: usize| {
        let u = dirs[k];
        [ox + rc * u[0] - rs * u[1], oy + rs * u[0] + rc * u[1]]
    };
    let mut k = if fb.nearest == 0 { m - 1 } else { fb.nearest - 1 };
    // the far end of the last line kept, and its vertex index (m: none)
    let (mut last, mut last_k) = ([0.0; 2], m);
    for _ in 0..m {
        let k1 = if k + 1 == m { 0 } else { k + 1 };
        let u = normals[k];
        if lx * u[0] + ly * u[1] < inside {
            k = k1;
            continue; // the whole disc of A lies inside this clip line: a no-op clip
        }
        let p0 = if last_k == k { last } else { vertex(k) };
        let p1 = vertex(k1);
        (last, last_k) = (p1, k1);
        let k_line = k;
        k = k1;
        if cur.len > SMALL_ROOM / 2 {
            return None;
        }
        if clip_small(cur, p0, p1, edge_label(OWNER_B, k_line, m), nxt) {
            std::mem::swap(&mut cur, &mut nxt);
            if cur.len < 3 {
                return Some(Err(chains_gap(a, fa, b, fb)));
            }
        }
    }
    Some(match cur.summarize() {
        Some(mut o) => {
            o.centroid = [o.centroid[0] + a.c[0], o.centroid[1] + a.c[1]];
            let topo = if topology { Topology::of_clipped(cur, a.unit.dirs.len(), m) } else { None };
            Ok((o, topo))
        }
        None => Err(chains_gap(a, fa, b, fb)),
    })
}

/// The overlap of A and B, facing each other as `fa`, `fb`, by clipping the fan (or whole
/// polygon) of A with the lines of the fan (or whole polygon) of B on growable buffers: the
/// general path, for polygons of any number of sides.
#[inline]
fn clip_overlap(
    a: &PolygonRef<'_>,
    fa: &Facing,
    b: &PolygonRef<'_>,
    fb: &Facing,
    s: &mut Scratch,
    topology: bool,
) -> Result<(Overlap, Option<Topology>), f64> {
    let (fa, fb) = (*fa, *fb);
    let [w0, w1] = &mut s.work;
    build_fan(a, &fa, a.c, OWNER_A, w0);
    build_fan(b, &fb, a.c, OWNER_B, &mut s.clip);
    let m = s.clip.len;
    let (cx, cy, co) = (&s.clip.x[..m], &s.clip.y[..m], &s.clip.o[..m]);
    let (mut cur, mut nxt) = (w0, w1);
    // the clipped polygon always lies in A, i.e. within r_A of A's centre (the origin here);
    // only whole polygons B have edges turned away from A (a fan's few edges face A), and
    // only whole polygons A have an unpredictable inside/outside pattern (`clip_by_line`)
    let (whole_a, whole_b) = (fa.chain == Chain::Full, fb.chain == Chain::Full);
    let reach2 = a.r * a.r * (1.0 + CLIP_SKIP_MARGIN);
    for k in 0..m {
        let k1 = if k + 1 == m { 0 } else { k + 1 };
        let pa = [cx[k], cy[k]];
        let pb = [cx[k1], cy[k1]];
        let (ex, ey) = (pb[0] - pa[0], pb[1] - pa[1]);
        let centre_side = ey * pa[0] - ex * pa[1];
        if whole_b && centre_side > 0.0 && centre_side * centre_side > (ex * ex + ey * ey) * reach2 {
            continue; // the whole disc of A lies inside this clip line: a no-op clip
        }
        if clip_by_line(cur, pa, pb, co[k], nxt, whole_a) {
            std::mem::swap(&mut cur, &mut nxt);
            if cur.len < 3 {
                return Err(chains_gap(a, &fa, b, &fb));
            }
        }
    }
    let Some(mut o) = summarize(cur) else {
        return Err(chains_gap(a, &fa, b, &fb));
    };
    o.centroid = [o.centroid[0] + a.c[0], o.centroid[1] + a.c[1]];
    let topo = if topology {
        Topology::of_labels(cur.len, |k| cur.o[k], a.unit.dirs.len(), b.unit.dirs.len())
    } else {
        None
    };
    Ok((o, topo))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// [`polygon_overlap_or_gap`] (without the facing-edge pre-test) as it was before the
    /// small-polygon path: every pair clipped by [`clip_overlap`] on growable buffers.
    fn overlap_by_clip_overlap(a: &PolygonRef<'_>, b: &PolygonRef<'_>, s: &mut Scratch) -> Result<Overlap, f64> {
        let (dx, dy) = (b.c[0] - a.c[0], b.c[1] - a.c[1]);
        let d2 = dx * dx + dy * dy;
        let rsum = a.r + b.r;
        if d2 >= rsum * rsum {
            return Err(d2.sqrt() - rsum);
        }
        let d = d2.sqrt();
        let fa = select_chain(a, [dx, dy], d, b.r);
        let fb = select_chain(b, [-dx, -dy], d, a.r);
        let reach = fa.support + fb.support;
        if reach <= d {
            return Err(d - reach);
        }
        clip_overlap(a, &fa, b, &fb, s, false).map(|(o, _)| o)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4000))]

        /// The small-polygon path ([`small_overlap`]) gives the result of the general clipping
        /// to the bit (the same operations in the same order; only lines that cannot cut A are
        /// skipped, by a test with a margin of 1e-6·r_A that rounding cannot cross), here
        /// asserted exactly: area, centroid, tangent, points and width, or the same gap. Hexagon
        /// pairs of any size ratio and depth, and any N from 3 to 8 with some many-sided
        /// partners (which keep the general path).
        #[test]
        fn small_path_equals_general_clipping(
            na in prop_oneof![Just(6u32), 3u32..=8, Just(64u32)],
            nb in prop_oneof![Just(6u32), 3u32..=8, Just(13u32)],
            ra in 0.002f64..0.006,
            rb in 0.002f64..0.006,
            depth in 0.0f64..1.05,
            phi in 0.0f64..(2.0 * PI),
            ta in -10.0f64..10.0,
            tb in -10.0f64..10.0,
        ) {
            let (ua, ub) = (UnitPolygon::new(na), UnitPolygon::new(nb));
            let d = (ra + rb) * depth;
            let a = PolygonRef::new(&ua, [0.01, -0.02], ra, ta);
            let b = PolygonRef::new(&ub, [0.01 + d * phi.cos(), -0.02 + d * phi.sin()], rb, tb);
            let (mut s1, mut s2) = (Scratch::default(), Scratch::default());
            let new = polygon_overlap_or_gap(&a, &b, &mut s1, true);
            let old = overlap_by_clip_overlap(&a, &b, &mut s2);
            match (new, old) {
                (Ok(x), Ok(y)) => prop_assert_eq!(x, y),
                (Err(x), Err(y)) => prop_assert_eq!(x.to_bits(), y.to_bits()),
                (x, y) => prop_assert!(false, "new {x:?} old {y:?}"),
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        /// The chain selection and the overlap are the same from any starting vertex
        /// ([`NearestHints`], here an arbitrary one, not the last step's), and the hints left
        /// behind are the vertices found: area, centroid, tangent, points and width, or the
        /// gap, to the bit.
        #[test]
        fn hints_change_nothing_but_the_search(
            na in prop_oneof![Just(6u32), 3u32..=8, Just(13u32), Just(64u32)],
            nb in prop_oneof![Just(6u32), 3u32..=8, Just(64u32), Just(129u32)],
            ra in 0.002f64..0.006,
            rb in 0.002f64..0.006,
            depth in 0.3f64..1.05,
            phi in 0.0f64..(2.0 * PI),
            ta in -10.0f64..10.0,
            tb in -10.0f64..10.0,
            ha in 0u16..200,
            hb in 0u16..200,
        ) {
            let (ua, ub) = (UnitPolygon::new(na), UnitPolygon::new(nb));
            let d = (ra + rb) * depth;
            let a = PolygonRef::new(&ua, [0.01, -0.02], ra, ta);
            let b = PolygonRef::new(&ub, [0.01 + d * phi.cos(), -0.02 + d * phi.sin()], rb, tb);
            let (dx, dy) = (b.c[0] - a.c[0], b.c[1] - a.c[1]);
            let (fa, fb) = (select_chain(&a, [dx, dy], d, b.r), select_chain(&b, [-dx, -dy], d, a.r));
            let hinted = select_chain_hinted(&a, [dx, dy], d, b.r, Some(ha as usize));
            prop_assert_eq!(hinted, fa);
            let (mut s1, mut s2) = (Scratch::default(), Scratch::default());
            let mut hints = NearestHints([ha, hb]);
            let new = polygon_overlap_or_gap_hinted(&a, &b, &mut s1, false, &mut hints);
            let old = polygon_overlap_or_gap(&a, &b, &mut s2, false);
            match (new, old) {
                (Ok(x), Ok(y)) => prop_assert_eq!(x, y),
                (Err(x), Err(y)) => prop_assert_eq!(x.to_bits(), y.to_bits()),
                (x, y) => prop_assert!(false, "hinted {x:?} plain {y:?}"),
            }
            if d < a.r + b.r {
                prop_assert_eq!(hints, NearestHints([fa.nearest as u16 + 1, fb.nearest as u16 + 1]));
            }
        }
    }

    #[test]
    fn chain_of_touching_64gons_is_short() {
        let u = UnitPolygon::new(64);
        let r = 0.0025;
        let a = PolygonRef::new(&u, [0.0, 0.0], r, 0.3);
        let d = 2.0 * r * (PI / 64.0).cos() - 1e-6;
        match select_chain(&a, [d, 0.0], d, r).chain {
            Chain::Range { edges, .. } => assert!(edges <= 5, "{edges} edges"),
            Chain::Full => panic!("full polygon for a light contact"),
        }
        // deep overlap of a small grain: centre inside the other's circumcircle
        assert_eq!(select_chain(&a, [0.001, 0.0], 0.001, r).chain, Chain::Full);
    }

    #[test]
    fn support_is_the_polygon_extent() {
        for n in [5u32, 6, 13, 64] {
            let u = UnitPolygon::new(n);
            let a = PolygonRef::new(&u, [0.0, 0.0], 1.0, 0.4);
            for k in 0..50 {
                let phi = 0.13 * k as f64;
                let f = select_chain(&a, [1.8 * phi.cos(), 1.8 * phi.sin()], 1.8, 1.0);
                let exact = u
                    .vertices([0.0, 0.0], 1.0, 0.4)
                    .iter()
                    .map(|v| v[0] * phi.cos() + v[1] * phi.sin())
                    .fold(f64::MIN, f64::max);
                assert!((f.support - exact).abs() < 1e-12, "N={n} phi={phi}");
            }
        }
    }

    /// The nearest vertex is the brute-force maximum of u_k·d̂ also where the angle guess is
    /// off by several vertices (N = 3000: pitch 2.1e-3 rad, guess error up to 1.5e-3 rad).
    #[test]
    fn nearest_vertex_is_exact_for_many_sides() {
        for n in [9u32, 64, 257, 3000] {
            let u = UnitPolygon::new(n);
            let a = PolygonRef::new(&u, [0.0, 0.0], 1.0, 0.77);
            for k in 0..997 {
                let phi = 0.0063 * k as f64;
                let f = select_chain(&a, [1.99 * phi.cos(), 1.99 * phi.sin()], 1.99, 1.0);
                let local = phi - 0.77;
                let dots: Vec<f64> = u
                    .dirs
                    .iter()
                    .map(|d| d[0] * local.cos() + d[1] * local.sin())
                    .collect();
                let best = dots.iter().cloned().fold(f64::MIN, f64::max);
                assert!(dots[f.nearest] >= best - 1e-15, "N={n} phi={phi}");
            }
        }
    }

    #[test]
    fn chain_window_contains_direction() {
        let u = UnitPolygon::new(13);
        let a = PolygonRef::new(&u, [0.0, 0.0], 1.0, -2.0);
        for k in 0..100 {
            let phi = k as f64 * 0.0731;
            let dir = [1.9 * phi.cos(), 1.9 * phi.sin()];
            if let Chain::Range { start, edges } = select_chain(&a, dir, 1.9, 1.0).chain {
                let pitch = u.pitch();
                let rel = (phi - (-2.0) - start as f64 * pitch).rem_euclid(2.0 * PI);
                assert!(
                    rel < edges as f64 * pitch,
                    "phi={phi} start={start} edges={edges}"
                );
            }
        }
    }
}
