//! Time integration (velocity Verlet) and the parallel, deterministic force loop.
//!
//! One step of Δt, for every grain (x, θ positions; v, ω velocities; a = F/m, α = τ/I):
//!
//! 1. walls: velocities from their controls (servo on the last forces), positions += v Δt;
//! 2. half kick and drift: v ← v + a Δt/2, x ← x + v Δt, θ ← θ + ω Δt;
//! 3. broad phase: rebuild the Verlet list if a grain moved more than skin/2 since the last one;
//! 4. pair forces F(x(t+Δt), v(t+Δt/2)), each added to its two grains' sums in list order;
//! 5. per grain: the wall contacts and gravity, a ← F/m, and the second half kick
//!    v ← v + a Δt/2.
//!
//! Steps 4 and 5 are one loop over blocks of [`GRAIN_CHUNK`] grains (`compute_forces`): a
//! block's pairs as i (the list is sorted by i), then its grains, whose pairs have all been
//! added by then (a later block's pairs (i, j > i) touch only later blocks). The second kick
//! writes v(t+Δt) to a column of its own while the pairs read v(t+Δt/2), swapped in after the
//! loop, so no grain's velocity changes while another block's pair may still read it.
//!
//! With step threads, thread t owns a range of grain blocks and the pairs with i among them, and
//! adds to its own grains' sums only. A pair (i, j) with i before t's range and j in it is
//! evaluated by both threads: by the owner of i, on the list's slot, and by t, on a copy taken
//! in the kick–drift loop, which writes no slot (a *ghost*, evaluated first: in list order a grain's pairs (i, j) with the
//! smallest i come first). Both evaluations start from the same slot and see the same grains, so
//! they give the same force to the bit, and the copy is dropped. Each grain's sum thus adds the
//! same terms in the same order as on one thread, and no thread waits for another within the
//! loop, nor stores a pair force for another thread to read back. The ghosts are the pairs
//! across the cut between two ranges: a few per cent of the list, since the grains are numbered
//! row by row from the floor up (`protocol::generate`) and keep roughly that order.
//!
//! Velocity Verlet is symplectic and time reversible for conservative forces: with γ = 0 and
//! μ = 0 the energy error stays bounded (O(Δt²), no drift; tested in `engine_collision`). The
//! velocity-dependent forces (damping, Cundall–Strack) use the half-step velocity v(t+Δt/2), at
//! which Ȧ = (A(t+Δt) − A(t))/Δt is the matching central difference.
//!
//! Determinism: the per-grain sums run over a fixed order (a grain's pairs in list order),
//! the reductions over grains (wall forces, [`walls::wall_sums`]) run over fixed blocks of
//! [`walls::GRAIN_BLOCK`] grains summed in block order after the loops, and the per-block
//! partials are maxima and flags, so the result is bit-identical for any thread count and any
//! cut of the work ([`spans`]).
//!
//! A step has two parallel loops (kick–drift, forces), run on the world's
//! [`Team`](super::team::Team) of step threads, which stay awake between them (a general pool
//! puts its idle workers to sleep and wakes them at every loop). Until session 13 the pairs and
//! the grains were two loops, the pair loop storing every force for a gather loop to read back
//! grain by grain: one loop, one wait and ≈ 25 µs per step more on two threads (session 9's
//! timers: gather 36 µs per thread against 25 µs for the whole gather on one thread).

use super::pairs::compute_pair_certified;
use super::spans;
use super::walls::{self, wall_contact};
use super::neighbors::PairSlot;
use super::{BlockPartial, Instability, SimError, World};
use crate::geometry::angle::wrap_angle;
use crate::geometry::Scratch;
use std::cell::RefCell;

/// Grains per block in the kick–drift and force loops (the unit of the threads' ranges, and in
/// the kick–drift loop of the work they take from each other, see
/// [`Team::for_each_owned`](super::team::Team::for_each_owned); it fixes no result).
pub const GRAIN_CHUNK: usize = 64;

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

impl World {
    /// Advance by one Δt. On an instability (non-finite values, an overlap above
    /// [`super::StabilityLimits::max_overlap_fraction`], a grain moving more than
    /// [`super::StabilityLimits::max_step_fraction`] of its radius per step) it returns
    /// [`SimError::Unstable`] naming the grains and the time; the state is then not usable.
    pub fn step(&mut self) -> Result<(), SimError> {
        let dt = self.dt;
        self.walls.advance(dt, &self.servo);
        if let Some(team) = &self.team {
            // this step's ranges of grain blocks, by the last force loop's times
            self.cuts = spans::sticky_cuts(&self.grain_partials, team.threads(), &self.cuts);
        }
        let (max_disp2, bad) = self.kick_drift();
        self.time += dt;
        self.steps += 1;
        if bad {
            return Err(self.unstable(Instability::NonFinite));
        }
        let half = 0.5 * self.nl.skin;
        if max_disp2 > half * half {
            self.rebuild_neighbors();
        }
        self.compute_forces(dt);
        self.check()
    }

    /// Advance by `steps` steps, as `steps` calls of [`World::step`] do (same results to the
    /// bit), stopping at the first error.
    pub fn run_steps(&mut self, steps: usize) -> Result<(), SimError> {
        (0..steps).try_for_each(|_| self.step())
    }
    /// Steps 2 of the module docs; returns the largest squared displacement since the last
    /// rebuild and whether a non-finite value appeared.
    fn kick_drift(&mut self) -> (f64, bool) {
        if self.team.is_some() {
            self.collect_ghost_ids();
        }
        let dt = self.dt;
        let h = 0.5 * dt;
        let g = &mut self.grains;
        let refp = &self.nl.ref_pos;
        let radius = &g.radius;
        // the columns of a span of grains and its partial
        type Drift<'a> = (
            (
                ((&'a mut [[f64; 4]], &'a mut [f64]), &'a mut [[f64; 3]]),
                &'a [[f64; 3]],
            ),
            ((&'a [[f64; 2]], &'a mut BlockPartial), (&'a mut [f64], &'a [f64])),
        );
        let work = |((((pos, th), vel), acc), ((rp, part), (travel, rad))): Drift<'_>| {
            let mut md: f64 = 0.0;
            let mut bad = false;
            for k in 0..pos.len() {
                let v = &mut vel[k];
                let a = acc[k];
                v[0] += a[0] * h;
                v[1] += a[1] * h;
                v[2] += a[2] * h;
                let p = &mut pos[k];
                p[0] += v[0] * dt;
                p[1] += v[1] * dt;
                let dth = v[2] * dt;
                let t = wrap_angle(th[k] + dth);
                th[k] = t;
                if dth.abs() < 1e-2 {
                    // rotate (cos θ, sin θ) by Δθ: Taylor series, error < Δθ⁷/5040 ≈ 2e-18;
                    // refreshed from θ at every neighbour-list rebuild
                    let q = dth * dth;
                    let cd = 1.0 - q * (0.5 - q * (1.0 / 24.0 - q / 720.0));
                    let sd = dth * (1.0 - q * (1.0 / 6.0 - q * (1.0 / 120.0 - q / 5040.0)));
                    let (c0, s0) = (p[2], p[3]);
                    p[2] = c0 * cd - s0 * sd;
                    p[3] = s0 * cd + c0 * sd;
                } else {
                    let (s, c) = t.sin_cos();
                    p[2] = c;
                    p[3] = s;
                }
                // bound on the motion of any point of the grain in this step (for the pair
                // certificates, see `pairs::compute_pair_certified`): the centre moves by
                // (v_x, v_y)·Δt, a point at distance ≤ r from it turns by r·|Δθ|; the last term
                // (≈ 4.5 ulp) covers the rounding of the position update and of the rotated
                // frame (cos θ, sin θ)
                let r = rad[k];
                travel[k] += (v[0].abs() + v[1].abs()) * dt
                    + r * dth.abs()
                    + 1e-15 * (p[0].abs() + p[1].abs() + r);
                let (dx, dy) = (p[0] - rp[k][0], p[1] - rp[k][1]);
                let d2 = dx * dx + dy * dy;
                bad |= !d2.is_finite() || !t.is_finite();
                md = md.max(d2);
            }
            part.max_disp2 = md;
            part.bad = bad;
        };
        let parts = &mut self.grain_partials;
        let travel = &mut self.nl.travel;
        let pairs = &self.nl.pairs;
        match &self.team {
            Some(team) => {
                // blocks of grains, each thread owning the blocks of its range in the force loop
                // (`World::cuts`), and before them its ghosts to copy for that loop
                let cuts = &self.cuts;
                let gb = GRAIN_CHUNK;
                let mut blocks = g
                    .pos
                    .chunks_mut(gb)
                    .zip(g.theta.chunks_mut(gb))
                    .zip(g.vel.chunks_mut(gb))
                    .zip(g.acc.chunks(gb))
                    .zip(
                        refp.chunks(gb)
                            .zip(parts.iter_mut())
                            .zip(travel.chunks_mut(gb).zip(radius.chunks(gb))),
                    );
                let mut items: Vec<DriftItem<'_, Drift<'_>>> = Vec::with_capacity(cuts[cuts.len() - 1] + cuts.len());
                let mut item_cuts = Vec::with_capacity(cuts.len());
                let copies = self.ghosts.iter_mut().zip(&self.ghost_ids);
                for (t, (copy, ids)) in copies.enumerate() {
                    item_cuts.push(items.len());
                    if ids.is_empty() {
                        copy.clear();
                    } else {
                        items.push(DriftItem::Ghosts(copy, ids));
                    }
                    items.extend(blocks.by_ref().take(cuts[t + 1] - cuts[t]).map(DriftItem::Block));
                }
                item_cuts.push(items.len());
                team.for_each_owned(items, &item_cuts, |item| match item {
                    DriftItem::Block(b) => work(b),
                    DriftItem::Ghosts(copy, ids) => copy_ghosts(copy, ids, pairs),
                });
                self.ghosts_copied = true;
            }
            None => work((
                (((&mut g.pos[..], &mut g.theta[..]), &mut g.vel[..]), &g.acc[..]),
                ((&refp[..], &mut parts[0]), (&mut travel[..], &radius[..])),
            )),
        }
        let mut md: f64 = 0.0;
        let mut bad = false;
        for p in &self.grain_partials {
            md = md.max(p.max_disp2);
            bad |= p.bad;
        }
        (md, bad)
    }

    /// Steps 4–5 of the module docs with step size `dt` (0 at construction: forces only).
    pub(super) fn compute_forces(&mut self, dt: f64) {
        let h = 0.5 * dt;
        let params = self.params;
        let n = self.grains.len();
        let gb = GRAIN_CHUNK;
        let threads = self.team.as_ref().map_or(1, |t| t.threads());
        // the ghosts, if this step's kick–drift loop has not copied them for this list (a
        // rebuild in between) or there was none (forces only)
        if threads > 1 && !(self.ghosts_copied && self.ghost_ids_current()) {
            self.collect_ghost_ids();
            for (copy, ids) in self.ghosts.iter_mut().zip(&self.ghost_ids) {
                copy_ghosts(copy, ids, &self.nl.pairs);
            }
        }
        self.ghosts_copied = false;
        // thread t owns the grains of blocks cuts[t]..cuts[t + 1] (`World::cuts`; [0, blocks] on
        // one thread), and the pairs with i among them
        let cuts = &self.cuts;
        let grain_cuts: Vec<usize> = cuts.iter().map(|&c| (c * gb).min(n)).collect();
        let pair_cuts: Vec<usize> = grain_cuts.iter().map(|&g| self.nl.i_start[g] as usize).collect();
        let offsets = [
            self.walls.offset(0),
            self.walls.offset(1),
            self.walls.offset(2),
            self.walls.offset(3),
        ];
        let gravity = self.gravity;
        // |v|·Δt > f·r ⇔ |v|²·Δt² > f²·r²: no square root or division per grain
        let (dt2, step_limit2) = (dt * dt, self.limits.max_step_fraction * self.limits.max_step_fraction);
        let timed = threads > 1;
        // the accelerations are written in place, every grain's (the pairs do not read them):
        // out of `grains` for the loop, which reads the rest of it
        let mut acc_out = std::mem::take(&mut self.grains.acc);
        let g = &self.grains;
        let travel = &self.nl.travel;
        let i_start = &self.nl.i_start;
        let work = |sp: Span<'_>| {
            SCRATCH.with(|s| {
                let s = &mut *s.borrow_mut();
                let first = sp.first;
                let end = first + sp.sums.len();
                let p0 = i_start[first] as usize;
                sp.sums.fill([0.0; 3]);
                // the time of each block, for the next step's cut (see `spans::sticky_cuts`),
                // read once between blocks; the first block's includes the ghosts
                let mut clock = timed.then(std::time::Instant::now);
                // the ghosts first: for each grain of the span, its pairs (i, g) with i before
                // the span come first in list order
                for slot in sp.ghosts.iter_mut() {
                    let mut f = [0.0; 4];
                    compute_pair_certified(slot, &mut f, g, travel, &params, dt, s);
                    if slot.active {
                        add_as_j(&mut sp.sums[slot.j as usize - first], &f);
                    }
                }
                for (b, (part, touching)) in sp.blocks.clone().zip(sp.parts.iter_mut().zip(sp.touching.iter_mut())) {
                    let (g0, g1) = (b * gb, ((b + 1) * gb).min(n));
                    let mut out = BlockPartial::default();
                    // 4. the pairs of the block's grains as i, in list order: −1·F and τ_i to
                    // grain i, +1·F and τ_j to grain j (if it is the span's; a later span has
                    // the pair as a ghost). Pairs found apart add nothing (their force is zero).
                    for slot in &mut sp.pairs[i_start[g0] as usize - p0..i_start[g1] as usize - p0] {
                        let mut f = [0.0; 4];
                        out.max_overlap = out.max_overlap.max(compute_pair_certified(slot, &mut f, g, travel, &params, dt, s));
                        if slot.active {
                            add_as_i(&mut sp.sums[slot.i as usize - first], &f);
                            let j = slot.j as usize;
                            if j < end {
                                add_as_j(&mut sp.sums[j - first], &f);
                            }
                        }
                    }
                    // 5. the block's grains, whose pairs have all been added (a later block's
                    // pairs have i, j > i in later blocks)
                    touching.clear();
                    let own = g0 - first..g1 - first;
                    let columns = sp.sums[own.clone()].iter().zip(&mut sp.vel[own.clone()]).zip(&mut sp.acc[own.clone()]);
                    let walls_of = sp.ws[own.clone()].iter_mut().zip(&mut sp.held[own]);
                    for (gi, (((sum, vel), acc), (ws, held))) in (g0..g1).zip(columns.zip(walls_of)) {
                        let [mut fx, mut fy, mut tq] = *sum;
                        let pos = g.pos[gi];
                        let r = g.radius[gi];
                        let unit = &g.shapes[g.shape[gi] as usize];
                        let m = g.mass[gi];
                        // the half-step velocity
                        let vh = g.vel[gi];
                        // the grain's reach past each wall line (> 0: it may touch that wall);
                        // most grains touch none and hold no wall history, and skip the walls on
                        // one test
                        let reach = |w: usize| {
                            let (nw, _) = walls::normal(w);
                            pos[0] * nw[0] + pos[1] * nw[1] - offsets[w] + r
                        };
                        // (a NaN reach, which `max` would drop, keeps the walls: `<=` is false
                        // for it)
                        let far = (reach(0) <= 0.0) & (reach(1) <= 0.0) & (reach(2) <= 0.0) & (reach(3) <= 0.0);
                        let mut touches = false;
                        for w in 0..if far && *held == 0 { 0 } else { 4 } {
                            let slot = &mut ws[w];
                            let bit = 1u8 << w;
                            if reach(w) <= 0.0 {
                                // only a slot that may hold something is touched (see `wall_held`)
                                if *held & bit != 0 {
                                    *slot = walls::WallSlot::default();
                                    *held &= !bit;
                                }
                                continue;
                            }
                            *held |= bit;
                            let (f, t) =
                                wall_contact(slot, w, offsets[w], unit, pos, vh, g.theta[gi], r, m, &params, dt);
                            if slot.area > 0.0 {
                                fx += f[0];
                                fy += f[1];
                                tq += t;
                                out.max_overlap = out.max_overlap.max(slot.area / g.area[gi]);
                                touches = true;
                            }
                        }
                        if touches {
                            touching.push(gi as u32);
                        }
                        fy -= m * gravity;
                        let a = [fx * g.inv_mass[gi], fy * g.inv_mass[gi], tq * g.inv_inertia[gi]];
                        *acc = a;
                        let v = [vh[0] + a[0] * h, vh[1] + a[1] * h, vh[2] + a[2] * h];
                        *vel = v;
                        let speed2 = v[0] * v[0] + v[1] * v[1];
                        // the sum is finite only if every term is (or it overflows, at |a| ~ 1e308)
                        out.bad |= !(speed2 + v[2] + a[0] + a[1] + a[2]).is_finite();
                        out.runaway |= speed2 * dt2 > step_limit2 * (r * r);
                    }
                    out.cost = 1;
                    if let Some(t0) = clock {
                        let now = std::time::Instant::now();
                        out.cost = ((now - t0).as_nanos() as u32).max(1);
                        clock = Some(now);
                    }
                    *part = out;
                }
            })
        };
        let mut ghosts = self.ghosts.iter_mut();
        let mut pairs = split_at_bounds(&mut self.nl.pairs, &pair_cuts).into_iter();
        let mut sums = split_at_bounds(&mut self.pair_sums, &grain_cuts).into_iter();
        let mut vel = split_at_bounds(&mut self.vel_next, &grain_cuts).into_iter();
        let mut acc = split_at_bounds(&mut acc_out, &grain_cuts).into_iter();
        let mut ws = split_at_bounds(&mut self.wall_slots, &grain_cuts).into_iter();
        let mut held = split_at_bounds(&mut self.wall_held, &grain_cuts).into_iter();
        let mut parts = split_at_bounds(&mut self.grain_partials, cuts).into_iter();
        let mut touching = split_at_bounds(&mut self.wall_touching, cuts).into_iter();
        let mut spans = Vec::with_capacity(threads);
        for t in 0..threads {
            // (every iterator has one piece per thread)
            let mut next = || {
                Some(Span {
                    first: grain_cuts[t],
                    blocks: cuts[t]..cuts[t + 1],
                    ghosts: ghosts.next()?,
                    pairs: pairs.next()?,
                    sums: sums.next()?,
                    vel: vel.next()?,
                    acc: acc.next()?,
                    ws: ws.next()?,
                    held: held.next()?,
                    parts: parts.next()?,
                    touching: touching.next()?,
                })
            };
            spans.extend(next());
        }
        match &self.team {
            Some(team) => {
                let owners: Vec<usize> = (0..=threads).collect();
                team.for_each_owned(spans, &owners, work)
            }
            None => spans.into_iter().for_each(work),
        }
        std::mem::swap(&mut self.grains.vel, &mut self.vel_next);
        self.grains.acc = acc_out;
        let (force, stiff, count) = walls::wall_sums(&self.wall_slots, self.wall_touching.iter().flatten());
        self.walls.force = force;
        self.walls.stiffness = stiff;
        self.walls.contacts = count;
    }
}

impl World {
    /// Whether `ghost_ids` were collected for this list and these cuts.
    fn ghost_ids_current(&self) -> bool {
        self.ghost_ids_for.as_ref().is_some_and(|(r, c)| *r == self.nl.rebuilds && *c == self.cuts)
    }

    /// The ghosts of each step thread t for this step's cuts: the pairs (i, g) with g among t's
    /// grains and i before them, grain by grain in list order (a grain's entries in `adj` start
    /// with its pairs as j, by ascending i). Collected again only when the list or the cuts
    /// changed: the pairs across a cut are read from the slots the other thread writes.
    fn collect_ghost_ids(&mut self) {
        if self.ghost_ids_current() {
            return;
        }
        let n = self.grains.len();
        let nl = &self.nl;
        for (t, ids) in self.ghost_ids.iter_mut().enumerate().skip(1) {
            ids.clear();
            let a = (self.cuts[t] * GRAIN_CHUNK).min(n);
            let b = (self.cuts[t + 1] * GRAIN_CHUNK).min(n);
            for g in a..b {
                if nl.lowest[g] as usize >= a {
                    continue;
                }
                for &e in &nl.adj[nl.adj_start[g] as usize..nl.adj_start[g + 1] as usize] {
                    let p = e >> 1;
                    if e & 1 == 0 || nl.pairs[p as usize].i as usize >= a {
                        break;
                    }
                    ids.push(p);
                }
            }
        }
        self.ghost_ids_for = Some((self.nl.rebuilds, self.cuts.clone()));
    }
}

/// An item of the kick–drift loop with step threads: a block of grains, or a thread's ghosts
/// to copy for the force loop (the slots are not written in this loop).
enum DriftItem<'a, B> {
    Block(B),
    Ghosts(&'a mut Vec<PairSlot>, &'a [u32]),
}

/// One step thread's share of the force loop: its grains (blocks `blocks`, from grain `first`),
/// their pairs as i, its ghosts, and the columns of those grains and blocks it writes.
struct Span<'a> {
    first: usize,
    blocks: std::ops::Range<usize>,
    ghosts: &'a mut [PairSlot],
    pairs: &'a mut [PairSlot],
    sums: &'a mut [[f64; 3]],
    /// v(t + Δt) (into `World::vel_next`) and the accelerations, written.
    vel: &'a mut [[f64; 3]],
    acc: &'a mut [[f64; 3]],
    ws: &'a mut [[walls::WallSlot; 4]],
    held: &'a mut [u8],
    parts: &'a mut [BlockPartial],
    touching: &'a mut [Vec<u32>],
}

/// Add a pair's [F_x, F_y, τ_i, τ_j] (force by i on j) to grain i's sum: −1·F and τ_i
/// (x + (−1)·y is exactly x − y).
#[inline(always)]
fn add_as_i(sum: &mut [f64; 3], f: &[f64; 4]) {
    sum[0] += -1.0 * f[0];
    sum[1] += -1.0 * f[1];
    sum[2] += f[2];
}

/// Add a pair's [F_x, F_y, τ_i, τ_j] to grain j's sum: +1·F and τ_j.
#[inline(always)]
fn add_as_j(sum: &mut [f64; 3], f: &[f64; 4]) {
    sum[0] += 1.0 * f[0];
    sum[1] += 1.0 * f[1];
    sum[2] += f[3];
}

/// A thread's ghosts: copies of the list's slots at `ids`.
fn copy_ghosts(copy: &mut Vec<PairSlot>, ids: &[u32], pairs: &[PairSlot]) {
    copy.clear();
    copy.extend(ids.iter().map(|&p| pairs[p as usize]));
}

/// `s` cut at `bounds` (from 0 to `s.len()`, not decreasing): the pieces
/// `s[bounds[t]..bounds[t + 1]]`.
fn split_at_bounds<'a, T>(mut s: &'a mut [T], bounds: &[usize]) -> Vec<&'a mut [T]> {
    let mut out = Vec::with_capacity(bounds.len().saturating_sub(1));
    for w in bounds.windows(2) {
        let (head, tail) = std::mem::take(&mut s).split_at_mut(w[1] - w[0]);
        out.push(head);
        s = tail;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::{BoxWalls, GrainInit, MaterialParams, Wall, WorldConfig, ALL_WALLS_HELD};
    use super::*;

    /// Hexagons of `init` under gravity in a box with `walls`, μ = 0.5.
    fn world_of(threads: usize, walls: BoxWalls, init: &[GrainInit]) -> World {
        let cfg = WorldConfig { params: MaterialParams::table_i(0.5), dt: 2e-6, gravity: 9.81, walls, threads };
        World::new(cfg, init).unwrap()
    }

    /// Three hexagons, the first pressed against the left wall and falling onto the floor.
    fn world(threads: usize) -> World {
        let grain = |x: f64, y: f64| GrainInit { sides: 6, radius: 2.5e-3, x, y, angle: 0.3 };
        let walls = BoxWalls { left: -0.02, right: 0.02, bottom: 0.0, top: 0.1 };
        world_of(threads, walls, &[grain(-0.0176, 0.0026), grain(0.0, 0.01), grain(0.01, 0.0024)])
    }

    /// A pile of `rows` rows of 40 hexagons, each touching its neighbours (six rows: 240 grains
    /// in 3.75 blocks of 64, so that the cuts between the threads' ranges fall between touching
    /// grains).
    fn rows_world(threads: usize, rows: usize) -> World {
        let r = 2.5e-3;
        let mut init = Vec::new();
        for row in 0..rows {
            for col in 0..40 {
                let x = -0.1 + (col as f64 + 0.5 * (row % 2) as f64) * 1.9 * r;
                let y = r + row as f64 * 1.7 * r;
                init.push(GrainInit { sides: 6, radius: r, x, y, angle: 0.1 * (row * 40 + col) as f64 });
            }
        }
        world_of(threads, BoxWalls { left: -0.11, right: 0.11, bottom: 0.0, top: 0.2 }, &init)
    }

    #[test]
    fn ghost_pairs_give_the_one_thread_bits() {
        let state = |w: &World| -> Vec<u64> {
            let g = &w.grains;
            g.pos.iter().flatten().chain(g.vel.iter().flatten()).chain(g.acc.iter().flatten()).map(|v| v.to_bits()).collect()
        };
        let steps = 300;
        let mut one = rows_world(1, 6);
        for _ in 0..steps {
            one.step().unwrap();
        }
        for threads in [2, 3, 5] {
            let mut w = rows_world(threads, 6);
            let mut active_ghosts = 0;
            for _ in 0..steps {
                w.step().unwrap();
                active_ghosts += w.ghosts.iter().flatten().filter(|p| p.active).count();
            }
            // the cuts fell between touching grains: ghosts in contact were evaluated
            assert!(active_ghosts > 0, "{threads} threads: no ghost in contact");
            assert!(w.ghosts[0].is_empty());
            assert_eq!(state(&w), state(&one), "{threads} threads");
            assert_eq!(w.nl.pairs, one.nl.pairs, "{threads} threads: pair slots");
            assert_eq!(w.wall_slots, one.wall_slots, "{threads} threads: wall slots");
        }
    }

    /// Step `w` through contacts with the left wall that open, close and reopen; with `all_held`
    /// every slot is read at every step, as before `wall_held` existed. Also returns how many
    /// steps grain 0 touched the left wall and how many it spent with its bit cleared.
    fn wall_history(mut w: World, all_held: bool) -> (World, usize, usize) {
        let left = walls::index(Wall::Left);
        let (mut touching, mut cleared) = (0, 0);
        for x in [-0.02, -0.0199, -0.05, -0.0199, -0.05] {
            w.set_wall_position(Wall::Left, x);
            for _ in 0..200 {
                if all_held {
                    w.wall_held.fill(ALL_WALLS_HELD);
                }
                w.step().unwrap();
                touching += (w.wall_slots[0][left].area > 0.0) as usize;
                cleared += (w.wall_held[0] & (1 << left) == 0) as usize;
            }
        }
        (w, touching, cleared)
    }

    #[test]
    fn wall_held_skips_only_empty_slots() {
        for threads in [1, 2] {
            let (fast, touching, cleared) = wall_history(world(threads), false);
            let (plain, ..) = wall_history(world(threads), true);
            assert_eq!(fast.wall_slots, plain.wall_slots);
            assert_eq!(fast.grains.pos, plain.grains.pos);
            assert_eq!(fast.grains.vel, plain.grains.vel);
            // the history did open and close the left-wall contact of grain 0
            assert!(touching > 0 && cleared > 0, "touching {touching} steps, cleared {cleared}");
            // a cleared bit always means an empty slot
            for (k, ws) in fast.wall_slots.iter().enumerate() {
                for (w, s) in ws.iter().enumerate() {
                    let empty = s.area == 0.0 && s.a_prev == 0.0;
                    assert!(empty || fast.wall_held[k] & (1 << w) != 0, "grain {k}, wall {w}: {s:?}");
                }
            }
            // the grain in the middle touches no wall
            assert_eq!(fast.wall_held[1], 0);
        }
    }
}
