//! Broad phase: a Verlet neighbour list built from a cell list, kept while no grain has moved
//! more than half the skin.
//!
//! A pair (i < j) is a candidate when |c_i − c_j| < r_i + r_j + s (circumcircles within the skin
//! s). Between rebuilds every grain moves less than s/2, so a pair not on the list cannot touch.
//! The list is sorted by (i, j); each entry carries the contact history (Cundall–Strack spring,
//! previous overlap area), which a rebuild carries over by merging the old and new sorted lists.
//! A CSR incidence table (grain → its pair entries, in list order) and the start of each grain's
//! run of pairs as i let the force loop cut the list by grains (see [`super::step`]).

use super::grains::Grains;
use crate::geometry::overlap::NearestHints;
use crate::geometry::topology::Topology;

/// One candidate pair: history, and the contact of the last evaluated step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairSlot {
    pub i: u32,
    pub j: u32,
    /// Cundall–Strack spring F_T(t−Δt) \[N\] along t (0 when not in contact).
    pub ft: f64,
    /// Overlap area at the previous step \[m²\]; 0 for a new contact, < 0 for "unknown" (the first
    /// evaluation after construction, which then uses Ȧ = 0).
    pub a_prev: f64,
    /// Force point P \[m\], unit normal n (i → j), F_N \[N\], overlap area A \[m²\].
    pub p: [f64; 2],
    pub n: [f64; 2],
    pub fnorm: f64,
    pub area: f64,
    /// Coulomb cap reached in the last step.
    pub sliding: bool,
    /// In contact (A > 0) in the last step.
    pub active: bool,
    /// Certificate ([`super::pairs`]). For a pair apart: it is known to stay apart, with
    /// nothing to evaluate, while T_i + T_j < `clear_until`, T being the grains' path-length
    /// bounds [`NeighborList::travel`] \[m\]. For a pair in contact: its `topology` holds while
    /// j's placement seen from i has moved its points by less than `clear_until` \[m\] from
    /// `anchor`. 0 (none) when none; reset at every rebuild.
    pub clear_until: f64,
    /// For a contact with a topology certificate: j's placement seen from i when it was
    /// certified, R(−θ_i)(c_j − c_i) \[m\] and θ_j − θ_i \[rad\].
    pub anchor: [f64; 3],
    /// Where the chain selection of the next evaluation starts (the vertices found by the last
    /// one; a speed-up only, see [`crate::geometry::overlap::NearestHints`]).
    pub hints: NearestHints,
    /// The edge cycle of the overlap found by the last clipping (for polygons of at most
    /// [`crate::geometry::topology::MAX_HELD_SIDES`] sides; see [`crate::geometry::topology`]).
    /// While the pair is in contact and its certificate (`clear_until`, `anchor`) holds, the
    /// overlap is computed from it instead of clipped.
    pub topology: Topology,
}

/// Verlet list, CSR incidence and the cell-list scratch.
#[derive(Clone, Debug, Default)]
pub struct NeighborList {
    pub pairs: Vec<PairSlot>,
    /// Pairs of grain g as their i: `pairs[i_start[g]..i_start[g + 1]]` (the list is sorted by
    /// i), length n + 1.
    pub i_start: Vec<u32>,
    /// Per grain g, the smallest i of the pairs (i, g), g as their j (`u32::MAX` if none): with
    /// step threads, a thread owning grains a.. needs the pairs (i < a, g) of its grains as
    /// ghosts (see [`super::step`]), and this tells which grains have any.
    pub lowest: Vec<u32>,
    /// Pair entries of grain g: `adj[adj_start[g]..adj_start[g + 1]]`, each `pair << 1 | role`
    /// with role 0 if g is the pair's i, 1 if it is j.
    pub adj_start: Vec<u32>,
    pub adj: Vec<u32>,
    /// Positions at the last rebuild.
    pub ref_pos: Vec<[f64; 2]>,
    /// Per grain, an upper bound T \[m\] on how far any point of the grain has moved since the
    /// last rebuild (Σ over steps of (|v_x| + |v_y| + r|ω|)·Δt plus a rounding allowance; see
    /// the drift in [`super::step`]). Zero after a rebuild, with all pair certificates.
    pub travel: Vec<f64>,
    /// Skin s \[m\].
    pub skin: f64,
    /// Number of rebuilds so far.
    pub rebuilds: u64,
    old: Vec<PairSlot>,
    cell_start: Vec<u32>,
    cell_items: Vec<u32>,
    cand: Vec<u32>,
}

impl NeighborList {
    /// Empty list with skin `skin`.
    pub fn new(skin: f64) -> NeighborList {
        NeighborList {
            skin,
            ..Default::default()
        }
    }

    /// Rebuild from the current positions, carrying over the history of surviving pairs.
    pub fn rebuild(&mut self, g: &Grains) {
        let n = g.len();
        self.rebuilds += 1;
        std::mem::swap(&mut self.pairs, &mut self.old);
        self.pairs.clear();
        self.ref_pos.clear();
        self.ref_pos.extend(g.pos.iter().map(|p| [p[0], p[1]]));
        self.travel.clear();
        self.travel.resize(n, 0.0);
        if n == 0 {
            self.adj_start = vec![0];
            self.adj.clear();
            self.i_start = vec![0];
            self.lowest.clear();
            return;
        }
        let rmax = g.max_radius();
        let (mut x0, mut y0, mut x1, mut y1) = (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        );
        for p in &g.pos {
            x0 = x0.min(p[0]);
            y0 = y0.min(p[1]);
            x1 = x1.max(p[0]);
            y1 = y1.max(p[1]);
        }
        let mut h = 2.0 * rmax + self.skin;
        // keep the grid at most ~4 cells per grain even if grains spread out
        while ((x1 - x0) / h + 1.0) * ((y1 - y0) / h + 1.0) > 4.0 * n as f64 + 16.0 {
            h *= 2.0;
        }
        let nx = ((x1 - x0) / h) as usize + 1;
        let ny = ((y1 - y0) / h) as usize + 1;
        let cell_of = |p: &[f64; 4]| {
            let cx = (((p[0] - x0) / h) as usize).min(nx - 1);
            let cy = (((p[1] - y0) / h) as usize).min(ny - 1);
            cy * nx + cx
        };
        // counting sort of the grains into cells
        self.cell_start.clear();
        self.cell_start.resize(nx * ny + 1, 0);
        for p in &g.pos {
            self.cell_start[cell_of(p) + 1] += 1;
        }
        for c in 0..nx * ny {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.cell_items.clear();
        self.cell_items.resize(n, 0);
        let mut fill = self.cell_start.clone();
        for (k, p) in g.pos.iter().enumerate() {
            let c = cell_of(p);
            self.cell_items[fill[c] as usize] = k as u32;
            fill[c] += 1;
        }
        // candidates of each grain i, j > i, sorted by j
        let mut old_at = 0usize;
        for i in 0..n {
            let pi = g.pos[i];
            let c = cell_of(&pi);
            let (cx, cy) = (c % nx, c / nx);
            self.cand.clear();
            for yy in cy.saturating_sub(1)..=(cy + 1).min(ny - 1) {
                for xx in cx.saturating_sub(1)..=(cx + 1).min(nx - 1) {
                    let cc = yy * nx + xx;
                    for &j in &self.cell_items
                        [self.cell_start[cc] as usize..self.cell_start[cc + 1] as usize]
                    {
                        if (j as usize) <= i {
                            continue;
                        }
                        let pj = g.pos[j as usize];
                        let (dx, dy) = (pj[0] - pi[0], pj[1] - pi[1]);
                        let cut = g.radius[i] + g.radius[j as usize] + self.skin;
                        if dx * dx + dy * dy < cut * cut {
                            self.cand.push(j);
                        }
                    }
                }
            }
            self.cand.sort_unstable();
            for &j in &self.cand {
                let key = ((i as u64) << 32) | j as u64;
                while old_at < self.old.len() && {
                    let o = &self.old[old_at];
                    (((o.i as u64) << 32) | o.j as u64) < key
                } {
                    old_at += 1;
                }
                let slot = match self.old.get(old_at) {
                    // the history carries over; the certificate does not (T restarts at 0)
                    Some(o) if o.i as usize == i && o.j == j => PairSlot {
                        clear_until: 0.0,
                        ..*o
                    },
                    _ => PairSlot {
                        i: i as u32,
                        j,
                        ..Default::default()
                    },
                };
                self.pairs.push(slot);
            }
        }
        self.i_start.clear();
        self.i_start.resize(n + 1, 0);
        self.lowest.clear();
        self.lowest.resize(n, u32::MAX);
        for p in &self.pairs {
            self.i_start[p.i as usize + 1] += 1;
            let low = &mut self.lowest[p.j as usize];
            *low = (*low).min(p.i);
        }
        for k in 0..n {
            self.i_start[k + 1] += self.i_start[k];
        }
        // CSR incidence in list order
        self.adj_start.clear();
        self.adj_start.resize(n + 1, 0);
        for p in &self.pairs {
            self.adj_start[p.i as usize + 1] += 1;
            self.adj_start[p.j as usize + 1] += 1;
        }
        for k in 0..n {
            self.adj_start[k + 1] += self.adj_start[k];
        }
        self.adj.clear();
        self.adj.resize(2 * self.pairs.len(), 0);
        let mut fill: Vec<u32> = self.adj_start[..n].to_vec();
        for (k, p) in self.pairs.iter().enumerate() {
            let (i, j) = (p.i as usize, p.j as usize);
            self.adj[fill[i] as usize] = (k as u32) << 1;
            fill[i] += 1;
            self.adj[fill[j] as usize] = ((k as u32) << 1) | 1;
            fill[j] += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::config::{GrainInit, MaterialParams};

    #[test]
    fn list_matches_brute_force_and_keeps_history() {
        let mut init = Vec::new();
        let mut s = 12345u64;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..400 {
            init.push(GrainInit {
                sides: 6,
                radius: 0.002 + 0.003 * rnd(),
                x: 0.2 * rnd(),
                y: 0.1 * rnd(),
                angle: 0.0,
            });
        }
        let mut g = Grains::new(&init, &MaterialParams::default());
        let mut nl = NeighborList::new(0.001);
        nl.rebuild(&g);
        let mut brute = Vec::new();
        for i in 0..g.len() {
            for j in i + 1..g.len() {
                let (dx, dy) = (g.pos[j][0] - g.pos[i][0], g.pos[j][1] - g.pos[i][1]);
                let cut = g.radius[i] + g.radius[j] + 0.001;
                if dx * dx + dy * dy < cut * cut {
                    brute.push((i as u32, j as u32));
                }
            }
        }
        let got: Vec<_> = nl.pairs.iter().map(|p| (p.i, p.j)).collect();
        assert_eq!(got, brute);
        // history survives a rebuild
        nl.pairs[3].ft = 42.0;
        let key = (nl.pairs[3].i, nl.pairs[3].j);
        g.pos[0][0] += 1e-5;
        nl.rebuild(&g);
        let p = nl.pairs.iter().find(|p| (p.i, p.j) == key).unwrap();
        assert_eq!(p.ft, 42.0);
        // CSR covers each pair twice
        assert_eq!(nl.adj.len(), 2 * nl.pairs.len());
        for g_id in 0..g.len() {
            for &e in &nl.adj[nl.adj_start[g_id] as usize..nl.adj_start[g_id + 1] as usize] {
                let p = &nl.pairs[(e >> 1) as usize];
                let who = if e & 1 == 0 { p.i } else { p.j };
                assert_eq!(who as usize, g_id);
            }
            // the pairs (i, g) come first in g's entries, by ascending i (the ghosts of the
            // force loop are read off them), the first with the smallest i, `lowest`
            let entries = &nl.adj[nl.adj_start[g_id] as usize..nl.adj_start[g_id + 1] as usize];
            let as_j: Vec<u32> = entries.iter().take_while(|&&e| e & 1 == 1).map(|&e| nl.pairs[(e >> 1) as usize].i).collect();
            assert!(entries[as_j.len()..].iter().all(|&e| e & 1 == 0));
            assert!(as_j.windows(2).all(|w| w[0] < w[1]));
            assert_eq!(nl.lowest[g_id], as_j.first().copied().unwrap_or(u32::MAX));
            // the pairs of g as i
            let own = &nl.pairs[nl.i_start[g_id] as usize..nl.i_start[g_id + 1] as usize];
            assert!(own.iter().all(|p| p.i as usize == g_id));
            assert_eq!(own.len(), entries.len() - as_j.len());
        }
        assert_eq!(nl.i_start[g.len()] as usize, nl.pairs.len());
    }
}
