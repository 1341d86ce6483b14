//! Step 3 — the planar contact network.
//!
//! Vertices are the grains (index 0..n) and the four walls (n + w, w = 0 bottom, 1 right, 2 top,
//! 3 left). Every kept grain–grain or grain–wall contact is an undirected edge, stored as two
//! half-edges; the four walls are joined in a ring by four *corner edges* (bottom–right,
//! right–top, top–left, left–bottom) whose "contact point" is the box corner. The half-edges are
//! in CSR form, each vertex's list ordered counter-clockwise:
//!
//! * at a grain, by the angle of the contact point P seen from the grain's centre of mass
//!   (the edge runs centre → P → other centre, inside the two overlapping convex grains);
//! * at a wall, by the position of the contact point along the wall, as seen from the wall's
//!   outside: contracting the wall segment to a point keeps the embedding planar, and going
//!   counter-clockwise around the segment visits the corner at one end, the grains along the
//!   inner side (increasing P · (n_y, −n_x), n the outward normal), and the corner at the other.
//!
//! Face tracing (see [`crate::cells`]) uses [`Network::next_in_face`]: with the face on the left
//! of u→v, the next half-edge leaves v towards the neighbour just before u in v's
//! counter-clockwise order. Interior faces are then traced counter-clockwise.

use quadron::model::Wall;

use crate::load::{FrameView, WALLS};
use crate::union_find::UnionFind;

/// The contact graph in half-edge CSR form.
#[derive(Clone, Debug, Default)]
pub struct Network {
    /// Number of grain vertices n (wall w is vertex n + w).
    pub n: usize,
    /// CSR offsets, length n + 4 + 1: half-edges of vertex v are `off[v]..off[v+1]`.
    pub off: Vec<u32>,
    /// Origin and target vertex of each half-edge.
    pub from: Vec<u32>,
    pub to: Vec<u32>,
    /// The opposite half-edge.
    pub twin: Vec<u32>,
    /// The half-edge after each one on the face to its left ([`Network::next_in_face`]),
    /// precomputed in one pass with independent iterations, so that tracing a face follows one
    /// load per step instead of a chain of three.
    pub next: Vec<u32>,
    /// The edge's point \[m\]: the contact point, or the box corner for corner edges.
    pub px: Vec<f64>,
    pub py: Vec<f64>,
    /// Number of connected components of the vertices that have at least one edge (the wall
    /// ring is always one of them).
    pub components: usize,
    /// Per grain, a representative of its component in the grain–grain graph (the network
    /// without wall and corner edges); equal for two grains exactly when they are connected.
    pub grain_root: Vec<u32>,
}

/// A monotonic stand-in for `atan2(dy, dx)` in (−π, π] (range (−2, 2]), cheaper than atan2.
#[inline]
pub fn pseudo_angle(dx: f64, dy: f64) -> f64 {
    let s = dx.abs() + dy.abs();
    if s == 0.0 {
        return 0.0;
    }
    let p = dx / s;
    if dy < 0.0 {
        p - 1.0
    } else {
        1.0 - p
    }
}

/// Box corner between wall `w` and wall `w + 1` (mod 4) \[m\]: bottom–right, right–top, top–left,
/// left–bottom.
pub fn corner(bounds: [f64; 4], w: usize) -> [f64; 2] {
    let [l, r, b, t] = bounds;
    match w {
        0 => [r, b],
        1 => [r, t],
        2 => [l, t],
        _ => [l, b],
    }
}

impl Network {
    /// Build the network of the kept contacts (`active[k]`).
    ///
    /// Three passes: over the contacts (degrees, and the grain–grain unions of
    /// [`Network::components`]), over the contacts again (each half-edge's sort key, target
    /// and point into its vertex's slots), and over the sorted slots (the columns, the twins
    /// and the successors). The point and target travel in the slot, so the last pass reads the
    /// slots in order and gathers only each twin's position and its target's offsets.
    #[multiversion::multiversion(targets("x86_64+avx2+bmi1+bmi2+fma+lzcnt+popcnt+movbe+f16c"))]
    pub fn build(v: &FrameView, active: &[bool]) -> Network {
        let n = v.n;
        let nv = n + WALLS;
        let m = v.m();
        let (ci, cj, active) = (&v.ci[..m], &v.cj[..m], &active[..m]);
        let (cpx, cpy) = (&v.px[..m], &v.py[..m]);
        // degrees (in off[u + 1] first), grain–grain unions in contact order, wall contacts
        let mut off = vec![0u32; nv + 1];
        let mut uf = UnionFind::new(nv);
        let mut unions = 0usize;
        let mut wall_contacts = Vec::new();
        for k in 0..m {
            if active[k] {
                let (a, b) = (ci[k], cj[k]);
                off[a as usize + 1] += 1;
                off[b as usize + 1] += 1;
                if (b as usize) < n {
                    unions += uf.union(a, b) as usize;
                } else {
                    wall_contacts.push(k);
                }
            }
        }
        for w in 0..WALLS {
            off[n + w + 1] += 2;
        }
        for u in 0..nv {
            off[u + 1] += off[u];
        }
        let h = off[nv] as usize;
        // Raw half-edge ids: contact k → 2k (from i), 2k+1 (from j); corner c (wall c → c+1) →
        // 2m + 2c, reverse 2m + 2c + 1. Raw twin = raw ^ 1.
        // The slots are written into spare capacity (not zero-filled first: h × 24 bytes a frame):
        // vertex u's fill pointer runs from off[u] up, one slot per kept contact of u and per
        // corner edge at a wall, which is how its degree off[u + 1] − off[u] was counted.
        let mut slots: Vec<Slot> = Vec::with_capacity(h);
        let spare = &mut slots.spare_capacity_mut()[..h];
        let mut fill: Vec<u32> = off[..nv].to_vec();
        let dirs: [[f64; 2]; 4] = Wall::ALL.map(|w| {
            let nrm = w.normal();
            [nrm[1], -nrm[0]]
        });
        for k in 0..m {
            if !active[k] {
                continue;
            }
            let (a, b) = (ci[k] as usize, cj[k] as usize);
            let (x, y) = (cpx[k], cpy[k]);
            let p = [x as f64, y as f64];
            let c = v.centre(a);
            let fa = &mut fill[a];
            spare[*fa as usize].write(Slot { key: pseudo_angle(p[0] - c[0], p[1] - c[1]), raw: 2 * k as u32, to: b as u32, x, y });
            *fa += 1;
            let key = if b < n {
                let c = v.centre(b);
                pseudo_angle(p[0] - c[0], p[1] - c[1])
            } else {
                let d = dirs[b - n];
                p[0] * d[0] + p[1] * d[1]
            };
            let fb = &mut fill[b];
            spare[*fb as usize].write(Slot { key, raw: 2 * k as u32 + 1, to: a as u32, x, y });
            *fb += 1;
        }
        for w in 0..WALLS {
            let next = (w + 1) % WALLS;
            let raw = (2 * m + 2 * w) as u32;
            // corner edge w → next: at w it is the −dir end (key −inf); at next it is next's
            // corner towards next + 3 = w, the +dir end (key +inf). The point is set from the
            // bounds when the columns are written (a corner is not an f32 value).
            spare[fill[n + w] as usize].write(Slot { key: f64::NEG_INFINITY, raw, to: (n + next) as u32, x: 0.0, y: 0.0 });
            fill[n + w] += 1;
            spare[fill[n + next] as usize].write(Slot { key: f64::INFINITY, raw: raw + 1, to: (n + w) as u32, x: 0.0, y: 0.0 });
            fill[n + next] += 1;
        }
        // every vertex's range is full, so each of the h slots was written (once: the ranges
        // are disjoint and a pointer only moves up)
        assert!(fill.iter().zip(&off[1..]).all(|(f, end)| f == end), "a vertex's slots do not match its degree");
        // SAFETY: slots 0..h are initialised (the assert above), and h is the capacity.
        unsafe { slots.set_len(h) };
        // per raw id: its half-edge e and the one before e in its vertex's counter-clockwise
        // order (the last one for the first), side by side so that one load fetches both
        let mut pos = vec![[0u32; 2]; 2 * m + 2 * WALLS];
        let mut from = Vec::with_capacity(h);
        for u in 0..nv {
            let (lo, hi) = (off[u] as usize, off[u + 1] as usize);
            let s = &mut slots[lo..hi];
            if s.len() <= 8 {
                insertion_sort(s);
            } else {
                // ties (equal keys) in fill order, as the insertion sort leaves them
                s.sort_unstable_by(|x, y| x.key.total_cmp(&y.key).then(x.raw.cmp(&y.raw)));
            }
            let mut before = hi.wrapping_sub(1);
            for (e, sl) in (lo..hi).zip(s.iter()) {
                pos[sl.raw as usize] = [e as u32, before as u32];
                before = e;
            }
            from.extend(std::iter::repeat_n(u as u32, hi - lo));
        }
        // the columns in half-edge order e = 0, 1, … (vertex by vertex), in one pass over the
        // sorted slots (nothing zero-filled first); the successor of e = u→v (`next_in_face`)
        // is the half-edge just before the twin t = v→u in v's order, which `pos` holds beside
        // t: no lookup of `from` or of v's offsets
        let (mut to, mut twin, mut next) = (Vec::<u32>::with_capacity(h), Vec::<u32>::with_capacity(h), Vec::<u32>::with_capacity(h));
        let (mut px, mut py) = (Vec::<f64>::with_capacity(h), Vec::<f64>::with_capacity(h));
        {
            // written into the columns' spare capacity, zipped with the slots: one store per
            // value, not a push's capacity check and length update (15 % of this function's
            // time as pushes), nor an index check
            let (to_s, twin_s, next_s) = (&mut to.spare_capacity_mut()[..h], &mut twin.spare_capacity_mut()[..h], &mut next.spare_capacity_mut()[..h]);
            let (px_s, py_s) = (&mut px.spare_capacity_mut()[..h], &mut py.spare_capacity_mut()[..h]);
            // the zip below runs over all h slots (the SAFETY of `set_len` rests on it)
            assert_eq!(slots.len(), h);
            let outs = next_s.iter_mut().zip(to_s.iter_mut()).zip(twin_s.iter_mut()).zip(px_s.iter_mut()).zip(py_s.iter_mut());
            for (sl, ((((next_e, to_e), twin_e), px_e), py_e)) in slots.iter().zip(outs) {
                let [t, before_t] = pos[(sl.raw ^ 1) as usize];
                next_e.write(before_t);
                to_e.write(sl.to);
                twin_e.write(t);
                let (x, y) = if (sl.raw as usize) < 2 * m {
                    (sl.x as f64, sl.y as f64)
                } else {
                    let c = corner(v.bounds, (sl.raw as usize - 2 * m) / 2);
                    (c[0], c[1])
                };
                px_e.write(x);
                py_e.write(y);
            }
        }
        // SAFETY: `slots` has h entries (one per half-edge, `off[nv]`), so the loop above wrote
        // entries 0..h of all five columns, each once; their capacity is h.
        unsafe {
            to.set_len(h);
            twin.set_len(h);
            next.set_len(h);
            px.set_len(h);
            py.set_len(h);
        }
        // components: the grain–grain partition (`grain_root`), then the wall contacts and the
        // wall ring. Every successful union merges two components, so the network has
        // (vertices with an edge) − (unions) of them.
        let grain_root: Vec<u32> = (0..n as u32).map(|g| uf.find(g)).collect();
        for &k in &wall_contacts {
            unions += uf.union(ci[k], cj[k]) as usize;
        }
        for w in 0..WALLS - 1 {
            unions += uf.union((n + w) as u32, (n + w + 1) as u32) as usize;
        }
        let with_edge = off.windows(2).filter(|d| d[1] > d[0]).count();
        let components = with_edge - unions;
        Network { n, off, from, to, twin, next, px, py, components, grain_root }
    }

    /// Number of vertices (grains + 4 walls).
    pub fn vertices(&self) -> usize {
        self.off.len() - 1
    }

    /// Number of half-edges (twice the number of edges).
    pub fn half_edges(&self) -> usize {
        self.to.len()
    }

    /// Number of grain–wall edges: the walls' half-edges less their corner edges (two a wall).
    pub fn wall_contacts(&self) -> usize {
        self.half_edges() - self.off[self.n] as usize - 2 * WALLS
    }

    /// Number of grain–grain edges: the grains' half-edges are 2 E_gg + E_wall.
    pub fn grain_contacts(&self) -> usize {
        (self.off[self.n] as usize - self.wall_contacts()) / 2
    }

    /// Half-edges leaving vertex u, counter-clockwise.
    pub fn out(&self, u: usize) -> std::ops::Range<usize> {
        self.off[u] as usize..self.off[u + 1] as usize
    }

    /// True if vertex u is a wall.
    #[inline]
    pub fn is_wall(&self, u: u32) -> bool {
        u as usize >= self.n
    }

    /// The half-edge after `e` on the face to the left of `e` (what [`Network::next`] holds):
    /// for e = u→v it leaves v just before v→u in v's counter-clockwise order (the last one if
    /// v→u is v's first).
    #[inline]
    pub fn next_in_face(&self, e: usize) -> usize {
        let t = self.twin[e] as usize;
        let v = self.from[t] as usize;
        if t as u32 == self.off[v] {
            self.off[v + 1] as usize - 1
        } else {
            t - 1
        }
    }
}

/// A half-edge while its vertex's list is sorted: the sort key (pseudo-angle, or position
/// along a wall), the raw id (see `Network::build`), the target vertex and the contact point as
/// recorded (f32, m).
#[derive(Clone, Copy, Debug, Default)]
struct Slot {
    key: f64,
    raw: u32,
    to: u32,
    x: f32,
    y: f32,
}

fn insertion_sort(s: &mut [Slot]) {
    for a in 1..s.len() {
        let x = s[a];
        let mut b = a;
        while b > 0 && s[b - 1].key > x.key {
            s[b] = s[b - 1];
            b -= 1;
        }
        s[b] = x;
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn pseudo_angle_is_monotonic(a in -3.14159f64..3.14159, b in -3.14159f64..3.14159) {
            let (pa, pb) = (pseudo_angle(a.cos(), a.sin()), pseudo_angle(b.cos(), b.sin()));
            if a < b - 1e-9 { prop_assert!(pa < pb); }
            if b < a - 1e-9 { prop_assert!(pb < pa); }
        }
    }

    /// Three grains in a triangle, grain 0 also on the floor: four contacts, one of them
    /// with the bottom wall (shared with the face tests in `cells`).
    pub(crate) fn triangle_on_floor() -> quadron::model::Frame {
        use quadron::model::{Frame, WALL_BOTTOM};
        let mut f = Frame::default();
        f.particles.id = vec![0, 1, 2];
        f.particles.x = vec![0.0, 2.0, 1.0];
        f.particles.y = vec![1.0, 1.0, 2.7];
        f.particles.radius = vec![1.0; 3];
        f.walls.left = -2.0;
        f.walls.right = 4.0;
        f.walls.bottom = 0.0;
        f.walls.top = 5.0;
        let c = &mut f.contacts;
        c.i = vec![0, 0, 0, 1];
        c.j = vec![1, 2, WALL_BOTTOM, 2];
        c.x = vec![1.0, 0.5, 0.0, 1.5];
        c.y = vec![1.0, 1.85, 0.0, 1.85];
        c.nx = vec![1.0, 0.5, 0.0, -0.5];
        c.ny = vec![0.0, 0.85, -1.0, 0.85];
        c.normal_force = vec![1.0; 4];
        c.tangential_force = vec![0.0; 4];
        f
    }

    #[test]
    fn twins_and_rotation() {
        let f = triangle_on_floor();
        let v = FrameView::new(&f).unwrap();
        let net = Network::build(&v, &[true; 4]);
        assert_eq!(net.half_edges(), 2 * 4 + 8);
        for e in 0..net.half_edges() {
            let t = net.twin[e] as usize;
            assert_eq!(net.twin[t] as usize, e);
            assert_eq!(net.from[t], net.to[e]);
            assert_eq!(net.next[e] as usize, net.next_in_face(e));
        }
        // Grain 0: contacts at angles 0 (to 1), ~60° (to 2), −90° (floor) → floor, 1, 2.
        let order: Vec<u32> = net.out(0).map(|e| net.to[e]).collect();
        assert_eq!(order, vec![3, 1, 2]);
        assert_eq!(net.components, 1);
    }
}
