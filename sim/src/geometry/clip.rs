//! Labelled Sutherland–Hodgman clipping and the summary of an overlap polygon.
//!
//! Every vertex of a [`ClipPoly`] carries the *owner* of its outgoing edge: polygon A
//! ([`OWNER_A`]), polygon B ([`OWNER_B`]) or an artificial edge ([`ARTIFICIAL`], the two radii of
//! a fan, see [`super::overlap`]). Clipping keeps the labels consistent, so in the final polygon
//! A ∩ B a vertex whose incoming and outgoing edges belong to different polygons is exactly a
//! boundary intersection point of A and B.
//!
//! [`summarize`] returns the overlap area A, its centroid P (the force point) and the contact
//! tangent t. The boundary of A ∩ B alternates, at the intersection points q₀, q₁, …, between
//! pieces of ∂A (inside B) and pieces of ∂B (inside A). Each piece k with chord c_k = q_end − q_start
//! and cap area a_k (the piece closed by its chord) contributes ±a_k·ĉ_k (+ for pieces of A, − for
//! pieces of B, whose chords run the other way), and t = Σ ±a_k ĉ_k / |Σ ±a_k ĉ_k|. With the usual
//! two points this is t = (q₁ − q₀)/|q₁ − q₀|; with four or more it is the area-weighted mean chord
//! direction (Matuttis & Chen 2014, ch. 7: the contact line of several intersection pairs).
//! Since ∂A is traversed counter-clockwise, n = (t_y, −t_x) points out of A into B, and
//! t = (−n_y, n_x) as in the `/contacts` convention. Swapping A and B flips t and n.

use super::topology::OWNER_MASK;

/// Outgoing edge belongs to polygon A.
pub const OWNER_A: u8 = 0;
/// Outgoing edge belongs to polygon B.
pub const OWNER_B: u8 = 1;
/// Outgoing edge is artificial (a fan radius), never part of ∂A or ∂B.
pub const ARTIFICIAL: u8 = 2;

/// A convex polygon (counter-clockwise) with per-vertex outgoing-edge owners. Buffers are reused
/// across calls; only `len` entries are valid.
#[derive(Clone, Debug, Default)]
pub struct ClipPoly {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub o: Vec<u8>,
    pub len: usize,
    side: Vec<f64>,
}

impl ClipPoly {
    /// Empty polygon with room for `cap` vertices.
    pub fn with_capacity(cap: usize) -> ClipPoly {
        let mut p = ClipPoly::default();
        p.ensure(cap);
        p
    }

    /// Make room for at least `cap` vertices (never shrinks; no allocation once warm).
    #[inline]
    pub fn ensure(&mut self, cap: usize) {
        if self.x.len() < cap {
            self.x.resize(cap, 0.0);
            self.y.resize(cap, 0.0);
            self.o.resize(cap, 0);
            self.side.resize(cap, 0.0);
        }
    }

    #[inline]
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Append a vertex (capacity must have been ensured).
    #[inline]
    pub fn push(&mut self, x: f64, y: f64, o: u8) {
        let k = self.len;
        self.x[k] = x;
        self.y[k] = y;
        self.o[k] = o;
        self.len = k + 1;
    }
}

/// Clip `src` by the closed half-plane left of the directed line a→b (the inside of a
/// counter-clockwise clip polygon), writing into `dst`; `owner` labels the new edges that run
/// along the clip line. Returns false (and leaves `dst` untouched) when no vertex of `src` lies
/// outside, i.e. when the clip is a no-op. With `branch_free` the output loop does not branch
/// on the inside/outside pattern (it pays where that pattern is unpredictable, clipping whole
/// polygons; the short fans of many-sided polygons clip faster with the plain loop). Both
/// loops compute the same points with the same operations.
#[inline]
pub fn clip_by_line(
    src: &mut ClipPoly,
    a: [f64; 2],
    b: [f64; 2],
    owner: u8,
    dst: &mut ClipPoly,
    branch_free: bool,
) -> bool {
    let n = src.len;
    let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
    let (sx, sy, so) = (&src.x[..n], &src.y[..n], &src.o[..n]);
    let side = &mut src.side[..n];
    let mut any_out = false;
    for ((s, &x), &y) in side.iter_mut().zip(sx).zip(sy) {
        let v = ex * (y - a[1]) - ey * (x - a[0]);
        *s = v;
        any_out |= v < 0.0;
    }
    if !any_out {
        return false;
    }
    if !branch_free {
        dst.ensure(n + 2);
        let (dx, dy, dq) = (&mut dst.x[..n + 2], &mut dst.y[..n + 2], &mut dst.o[..n + 2]);
        let side = &src.side[..n];
        let mut w = 0;
        for k in 0..n {
            let k1 = if k + 1 == n { 0 } else { k + 1 };
            let (sp, sq) = (side[k], side[k1]);
            let (px, py, lab) = (sx[k], sy[k], so[k]);
            if sp >= 0.0 {
                dx[w] = px;
                dy[w] = py;
                dq[w] = lab;
                w += 1;
                if sq < 0.0 {
                    let f = sp / (sp - sq);
                    dx[w] = px + f * (sx[k1] - px);
                    dy[w] = py + f * (sy[k1] - py);
                    dq[w] = owner;
                    w += 1;
                }
            } else if sq >= 0.0 {
                let f = sp / (sp - sq);
                dx[w] = px + f * (sx[k1] - px);
                dy[w] = py + f * (sy[k1] - py);
                dq[w] = lab;
                w += 1;
            }
        }
        dst.len = w;
        return true;
    }
    // Branch-free: at every edge (p, q) the vertex p is written and kept if inside, then the
    // crossing point is written and kept if the edge crosses the line (labelled `owner` when
    // leaving, p's label when entering). The inside/outside pattern is data, so branches on it
    // would be mispredicted about once per clip; the discarded writes land in the slot that
    // the next kept vertex overwrites (room for 2n: every edge could keep two).
    dst.ensure(2 * n);
    let (dx, dy, dq) = (&mut dst.x[..2 * n], &mut dst.y[..2 * n], &mut dst.o[..2 * n]);
    let side = &src.side[..n];
    let mut w = 0;
    for k in 0..n {
        let k1 = if k + 1 == n { 0 } else { k + 1 };
        let (sp, sq) = (side[k], side[k1]);
        let (px, py, lab) = (sx[k], sy[k], so[k]);
        let p_in = sp >= 0.0;
        dx[w] = px;
        dy[w] = py;
        dq[w] = lab;
        w += p_in as usize;
        let f = sp / (sp - sq);
        dx[w] = px + f * (sx[k1] - px);
        dy[w] = py + f * (sy[k1] - py);
        dq[w] = if p_in { owner } else { lab };
        w += (p_in != (sq >= 0.0)) as usize;
    }
    dst.len = w;
    true
}

/// Vertex room of a [`SmallPoly`]: a branch-free clip of a polygon of n vertices writes up to
/// 2n slots, and the overlap of two polygons of at most
/// [`super::overlap::SMALL_POLYGON`] sides has at most 2·8 = 16 vertices.
pub const SMALL_ROOM: usize = 32;

/// A labelled convex polygon of at most [`SMALL_ROOM`]/2 vertices in fixed, stack-held
/// buffers: the whole-polygon clipping of small polygons ([`clip_small`]) without the bounds
/// bookkeeping of the growable [`ClipPoly`]. A vertex is stored as one (x, y) pair, so that it
/// is read and written in one access and its two coordinates are computed side by side (the
/// same operations per coordinate as on separate x and y arrays, so the same bits).
#[derive(Clone, Copy, Debug)]
pub struct SmallPoly {
    pub v: [[f64; 2]; SMALL_ROOM],
    pub o: [u8; SMALL_ROOM],
    pub len: usize,
}

impl Default for SmallPoly {
    fn default() -> SmallPoly {
        SmallPoly {
            v: [[0.0; 2]; SMALL_ROOM],
            o: [0; SMALL_ROOM],
            len: 0,
        }
    }
}

impl SmallPoly {
    /// Summary of this polygon ([`summarize`]).
    #[inline]
    pub fn summarize(&self) -> Option<Overlap> {
        const MASK: usize = SMALL_ROOM - 1;
        let n = self.len.min(SMALL_ROOM);
        // a label may carry its edge's index above the owner (see `super::topology`)
        summarize_with(n, |k| self.v[k & MASK], |k| self.o[k & MASK] & OWNER_MASK)
    }
}

/// The branch-free [`clip_by_line`] on fixed buffers, in two passes: whether any vertex lies
/// outside first (an or over the sides, nothing stored), and only then the output loop, which
/// computes the sides again, with the same operations, hence the same values, and carries each
/// from its vertex's incoming edge to its outgoing one (returns true); otherwise it returns
/// false and leaves `dst` untouched. On the hexagon pile 44 % of the clip lines that the disc test of
/// [`super::overlap`] keeps do not cut the polygon clipped so far (mostly the edges beside
/// B's facing edge, once the facing edge has cut A down to a sliver): those now cost the sides
/// alone, and the next clip reads the current polygon instead of waiting for a full rewrite
/// of it. The points and labels are those of [`clip_by_line`] to the bit (same operations in
/// the same order). `src.len` must be at most [`SMALL_ROOM`]/2.
#[inline]
pub fn clip_small(src: &SmallPoly, a: [f64; 2], b: [f64; 2], owner: u8, dst: &mut SmallPoly) -> bool {
    debug_assert!(src.len <= SMALL_ROOM / 2);
    // the bound and the masks change no value (n ≤ 16, w < 2n) but let the compiler drop
    // the index checks
    let n = src.len.min(SMALL_ROOM / 2);
    const MASK: usize = SMALL_ROOM - 1;
    let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
    let (sv, so) = (&src.v, &src.o);
    let side = |p: [f64; 2]| ex * (p[1] - a[1]) - ey * (p[0] - a[0]);
    let any_out = sv[..n].iter().fold(false, |out, p| out | (side(*p) < 0.0));
    if !any_out {
        return false;
    }
    let mut w = 0;
    let mut p = sv[0];
    let mut sp = side(p);
    for k in 0..n {
        let k1 = if k + 1 == n { 0 } else { k + 1 };
        let q = sv[k1 & MASK];
        let sq = side(q);
        let lab = so[k & MASK];
        let p_in = sp >= 0.0;
        dst.v[w & MASK] = p;
        dst.o[w & MASK] = lab;
        w += p_in as usize;
        let f = sp / (sp - sq);
        dst.v[w & MASK] = [p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1])];
        dst.o[w & MASK] = if p_in { owner } else { lab };
        w += (p_in != (sq >= 0.0)) as usize;
        (p, sp) = (q, sq);
    }
    dst.len = w;
    true
}

/// Area, force point and contact line of an overlap polygon.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Overlap {
    /// Overlap area A \[m²\].
    pub area: f64,
    /// Centroid P of the overlap \[m\] (world coordinates once the caller added its origin).
    pub centroid: [f64; 2],
    /// Unit tangent t (n = (t_y, −t_x) points from A into B); `None` when ∂A and ∂B do not
    /// cross (one polygon inside the other) or the chords cancel.
    pub tangent: Option<[f64; 2]>,
    /// Number of boundary intersection points found.
    pub points: usize,
    /// Total chord length Σ|c_k| over the pieces of ∂A \[m\]: the contact width w, used for the
    /// contact stiffness Y·w/l.
    pub width: f64,
}

/// Summarise a clipped polygon: area, centroid (relative to the polygon's own frame) and the
/// area-weighted contact line (module docs). `None` if the area is not positive.
pub fn summarize(p: &ClipPoly) -> Option<Overlap> {
    let n = p.len;
    summarize_vertices(&p.x[..n], &p.y[..n], &p.o[..n])
}

/// [`summarize`] of the polygon with vertices (`px`, `py`) and outgoing-edge owners `po`
/// (equal lengths), wherever they are stored.
#[inline]
pub fn summarize_vertices(px: &[f64], py: &[f64], po: &[u8]) -> Option<Overlap> {
    let n = px.len();
    if py.len() != n || po.len() != n {
        return None;
    }
    // a label may carry its edge's index above the owner (see `super::topology`)
    summarize_with(n, |k| [px[k], py[k]], |k| po[k] & OWNER_MASK)
}

/// [`summarize`] of the polygon of `n` vertices `vertex(k)` with outgoing-edge owners
/// `owner_of(k)`, k < n, whatever their storage (one body for [`ClipPoly`] and [`SmallPoly`]).
#[inline(always)]
fn summarize_with(n: usize, vertex: impl Fn(usize) -> [f64; 2], owner_of: impl Fn(usize) -> u8) -> Option<Overlap> {
    summarize_impl(n, vertex, owner_of, true)
}

/// [`summarize_with`]; with `chord_shortcut` an overlap with exactly two intersection points
/// (nearly every contact) takes its tangent straight from the chord, t = (q₁ − q₀)/|q₁ − q₀|
/// with q₀ → q₁ the piece of ∂A (module docs), instead of from the walk along the boundary.
/// The walk gives t = (w_A + w_B)·c/|(w_A + w_B)·c| for that chord c (the chord of ∂B's piece
/// is −c exactly), the same direction; the shortcut skips the two caps, their weights and a
/// second normalisation (a square root and four divisions, and the walk's branches on the
/// point pattern), and differs from the walk in the last bits of t only (a few ulp, see the
/// test `chord_shortcut_matches_the_walk`): area, centroid, points and width are the walk's
/// to the bit. (Where both caps vanish in rounding the walk finds no tangent and the
/// shortcut the chord's.) Without it (`false`, the tests' reference) every polygon takes the
/// walk, as polygons with four or more points and ones of more than 64 vertices still do.
#[inline(always)]
fn summarize_impl(
    n: usize,
    vertex: impl Fn(usize) -> [f64; 2],
    owner_of: impl Fn(usize) -> u8,
    chord_shortcut: bool,
) -> Option<Overlap> {
    if n < 3 {
        return None;
    }
    let px = |k: usize| vertex(k)[0];
    let py = |k: usize| vertex(k)[1];
    let po = &owner_of;
    let is_point = |k: usize| {
        let prev = po(if k == 0 { n - 1 } else { k - 1 });
        let cur = po(k);
        prev != cur && prev != ARTIFICIAL && cur != ARTIFICIAL
    };
    // the intersection points as bits (for n ≤ 64), marked in the area loop
    let bit = |k: usize| {
        let (prev, cur) = (po(k - 1), po(k));
        (((prev != cur) & (prev != ARTIFICIAL) & (cur != ARTIFICIAL)) as u64) << (k & 63)
    };
    let mut mask = (is_point(0) as u64) | bit(n - 1);
    let (x0, y0) = (px(0), py(0));
    let (mut a2, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for k in 1..n - 1 {
        let (ux, uy) = (px(k) - x0, py(k) - y0);
        let (vx, vy) = (px(k + 1) - x0, py(k + 1) - y0);
        let cr = ux * vy - uy * vx;
        a2 += cr;
        cx += cr * (ux + vx);
        cy += cr * (uy + vy);
        mask |= bit(k);
    }
    if a2 <= 0.0 {
        return None;
    }
    let centroid = [x0 + cx / (3.0 * a2), y0 + cy / (3.0 * a2)];
    let mut out = Overlap {
        area: 0.5 * a2,
        centroid,
        tangent: None,
        points: 0,
        width: 0.0,
    };
    if chord_shortcut && n <= 64 && mask.count_ones() == 2 {
        let (p, q) = (mask.trailing_zeros() as usize, 63 - mask.leading_zeros() as usize);
        // the piece of ∂A starts at the point whose outgoing edge is A's
        let ends = match (po(p), po(q)) {
            (OWNER_A, OWNER_B) => Some((p, q)),
            (OWNER_B, OWNER_A) => Some((q, p)),
            _ => None,
        };
        if let Some((s, e)) = ends {
            let (rx, ry) = (px(e) - px(s), py(e) - py(s));
            let len = (rx * rx + ry * ry).sqrt();
            out.points = 2;
            if len > 0.0 {
                out.width = len;
                if len.is_finite() {
                    out.tangent = Some([rx / len, ry / len]);
                }
            }
            return Some(out);
        }
    }
    let first = (0..n).find(|&k| is_point(k));
    let Some(f) = first else { return Some(out) };
    let (mut tx, mut ty) = (0.0, 0.0);
    let (mut qx, mut qy, mut owner) = (px(f), py(f), po(f));
    let (mut prx, mut pry) = (0.0, 0.0); // previous vertex relative to q
    let mut cap2 = 0.0;
    let mut k = f;
    for _ in 0..n {
        k = if k + 1 == n { 0 } else { k + 1 };
        let (rx, ry) = (px(k) - qx, py(k) - qy);
        cap2 += prx * ry - pry * rx;
        if is_point(k) {
            out.points += 1;
            let len = (rx * rx + ry * ry).sqrt();
            if len > 0.0 {
                let w = 0.5 * cap2.abs() / len;
                match owner {
                    OWNER_A => {
                        tx += w * rx;
                        ty += w * ry;
                        out.width += len;
                    }
                    OWNER_B => {
                        tx -= w * rx;
                        ty -= w * ry;
                    }
                    _ => {}
                }
            }
            qx = px(k);
            qy = py(k);
            owner = po(k);
            prx = 0.0;
            pry = 0.0;
            cap2 = 0.0;
        } else {
            prx = rx;
            pry = ry;
        }
    }
    let tl = (tx * tx + ty * ty).sqrt();
    if tl > 0.0 && tl.is_finite() {
        out.tangent = Some([tx / tl, ty / tl]);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly(v: &[[f64; 2]], o: u8) -> ClipPoly {
        let mut p = ClipPoly::with_capacity(v.len() + 8);
        for q in v {
            p.push(q[0], q[1], o);
        }
        p
    }

    /// The overlap polygon of two regular polygons as the whole-polygon clipping builds it: A
    /// (owner A) clipped by the edge lines of B (owner B), labels kept.
    #[allow(clippy::too_many_arguments)]
    fn overlap_polygon(na: u32, nb: u32, ra: f64, rb: f64, d: f64, phi: f64, ta: f64, tb: f64) -> ClipPoly {
        use crate::geometry::UnitPolygon;
        let va = UnitPolygon::new(na).vertices([0.003, -0.001], ra, ta);
        let vb = UnitPolygon::new(nb).vertices([0.003 + d * phi.cos(), -0.001 + d * phi.sin()], rb, tb);
        let (mut cur, mut nxt) = (poly(&va, OWNER_A), ClipPoly::default());
        for k in 0..vb.len() {
            if clip_by_line(&mut cur, vb[k], vb[(k + 1) % vb.len()], OWNER_B, &mut nxt, true) {
                std::mem::swap(&mut cur, &mut nxt);
                if cur.len < 3 {
                    break;
                }
            }
        }
        cur
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(4000))]

        /// The two-point chord shortcut of [`summarize_impl`] against the walk it replaces
        /// (the reference): area, centroid, point count and width equal to the bit, the
        /// tangent within 4 ulp of 1 per component (both are unit vectors along the same
        /// chord, normalised once or twice), and the walk's path kept for four or more
        /// points. Hexagons and N = 3..8 of any size ratio and depth, and 64-gons.
        #[test]
        fn chord_shortcut_matches_the_walk(
            na in proptest::prop_oneof![proptest::strategy::Just(6u32), 3u32..=8, proptest::strategy::Just(64u32)],
            nb in proptest::prop_oneof![proptest::strategy::Just(6u32), 3u32..=8, proptest::strategy::Just(64u32)],
            ra in 0.002f64..0.006,
            rb in 0.002f64..0.006,
            depth in 0.0f64..1.05,
            phi in 0.0f64..(2.0 * std::f64::consts::PI),
            ta in -10.0f64..10.0,
            tb in -10.0f64..10.0,
        ) {
            let p = overlap_polygon(na, nb, ra, rb, (ra + rb) * depth, phi, ta, tb);
            let n = p.len;
            let shortcut = summarize_impl(n, |k| [p.x[k], p.y[k]], |k| p.o[k], true);
            let walk = summarize_impl(n, |k| [p.x[k], p.y[k]], |k| p.o[k], false);
            match (shortcut, walk) {
                (None, None) => {}
                (Some(x), Some(y)) => {
                    proptest::prop_assert_eq!(x.area.to_bits(), y.area.to_bits());
                    proptest::prop_assert_eq!(x.centroid.map(f64::to_bits), y.centroid.map(f64::to_bits));
                    proptest::prop_assert_eq!(x.points, y.points);
                    proptest::prop_assert_eq!(x.width.to_bits(), y.width.to_bits());
                    match (x.tangent, y.tangent) {
                        (Some(a), Some(b)) => {
                            let tol = 4.0 * f64::EPSILON;
                            proptest::prop_assert!(
                                (a[0] - b[0]).abs() <= tol && (a[1] - b[1]).abs() <= tol,
                                "tangent {a:?} vs walk {b:?}"
                            );
                            if x.points != 2 {
                                proptest::prop_assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
                            }
                        }
                        (None, None) => {}
                        (a, b) => proptest::prop_assert!(false, "tangent {a:?} vs walk {b:?}"),
                    }
                }
                (x, y) => proptest::prop_assert!(false, "{x:?} vs walk {y:?}"),
            }
        }
    }

    #[test]
    fn clip_square_by_line_keeps_left_part() {
        let mut s = poly(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], OWNER_A);
        let mut d = ClipPoly::default();
        // keep x <= 0.25: the left side of the upward line x = 0.25
        assert!(clip_by_line(
            &mut s,
            [0.25, 0.0],
            [0.25, 1.0],
            OWNER_B,
            &mut d,
            true
        ));
        let o = summarize(&d).unwrap();
        assert!((o.area - 0.25).abs() < 1e-15);
        assert!((o.centroid[0] - 0.125).abs() < 1e-15 && (o.centroid[1] - 0.5).abs() < 1e-15);
    }

    /// The branch-free and the plain output loop produce the same polygon to the bit.
    #[test]
    fn both_clip_loops_agree() {
        let mut s = 0x853c49e6748fea9bu64;
        let mut rnd = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for case in 0..2000 {
            let n = 3 + case % 9;
            let v: Vec<[f64; 2]> = (0..n)
                .map(|k| {
                    let t = 2.0 * std::f64::consts::PI * k as f64 / n as f64 + 0.3 * rnd();
                    [t.cos() + 0.01 * rnd(), t.sin() + 0.01 * rnd()]
                })
                .collect();
            let (a, b) = ([rnd(), rnd()], [rnd(), rnd()]);
            let mut src = poly(&v, (case % 3) as u8);
            let (mut d1, mut d2) = (ClipPoly::default(), ClipPoly::default());
            let c1 = clip_by_line(&mut src, a, b, OWNER_B, &mut d1, true);
            let c2 = clip_by_line(&mut src, a, b, OWNER_B, &mut d2, false);
            assert_eq!(c1, c2);
            let m = d1.len;
            assert_eq!(m, d2.len);
            for k in 0..m {
                assert_eq!(
                    (d1.x[k].to_bits(), d1.y[k].to_bits(), d1.o[k]),
                    (d2.x[k].to_bits(), d2.y[k].to_bits(), d2.o[k])
                );
            }
        }
    }

    #[test]
    fn no_op_clip_reports_false() {
        let mut s = poly(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], OWNER_A);
        let mut d = ClipPoly::default();
        assert!(!clip_by_line(
            &mut s,
            [2.0, -1.0],
            [2.0, 3.0],
            OWNER_B,
            &mut d,
            true
        ));
    }

    #[test]
    fn summary_of_offset_rectangle_has_horizontal_tangent() {
        // A = [0,1]², B = [0.5,1.5]×[1−δ,2−δ]: overlap [0.5,1]×[1−δ,1], n ≈ +y.
        let d = 1e-3;
        let mut p = ClipPoly::with_capacity(8);
        p.push(0.5, 1.0 - d, OWNER_B);
        p.push(1.0, 1.0 - d, OWNER_A);
        p.push(1.0, 1.0, OWNER_A);
        p.push(0.5, 1.0, OWNER_B);
        let o = summarize(&p).unwrap();
        assert!((o.area - 0.5 * d).abs() < 1e-15);
        assert_eq!(o.points, 2);
        let t = o.tangent.unwrap();
        let n = [t[1], -t[0]];
        let exp = [
            -0.5 / (0.25f64 + d * d).sqrt(),
            d / (0.25f64 + d * d).sqrt(),
        ];
        assert!((t[0] - exp[0]).abs() < 1e-12 && (t[1] - exp[1]).abs() < 1e-12);
        assert!(n[1] > 0.99);
        assert!((o.width - (0.25f64 + d * d).sqrt()).abs() < 1e-12);
    }
}
