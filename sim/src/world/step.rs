//! Time integration (velocity Verlet) and the parallel, deterministic force loop.
//!
//! One step of Δt, for every grain (x, θ positions; v, ω velocities; a = F/m, α = τ/I):
//!
//! 1. walls: velocities from their controls (servo on the last forces), positions += v Δt;
//! 2. half kick and drift: v ← v + a Δt/2, x ← x + v Δt, θ ← θ + ω Δt;
//! 3. broad phase: rebuild the Verlet list if a grain moved more than skin/2 since the last one;
//! 4. pair forces F(x(t+Δt), v(t+Δt/2)) in parallel, each pair writing only its own slot;
//! 5. per grain, in parallel: gather the pair forces in the fixed CSR order, add the wall
//!    contacts and gravity, a ← F/m, and the second half kick v ← v + a Δt/2. (On one thread
//!    the pair loop adds each force to its grains' sums itself, in the same order, and the
//!    gather reads the sums: the same bits, see `compute_forces`.)
//!
//! Velocity Verlet is symplectic and time reversible for conservative forces: with γ = 0 and
//! μ = 0 the energy error stays bounded (O(Δt²), no drift; tested in `engine_collision`). The
//! velocity-dependent forces (damping, Cundall–Strack) use the half-step velocity v(t+Δt/2), at
//! which Ȧ = (A(t+Δt) − A(t))/Δt is the matching central difference.
//!
//! Determinism: the per-grain sums run over a fixed order (a grain's pairs in list order),
//! the reductions over grains (wall forces, [`walls::wall_sums`]) run over fixed blocks of
//! [`walls::GRAIN_BLOCK`] grains summed in block order after the loops, and the per-block
//! partials are maxima and flags, so the result is bit-identical for any thread count, any
//! cut of the work and any thread taking any block ([`spans`]).
//!
//! The loops run on the world's [`Team`](super::team::Team) of step threads, which stay awake
//! between the loops of a step (a general pool puts its idle workers to sleep and wakes them
//! at every loop).

use super::pairs::compute_pair_certified;
use super::spans;
use super::walls::{self, wall_contact};
use super::{BlockPartial, Instability, SimError, World};
use crate::geometry::angle::wrap_angle;
use crate::geometry::Scratch;
use std::cell::RefCell;

/// Pairs per block in the pair loop: the unit of the threads' ranges of pairs (see
/// `spans::block_cuts`; it fixes no result). 64 rather than 256 since session 8: a pile of 150
/// grains has only ~2 blocks of 256, and one thread got most of the pair work.
pub const PAIR_BLOCK: usize = 64;

/// Grains per block in the kick–drift and gather loops with step threads (the unit of the
/// threads' ranges and of the work they take from each other, see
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
        match &self.team {
            Some(team) => {
                // blocks of grains, each thread owning the blocks it gathered in the last step
                // (see `spans::block_cuts`)
                let cuts = spans::block_cuts(parts, team.threads());
                let gb = GRAIN_CHUNK;
                let blocks: Vec<Drift<'_>> = g
                    .pos
                    .chunks_mut(gb)
                    .zip(g.theta.chunks_mut(gb))
                    .zip(g.vel.chunks_mut(gb))
                    .zip(g.acc.chunks(gb))
                    .zip(
                        refp.chunks(gb)
                            .zip(parts.iter_mut())
                            .zip(travel.chunks_mut(gb).zip(radius.chunks(gb))),
                    )
                    .collect();
                team.for_each_owned(blocks, &cuts, work)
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
        let grains = &self.grains;
        let travel = &self.nl.travel;
        // 4. pairs
        type PairBlock<'a> = (
            (&'a mut [super::neighbors::PairSlot], &'a mut [[f64; 4]]),
            &'a mut BlockPartial,
        );
        let pair_work = |((block, res), part): PairBlock<'_>| {
            SCRATCH.with(|s| {
                let s = &mut *s.borrow_mut();
                // the block's time, for the next step's cut (see `spans::block_cuts`)
                let t0 = std::time::Instant::now();
                let mut mx: f64 = 0.0;
                for (slot, out) in block.iter_mut().zip(res.iter_mut()) {
                    mx = mx.max(compute_pair_certified(slot, out, grains, travel, &params, dt, s));
                }
                part.max_overlap = mx;
                part.cost = (t0.elapsed().as_nanos() as u32).max(1);
            })
        };
        let pairs = &mut self.nl.pairs;
        let results = &mut self.nl.results;
        let pparts = &mut self.pair_partials;
        let pb = PAIR_BLOCK;
        let sums = &mut self.pair_sums;
        match &self.team {
            Some(team) => {
                let cuts = spans::block_cuts(pparts, self.threads);
                let blocks: Vec<PairBlock<'_>> =
                    pairs.chunks_mut(pb).zip(results.chunks_mut(pb)).zip(pparts.iter_mut()).collect();
                team.for_each_owned(blocks, &cuts, pair_work)
            }
            None => {
                // One thread: each pair adds its force straight to its two grains' sums,
                // instead of storing it for the gather to read back. The gather adds a grain's
                // pair entries in list order, starting from 0, and so does this loop, with the
                // same operations (−1·F for grain i, +1·F for j), so the sums are the same to
                // the bit. The pairs this loop leaves out (apart: zero force) add ±0 in the
                // gather, which changes no sum (s + ±0 = s for s ≠ 0; +0 + ±0 = +0).
                sums.clear();
                sums.resize(grains.len(), [0.0; 3]);
                SCRATCH.with(|s| {
                    let s = &mut *s.borrow_mut();
                    for (block, part) in pairs.chunks_mut(pb).zip(pparts.iter_mut()) {
                        let mut mx: f64 = 0.0;
                        for slot in block.iter_mut() {
                            let mut out = [0.0; 4];
                            mx = mx.max(compute_pair_certified(slot, &mut out, grains, travel, &params, dt, s));
                            if slot.active {
                                let si = &mut sums[slot.i as usize];
                                si[0] += -1.0 * out[0];
                                si[1] += -1.0 * out[1];
                                si[2] += out[2];
                                let sj = &mut sums[slot.j as usize];
                                sj[0] += 1.0 * out[0];
                                sj[1] += 1.0 * out[1];
                                sj[2] += out[3];
                            }
                        }
                        part.max_overlap = mx;
                    }
                })
            }
        }
        // 5. gather, walls, gravity, second half kick
        let direct = self.team.is_none().then_some(&self.pair_sums[..]);
        let results = &self.nl.results;
        let adj = &self.nl.adj;
        let adj_start = &self.nl.adj_start;
        let offsets = [
            self.walls.offset(0),
            self.walls.offset(1),
            self.walls.offset(2),
            self.walls.offset(3),
        ];
        let gravity = self.gravity;
        // |v|·Δt > f·r ⇔ |v|²·Δt² > f²·r²: no square root or division per grain
        let (dt2, step_limit2) = (dt * dt, self.limits.max_step_fraction * self.limits.max_step_fraction);
        let g = &mut self.grains;
        // shared read-only columns; `vel` and `acc` are borrowed exclusively below
        let (pos_c, theta_c, radius_c, shape_c, shapes_c) =
            (&g.pos, &g.theta, &g.radius, &g.shape, &g.shapes);
        let (mass_c, inv_mass_c, inv_inertia_c, area_c) =
            (&g.mass, &g.inv_mass, &g.inv_inertia, &g.area);
        // a block of grains (its index), its columns and its partial
        type GatherBlock<'a> = (
            usize,
            (
                (&'a mut [[f64; 3]], &'a mut [[f64; 3]]),
                ((&'a mut [[walls::WallSlot; 4]], &'a mut [u8]), (&'a mut BlockPartial, &'a mut Vec<u32>)),
            ),
        );
        let gather = |(block, ((vel, acc), ((ws, held), (part, touching)))): GatherBlock<'_>| {
            let base = block * GRAIN_CHUNK;
            touching.clear();
            // the block's time, for the next step's cut (see `spans::block_cuts`)
            let t0 = std::time::Instant::now();
            let mut out = BlockPartial::default();
            for k in 0..vel.len() {
                let gi = base + k;
                let (mut fx, mut fy, mut tq) = (0.0, 0.0, 0.0);
                if let Some(sums) = direct {
                    [fx, fy, tq] = sums[gi];
                } else {
                    for &e in &adj[adj_start[gi] as usize..adj_start[gi + 1] as usize] {
                        // role 0 (grain i): −F and τ_i; role 1 (grain j): +F and τ_j. Selected
                        // arithmetically, not by a branch (the roles alternate unpredictably);
                        // x + (−1)·y is exactly x − y, so the sums are unchanged to the bit.
                        let p = &results[(e >> 1) as usize];
                        let role = (e & 1) as usize;
                        let sign = [-1.0, 1.0][role];
                        fx += sign * p[0];
                        fy += sign * p[1];
                        tq += p[2 + role];
                    }
                }
                let pos = pos_c[gi];
                let r = radius_c[gi];
                let unit = &shapes_c[shape_c[gi] as usize];
                let m = mass_c[gi];
                // the grain's reach past each wall line (> 0: it may touch that wall); most
                // grains touch none and hold no wall history, and skip the walls on one test
                let reach = |w: usize| {
                    let (nw, _) = walls::normal(w);
                    pos[0] * nw[0] + pos[1] * nw[1] - offsets[w] + r
                };
                // (a NaN reach, which `max` would drop, keeps the walls: `<=` is false for it)
                let far = (reach(0) <= 0.0) & (reach(1) <= 0.0) & (reach(2) <= 0.0) & (reach(3) <= 0.0);
                let mut touches = false;
                for w in 0..if far && held[k] == 0 { 0 } else { 4 } {
                    let slot = &mut ws[k][w];
                    let bit = 1u8 << w;
                    if reach(w) <= 0.0 {
                        // only a slot that may hold something is touched (see `wall_held`)
                        if held[k] & bit != 0 {
                            *slot = walls::WallSlot::default();
                            held[k] &= !bit;
                        }
                        continue;
                    }
                    held[k] |= bit;
                    let (f, t) = wall_contact(
                        slot,
                        w,
                        offsets[w],
                        unit,
                        pos,
                        vel[k],
                        theta_c[gi],
                        r,
                        m,
                        &params,
                        dt,
                    );
                    if slot.area > 0.0 {
                        fx += f[0];
                        fy += f[1];
                        tq += t;
                        out.max_overlap = out.max_overlap.max(slot.area / area_c[gi]);
                        touches = true;
                    }
                }
                if touches {
                    touching.push(gi as u32);
                }
                fy -= m * gravity;
                let a = [
                    fx * inv_mass_c[gi],
                    fy * inv_mass_c[gi],
                    tq * inv_inertia_c[gi],
                ];
                acc[k] = a;
                let v = &mut vel[k];
                v[0] += a[0] * h;
                v[1] += a[1] * h;
                v[2] += a[2] * h;
                let speed2 = v[0] * v[0] + v[1] * v[1];
                // the sum is finite only if every term is (or it overflows, at |a| ~ 1e308)
                out.bad |= !(speed2 + v[2] + a[0] + a[1] + a[2]).is_finite();
                out.runaway |= speed2 * dt2 > step_limit2 * (r * r);
            }
            out.cost = (t0.elapsed().as_nanos() as u32).max(1);
            *part = out;
        };
        let (vel, acc) = (&mut g.vel, &mut g.acc);
        let ws = &mut self.wall_slots;
        let held = &mut self.wall_held;
        let parts = &mut self.grain_partials;
        let touching = &mut self.wall_touching;
        match &self.team {
            Some(team) => {
                let cuts = spans::block_cuts(parts, team.threads());
                let gb = GRAIN_CHUNK;
                let blocks: Vec<GatherBlock<'_>> = (0..)
                    .zip(
                        vel.chunks_mut(gb).zip(acc.chunks_mut(gb)).zip(
                            ws.chunks_mut(gb)
                                .zip(held.chunks_mut(gb))
                                .zip(parts.iter_mut().zip(touching.iter_mut())),
                        ),
                    )
                    .collect();
                team.for_each_owned(blocks, &cuts, gather)
            }
            None => gather((
                0,
                ((&mut vel[..], &mut acc[..]), ((&mut ws[..], &mut held[..]), (&mut parts[0], &mut touching[0]))),
            )),
        }
        let (force, stiff, count) = walls::wall_sums(&self.wall_slots, self.wall_touching.iter().flatten());
        self.walls.force = force;
        self.walls.stiffness = stiff;
        self.walls.contacts = count;
    }
}

#[cfg(test)]
mod tests {
    use super::super::{BoxWalls, GrainInit, MaterialParams, Wall, WorldConfig, ALL_WALLS_HELD};
    use super::*;

    /// Three hexagons, the first pressed against the left wall and falling onto the floor.
    fn world(threads: usize) -> World {
        let grain = |x: f64, y: f64| GrainInit { sides: 6, radius: 2.5e-3, x, y, angle: 0.3 };
        let cfg = WorldConfig {
            params: MaterialParams::table_i(0.5),
            dt: 2e-6,
            gravity: 9.81,
            walls: BoxWalls { left: -0.02, right: 0.02, bottom: 0.0, top: 0.1 },
            threads,
        };
        World::new(cfg, &[grain(-0.0176, 0.0026), grain(0.0, 0.01), grain(0.01, 0.0024)]).unwrap()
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
