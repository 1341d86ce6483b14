//! Step 4 — cells: the faces of the planar contact network.
//!
//! Every half-edge of [`Network`] lies on exactly one face; following
//! [`Network::next`] from an unvisited half-edge traces one *boundary walk*. A walk's
//! polygon has as vertices the points of its half-edges (contact points, and box corners for
//! corner edges), in order; between two consecutive half-edges u→v→w the walk passes grain v,
//! which lies between the contact points of u–v and v–w.
//!
//! Classification of walks:
//! * **wall cell** — the walk visits a wall and a grain (the region between grains and a wall);
//!   excluded from the statistics, but its quadrons count towards the grains' areas A_p;
//! * **outer** — the walk visits only walls (outside of the wall ring), or only grains with a
//!   polygon of non-positive signed area (the outer boundary of a grain cluster not touching a
//!   wall; interior faces are traced counter-clockwise, outer boundaries clockwise); excluded;
//! * **interior cell** — everything else: a cell of order k = number of grains around it
//!   (= number of contacts on its boundary walk). A cell whose walk passes a grain twice or whose
//!   polygon intersects itself is flagged [`NON_SIMPLE`] (and kept, flagged, in the tables).
//!
//! ## Euler's relation
//! For a planar graph each connected component satisfies V − E + W = 2 with W its boundary
//! walks (faces, counting its outer face), so over the network V − E + W = 2C, counting only
//! vertices with at least one edge ([`EulerCounts::holds`]). A failure means the contact
//! network is not planar with the given rotation (e.g. crossing contact paths).
//!
//! ## ⟨k⟩ and z
//! Let G be the grain–grain graph of the kept grains: N grains, E contacts, C components
//! (isolated grains included). Its interior faces are exactly the interior cells, so with Euler,
//! F_in = E − N + C, and as each edge has two sides, Σ_in k = 2E − L, L the number of grain–grain
//! half-edges on excluded faces (boundary length). With z = 2E/N:
//!
//! ⟨k⟩ = (2E − L)/(E − N + C) = [2z/(z − 2)] · (1 − L/(zN)) / (1 + 2C/((z − 2)N)),
//!
//! which tends to the bulk value 2z/(z − 2) as the boundary terms L/N ∼ N^(−1/2) and C/N vanish.
//! [`KRelation`] holds both sides.

use std::mem::MaybeUninit;

use crate::network::Network;

/// Cell flag: the boundary walk passes a grain twice or the polygon intersects itself.
pub const NON_SIMPLE: u16 = 1;
/// Cell flag: a grain of the cell appears more than once on its boundary walk.
pub const REPEATED_GRAIN: u16 = 2;
/// Cell flag: the ellipse fit fell back to the second-moment ellipse (see [`crate::ellipse`]).
pub const ELLIPSE_FALLBACK: u16 = 4;
/// Cell flag: no ellipse could be fitted (k < 4 or degenerate points); α, θc are NaN (null in
/// cells.parquet).
pub const NO_ELLIPSE: u16 = 8;
/// Cell flag: σ2 ≤ 0 (a principal stress is tensile or zero), σ1/σ2 not meaningful.
pub const TENSILE: u16 = 16;
/// Cell flag: a grain of the cell borders an outer face, so its A_p lacks that quadron.
pub const INCOMPLETE_AREA: u16 = 32;

/// Kind of a boundary walk.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaceKind {
    Interior,
    Wall,
    Outer,
}

/// All boundary walks of a network.
#[derive(Clone, Debug, Default)]
pub struct Faces {
    /// Walk w is `he[off[w]..off[w+1]]`.
    pub off: Vec<u32>,
    pub he: Vec<u32>,
    pub kind: Vec<FaceKind>,
    /// Number of grain visits k on the walk (the order, for interior cells).
    pub order: Vec<u32>,
    /// Signed (counter-clockwise positive) area of the walk's polygon \[m²\].
    pub signed_area: Vec<f64>,
    /// Flags ([`NON_SIMPLE`], [`REPEATED_GRAIN`]).
    pub flags: Vec<u16>,
    /// Mean of the walk's points \[m\] (summed in walk order while tracing, so that
    /// [`crate::quadrons`] does not walk every cell again for its vertex-mean centroid).
    pub mean: Vec<[f64; 2]>,
    /// Walk of each half-edge.
    pub face_of: Vec<u32>,
    /// The walks' points in walk order, parallel to `he` (each half-edge's point: a contact
    /// point, or a box corner) \[m\], and the vertex each half-edge leaves (`Network::from`):
    /// the grain (or wall) the walk passes between the previous point and this one. Written while
    /// tracing, they are read in order by the simplicity test, the quadrons and the cell loop
    /// instead of gathered through `he` three times.
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub origin: Vec<u32>,
}

/// Counts for Euler's relation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EulerCounts {
    pub vertices: usize,
    pub edges: usize,
    pub walks: usize,
    pub components: usize,
    pub interior: usize,
    pub wall: usize,
    pub outer: usize,
}

impl EulerCounts {
    /// V − E + W = 2C.
    pub fn holds(&self) -> bool {
        self.vertices as i64 - self.edges as i64 + self.walks as i64 == 2 * self.components as i64
    }
}

/// What tracing one boundary walk gives: where its half-edges end in `he`, how many leave a
/// wall, twice its polygon's signed area \[m²\] and the sums of its points \[m\].
struct Walk {
    end: usize,
    walls: usize,
    a2: f64,
    sx: f64,
    sy: f64,
}

/// What [`walk_face`] reads: the network's columns resliced to its h half-edges, and the first
/// half-edge leaving a wall.
struct WalkInput<'a> {
    next: &'a [u32],
    px: &'a [f64],
    py: &'a [f64],
    from: &'a [u32],
    wall_edges: usize,
}

/// Where [`walk_face`] writes: the spare capacity of the columns `he`, `x`, `y`, `origin`.
struct WalkOutput<'a> {
    he: &'a mut [MaybeUninit<u32>],
    x: &'a mut [MaybeUninit<f64>],
    y: &'a mut [MaybeUninit<f64>],
    origin: &'a mut [MaybeUninit<u32>],
}

/// The first entries of a column's spare capacity, once written.
///
/// # Safety
/// Every entry of `s` must have been written.
unsafe fn written<T>(s: &[MaybeUninit<T>]) -> &[T] {
    // SAFETY: MaybeUninit<T> has T's layout, and the caller vouches that all of s is initialised
    unsafe { &*(s as *const [MaybeUninit<T>] as *const [T]) }
}

/// Trace the walk through `start` (its face number `w`): mark `face_of`, write its half-edges,
/// their points and origins to the columns from entry `first` on, in order (slices written by
/// index: the loop calls nothing, not even a push's growth path, so that fewer of its values
/// live on the stack).
#[inline(always)]
fn walk_face(start: usize, w: u32, input: &WalkInput, face_of: &mut [u32], out: &mut WalkOutput, first: usize) -> Walk {
    let WalkInput { next, px, py, from, wall_edges } = *input;
    let mut j = first;
    let mut e = start;
    let mut walls = 0usize;
    let mut a2 = 0.0;
    let (mut sx, mut sy) = (0.0, 0.0);
    let (x0, y0) = (px[start], py[start]);
    // the point of e, carried over from the previous step (each point is loaded once)
    let (mut xe, mut ye) = (x0, y0);
    loop {
        face_of[e] = w;
        out.he[j].write(e as u32);
        out.x[j].write(xe);
        out.y[j].write(ye);
        out.origin[j].write(from[e]);
        j += 1;
        walls += usize::from(e >= wall_edges);
        let nx = next[e] as usize;
        let (xn, yn) = (px[nx], py[nx]);
        sx += xe;
        sy += ye;
        // shoelace relative to the first point (better conditioning)
        a2 += (xe - x0) * (yn - y0) - (xn - x0) * (ye - y0);
        (e, xe, ye) = (nx, xn, yn);
        if e == start {
            break;
        }
    }
    Walk { end: j, walls, a2, sx, sy }
}

impl Faces {
    /// Trace and classify all faces of the network.
    #[multiversion::multiversion(targets("x86_64+avx2+bmi1+bmi2+fma+lzcnt+popcnt+movbe+f16c"))]
    pub fn trace(net: &Network) -> Faces {
        let h = net.half_edges();
        let mut face_of = vec![u32::MAX; h];
        let mut off = Vec::with_capacity(h / 3 + 8);
        // every half-edge lies on exactly one walk (`next` is a permutation): h entries in all,
        // written in order into the spare capacity of `he`, `x`, `y` and `origin` (nothing
        // zero-filled first, and no push in the walk's loop: a push's call to grow the vector,
        // even never taken, made the compiler keep the loop's sums on the stack)
        let mut he: Vec<u32> = Vec::with_capacity(h);
        let (mut x, mut y): (Vec<f64>, Vec<f64>) = (Vec::with_capacity(h), Vec::with_capacity(h));
        let mut origin: Vec<u32> = Vec::with_capacity(h);
        let mut kind = Vec::with_capacity(h / 3 + 8);
        let mut order = Vec::with_capacity(h / 3 + 8);
        let mut signed_area = Vec::with_capacity(h / 3 + 8);
        let mut flags = Vec::with_capacity(h / 3 + 8);
        let mut mean = Vec::with_capacity(h / 3 + 8);
        let mut simple = SimplicityScratch::new(net.vertices());
        // half-edges are stored vertex by vertex, grains first: those from a wall come last
        let wall_edges = net.off[net.n] as usize;
        // the columns resliced to h: one bounds check of a half-edge serves all of them
        let input = WalkInput { next: &net.next[..h], px: &net.px[..h], py: &net.py[..h], from: &net.from[..h], wall_edges };
        let face_of_h = &mut face_of[..h];
        let mut out = WalkOutput {
            he: &mut he.spare_capacity_mut()[..h],
            x: &mut x.spare_capacity_mut()[..h],
            y: &mut y.spare_capacity_mut()[..h],
            origin: &mut origin.spare_capacity_mut()[..h],
        };
        // entries of the four columns written so far
        let mut len = 0usize;
        off.push(0u32);
        for start in 0..h {
            if face_of_h[start] != u32::MAX {
                continue;
            }
            let w = kind.len() as u32;
            let first = len;
            let walk = walk_face(start, w, &input, face_of_h, &mut out, len);
            len = walk.end;
            let grains = (len - first - walk.walls) as u32;
            let k = if walk.walls > 0 {
                if grains > 0 { FaceKind::Wall } else { FaceKind::Outer }
            } else if walk.a2 > 0.0 {
                FaceKind::Interior
            } else {
                FaceKind::Outer
            };
            let mut fl = 0u16;
            if k == FaceKind::Interior {
                // SAFETY: walk_face wrote entries first..len of the columns
                let (o, px, py) = unsafe { (written(&out.origin[first..len]), written(&out.x[first..len]), written(&out.y[first..len])) };
                fl = simple.flags(o, px, py, w);
            }
            kind.push(k);
            order.push(grains);
            signed_area.push(0.5 * walk.a2);
            flags.push(fl);
            let steps = (len - first) as f64;
            mean.push([walk.sx / steps, walk.sy / steps]);
            off.push(len as u32);
        }
        // SAFETY: the walks wrote entries 0..len of the four columns, in order, each once
        // (walk_face indexes the spare slices, so len <= h, their capacity)
        unsafe {
            he.set_len(len);
            x.set_len(len);
            y.set_len(len);
            origin.set_len(len);
        }
        Faces { off, he, kind, order, signed_area, flags, mean, face_of, x, y, origin }
    }

    /// Number of walks.
    pub fn len(&self) -> usize {
        self.kind.len()
    }

    /// True if there is no walk.
    pub fn is_empty(&self) -> bool {
        self.kind.is_empty()
    }

    /// Half-edges of walk w.
    pub fn walk(&self, w: usize) -> &[u32] {
        &self.he[self.range(w)]
    }

    /// Entries of walk w in `he`, `x`, `y` and `origin`.
    pub fn range(&self, w: usize) -> std::ops::Range<usize> {
        self.off[w] as usize..self.off[w + 1] as usize
    }

    /// Euler counts of the network these faces were traced on.
    pub fn euler(&self, net: &Network) -> EulerCounts {
        let vertices = (0..net.vertices()).filter(|&u| !net.out(u).is_empty()).count();
        let count = |k: FaceKind| self.kind.iter().filter(|&&x| x == k).count();
        EulerCounts {
            vertices,
            edges: net.half_edges() / 2,
            walks: self.len(),
            components: net.components,
            interior: count(FaceKind::Interior),
            wall: count(FaceKind::Wall),
            outer: count(FaceKind::Outer),
        }
    }

    /// Both sides of the ⟨k⟩ relation (module docs) over the kept grains `active`.
    pub fn k_relation(&self, net: &Network, active: &[bool]) -> KRelation {
        let n = net.n;
        // E from the degrees ([`Network::grain_contacts`])
        let e_gg = net.grain_contacts();
        // L: the grain–grain half-edges on the excluded walks (only those walks are read: the
        // boundary, not the bulk)
        let mut boundary = 0usize;
        for w in 0..self.len() {
            if self.kind[w] != FaceKind::Interior {
                let gg = |&e: &u32| (net.from[e as usize] as usize) < n && (net.to[e as usize] as usize) < n;
                boundary += self.walk(w).iter().filter(|e| gg(e)).count();
            }
        }
        let grains = active.iter().filter(|&&a| a).count();
        // components of the grain–grain graph that hold a kept grain (edges join kept grains only)
        let mut counted = vec![false; n];
        let mut components = 0usize;
        for g in 0..n {
            let r = net.grain_root[g] as usize;
            if active[g] && !counted[r] {
                counted[r] = true;
                components += 1;
            }
        }
        let (mut cells, mut sum_k) = (0usize, 0usize);
        for w in 0..self.len() {
            if self.kind[w] == FaceKind::Interior {
                cells += 1;
                sum_k += self.order[w] as usize;
            }
        }
        KRelation { grains, contacts: e_gg, components, boundary, cells, sum_k }
    }
}

/// Counts entering the ⟨k⟩–z relation (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct KRelation {
    /// N, E, C of the grain–grain graph, L the boundary half-edges.
    pub grains: usize,
    pub contacts: usize,
    pub components: usize,
    pub boundary: usize,
    /// Number of interior cells and Σ k over them.
    pub cells: usize,
    pub sum_k: usize,
}

impl KRelation {
    /// Grain–grain coordination number z = 2E/N.
    pub fn z(&self) -> f64 {
        2.0 * self.contacts as f64 / self.grains as f64
    }
    /// Measured ⟨k⟩ over interior cells.
    pub fn mean_k(&self) -> f64 {
        self.sum_k as f64 / self.cells as f64
    }
    /// Bulk prediction 2z/(z − 2).
    pub fn bulk(&self) -> f64 {
        let z = self.z();
        2.0 * z / (z - 2.0)
    }
    /// Prediction with the boundary terms: 2z/(z−2) · (1 − L/(zN)) / (1 + 2C/((z−2)N)).
    pub fn predicted(&self) -> f64 {
        let (z, n) = (self.z(), self.grains as f64);
        self.bulk() * (1.0 - self.boundary as f64 / (z * n)) / (1.0 + 2.0 * self.components as f64 / ((z - 2.0) * n))
    }
    /// The integer identities behind it: F_in = E − N + C and Σk = 2E − L.
    pub fn exact(&self) -> bool {
        self.cells as i64 == self.contacts as i64 - self.grains as i64 + self.components as i64
            && self.sum_k as i64 == 2 * self.contacts as i64 - self.boundary as i64
    }
}

/// Scratch of the simplicity test, reused over the walks of one network (no allocation per
/// cell): a per-vertex stamp for the repeated-grain test, O(k) instead of comparing all pairs,
/// and the walk's points, gathered once instead of looked up for every segment pair.
struct SimplicityScratch {
    /// `stamp[v] == walk + 1` when grain v was already seen on the walk being tested.
    stamp: Vec<u32>,
    /// Points of the walk, the first repeated at the end.
    pts: Vec<[f64; 2]>,
}

impl SimplicityScratch {
    fn new(vertices: usize) -> SimplicityScratch {
        SimplicityScratch { stamp: vec![0; vertices], pts: Vec::with_capacity(32) }
    }

    /// [`NON_SIMPLE`] and [`REPEATED_GRAIN`] flags of walk number `id`, given its half-edges'
    /// origins and points in walk order.
    fn flags(&mut self, origin: &[u32], x: &[f64], y: &[f64], id: u32) -> u16 {
        let k = origin.len();
        let mark = id + 1;
        for &g in origin {
            let g = g as usize;
            if self.stamp[g] == mark {
                return REPEATED_GRAIN | NON_SIMPLE;
            }
            self.stamp[g] = mark;
        }
        if k < 4 {
            return 0;
        }
        self.pts.clear();
        self.pts.extend(x.iter().zip(y).map(|(&x, &y)| [x, y]));
        self.pts.push(self.pts[0]);
        let p = &self.pts;
        if clearly_convex(p) {
            return 0;
        }
        for a in 0..k {
            // the segment before a (k − 1 → 0 for a = 0) is adjacent, so b stops short of it
            let end = if a == 0 { k - 1 } else { k };
            for b in a + 2..end {
                if segments_cross(p[a], p[a + 1], p[b], p[b + 1]) {
                    return NON_SIMPLE;
                }
            }
        }
        0
    }
}

/// True if the closed polygon `p` (first point repeated at the end) is convex and simple with
/// a margin that rounding cannot fake, so that no two of its sides cross or touch: the O(k)
/// test the simplicity test tries before its O(k²) one over all pairs of sides.
///
/// Every turn must be to the left with |sin| > 1e-9 (the cross product of the two sides
/// against their lengths; rounding errors are ~1e-16 of it), and the sides' x-direction must
/// change sign at most twice. A polygon whose turns are all to the left turns through 2πw in
/// all, w its turning number; for w = 1 it is convex and simple, and each further turn adds
/// two sign changes of the x-direction (a pentagram: w = 2, four). Two sides of a strictly
/// convex polygon that are not neighbours lie strictly apart, each vertex lying left of every
/// side's line by at least the smaller turn at that side's ends, so [`segments_cross`] finds
/// no crossing or touching pair either: the fast path never changes a flag.
fn clearly_convex(p: &[[f64; 2]]) -> bool {
    let k = p.len() - 1;
    let side = |a: usize| [p[a + 1][0] - p[a][0], p[a + 1][1] - p[a][1]];
    let mut prev = side(k - 1);
    let mut flips = 0u32;
    let mut last_dx = prev[0];
    for a in 0..k {
        let d = side(a);
        let cross = prev[0] * d[1] - prev[1] * d[0];
        let norms = (prev[0] * prev[0] + prev[1] * prev[1]) * (d[0] * d[0] + d[1] * d[1]);
        if !(cross > 0.0 && cross * cross > 1e-18 * norms) {
            return false;
        }
        if d[0] != 0.0 {
            if last_dx != 0.0 && (d[0] > 0.0) != (last_dx > 0.0) {
                flips += 1;
            }
            last_dx = d[0];
        }
        prev = d;
    }
    flips <= 2
}

/// True if segments ab and cd intersect (touching counts). Inlined into the simplicity test,
/// whose inner loop calls it for every pair of non-adjacent sides of a cell.
#[inline]
pub fn segments_cross(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let o = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]);
    let (d1, d2, d3, d4) = (o(c, d, a), o(c, d, b), o(a, b, c), o(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    let on = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        r[0] >= p[0].min(q[0]) && r[0] <= p[0].max(q[0]) && r[1] >= p[1].min(q[1]) && r[1] <= p[1].max(q[1])
    };
    (d1 == 0.0 && on(c, d, a)) || (d2 == 0.0 && on(c, d, b)) || (d3 == 0.0 && on(a, b, c)) || (d4 == 0.0 && on(a, b, d))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_segments() {
        assert!(segments_cross([0.0, 0.0], [1.0, 1.0], [0.0, 1.0], [1.0, 0.0]));
        assert!(!segments_cross([0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]));
        assert!(segments_cross([0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]));
    }

    /// The network and faces of `network::tests::triangle_on_floor`.
    fn traced_triangle() -> (Network, Faces) {
        let f = crate::network::tests::triangle_on_floor();
        let v = crate::load::FrameView::new(&f).unwrap();
        let net = Network::build(&v, &[true; 4]);
        let faces = Faces::trace(&net);
        (net, faces)
    }

    #[test]
    fn walk_means_are_the_means_of_the_walk_points() {
        let (net, faces) = traced_triangle();
        assert!(faces.kind.contains(&FaceKind::Interior));
        for w in 0..faces.len() {
            let walk = faces.walk(w);
            let (mut sx, mut sy) = (0.0, 0.0);
            for &e in walk {
                sx += net.px[e as usize];
                sy += net.py[e as usize];
            }
            let k = walk.len() as f64;
            assert_eq!(faces.mean[w], [sx / k, sy / k]);
        }
    }

    /// The slow half of the simplicity test: does any pair of non-adjacent sides cross or touch?
    fn any_sides_cross(p: &[[f64; 2]]) -> bool {
        let k = p.len() - 1;
        (0..k).any(|a| (a + 2..if a == 0 { k - 1 } else { k }).any(|b| segments_cross(p[a], p[a + 1], p[b], p[b + 1])))
    }

    fn closed(pts: &[[f64; 2]]) -> Vec<[f64; 2]> {
        let mut p = pts.to_vec();
        p.push(pts[0]);
        p
    }

    #[test]
    fn convex_fast_path_takes_convex_polygons_and_no_pentagram() {
        let regular = |k: usize, turns: usize| -> Vec<[f64; 2]> {
            closed(&(0..k).map(|i| {
                let t = 2.0 * std::f64::consts::PI * (turns * i) as f64 / k as f64;
                [0.3 + 1e-3 * t.cos(), -0.2 + 1e-3 * t.sin()]
            }).collect::<Vec<_>>())
        };
        for k in 4..=12 {
            assert!(clearly_convex(&regular(k, 1)), "regular {k}-gon");
        }
        // the pentagram turns left at every vertex but winds twice
        let star = regular(5, 2);
        assert!(!clearly_convex(&star));
        assert!(any_sides_cross(&star));
        // clockwise, collinear and repeated points go to the O(k²) test
        let square = closed(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        assert!(clearly_convex(&square));
        let mut cw = square.clone();
        cw.reverse();
        assert!(!clearly_convex(&cw));
        assert!(!clearly_convex(&closed(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 1.0]])));
        assert!(!clearly_convex(&closed(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]])));
    }

    proptest::proptest! {
        /// Whatever the polygon (random points in random order, or those points pushed onto
        /// an ellipse by up to `jitter` and taken in order of angle, which are often convex),
        /// the fast path accepts only polygons the full test finds simple.
        #[test]
        fn convex_fast_path_never_accepts_crossing_sides(
            pts in proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0), 4..12),
            on_ellipse in proptest::bool::ANY,
            jitter in 0.0f64..0.2,
        ) {
            let mut pts: Vec<[f64; 2]> = pts.into_iter().map(|(x, y)| [x, y]).collect();
            if on_ellipse {
                pts.sort_by(|a, b| a[1].atan2(a[0]).total_cmp(&b[1].atan2(b[0])));
                for (i, p) in pts.iter_mut().enumerate() {
                    let t = p[1].atan2(p[0]);
                    let r = 1.0 + jitter * if i % 2 == 0 { 1.0 } else { -1.0 };
                    *p = [2.0 * r * t.cos(), r * t.sin()];
                }
            }
            let pts: Vec<[f64; 2]> = pts.iter().map(|p| [p[0] as f32 as f64, p[1] as f32 as f64]).collect();
            let p = closed(&pts);
            if clearly_convex(&p) {
                proptest::prop_assert!(!any_sides_cross(&p));
            }
        }

        /// Points on an ellipse in order of angle, no two closer than 1e-3 rad and no gap of
        /// half a turn, form a strictly convex polygon: the fast path takes it.
        #[test]
        fn convex_fast_path_takes_points_on_an_ellipse(mut t in proptest::collection::vec(-3.14f64..3.14, 4..12)) {
            t.sort_by(f64::total_cmp);
            let gaps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).chain([t[0] + 2.0 * std::f64::consts::PI - t[t.len() - 1]]).collect();
            proptest::prop_assume!(gaps.iter().all(|&g| g > 1e-3 && g < 3.0));
            let p = closed(&t.iter().map(|&a| [0.1 + 2e-3 * a.cos(), 1e-3 * a.sin()]).collect::<Vec<_>>());
            proptest::prop_assert!(clearly_convex(&p));
            proptest::prop_assert!(!any_sides_cross(&p));
        }
    }

    #[test]
    fn simplicity_flags_of_square_bowtie_and_repeat() {
        let mut s = SimplicityScratch::new(12);
        // a walk's origins and its points' x and y columns
        let cols = |pts: &[[f64; 2]]| -> (Vec<f64>, Vec<f64>) { (pts.iter().map(|p| p[0]).collect(), pts.iter().map(|p| p[1]).collect()) };
        let square = cols(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        assert_eq!(s.flags(&[0, 1, 2, 3], &square.0, &square.1, 0), 0);
        let bowtie = cols(&[[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]);
        assert_eq!(s.flags(&[0, 1, 2, 3], &bowtie.0, &bowtie.1, 1), NON_SIMPLE);
        // touching: the fifth point lies on the first segment
        let touch = cols(&[[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 0.0]]);
        assert_eq!(s.flags(&[0, 1, 2, 3, 4], &touch.0, &touch.1, 2), NON_SIMPLE);
        assert_eq!(s.flags(&[0, 1, 0, 2], &square.0, &square.1, 3), REPEATED_GRAIN | NON_SIMPLE);
        // the stamps of earlier walks do not leak into later ones
        assert_eq!(s.flags(&[0, 1, 2, 3], &square.0, &square.1, 4), 0);
    }

    /// The walk-order columns are the network's columns gathered through `he`.
    #[test]
    fn walk_columns_are_the_network_columns_in_walk_order() {
        let (net, faces) = traced_triangle();
        assert_eq!(faces.he.len(), net.half_edges());
        for (j, &e) in faces.he.iter().enumerate() {
            let e = e as usize;
            assert_eq!((faces.x[j], faces.y[j], faces.origin[j]), (net.px[e], net.py[e], net.from[e]));
        }
    }
}
