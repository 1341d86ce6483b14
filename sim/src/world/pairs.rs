//! Narrow phase and contact law of one grain–grain pair.
//!
//! For a candidate (i, j): bounding-circle reject, exact overlap ([`crate::geometry::polygon_overlap`]) giving
//! A, P and t; n = (t_y, −t_x) from i into j (if ∂A and ∂B do not cross, n falls back to the
//! direction of the centres); then F_N from [`normal_force`] with Ȧ = (A − A_prev)/Δt, F_T from
//! [`cundall_strack`] with v_T = (v_j + ω_j × r_j − v_i − ω_i × r_i)·t, the force by i on j
//! F = F_N n + (F_T + F_T,visc) t with the tangential dashpot F_T,visc = −β_T·γ√(m Y)·(w/l)·v_T
//! ([`TANGENTIAL_DAMPING_RATIO`]; outside the Coulomb cap, so also active at μ = 0), and the torques τ_i = r_i × (−F), τ_j = r_j × F. The history (F_T, A) is
//! stored in the pair's own slot, so pairs can be evaluated in any order or in parallel.
//!
//! Two certificates, both in [`PairSlot::clear_until`], spare most evaluations the clipping:
//! a pair found apart is skipped while its grains cannot have closed the gap
//! ([`compute_pair_certified`]), and a contact of two polygons of at most
//! [`crate::geometry::topology::MAX_HELD_SIDES`] sides keeps the edge cycle of its overlap
//! (of at most [`crate::geometry::topology::TOPOLOGY_ROOM`] edges) while no vertex can have
//! reached the other polygon's boundary, and its overlap is computed from that cycle
//! ([`crate::geometry::topology`]). On the settled hexagon and 64-gon piles of the benchmark
//! that replaces the chain selection and the clipping of most contacts by two line crossings.

use super::grains::Grains;
use super::neighbors::PairSlot;
use crate::contact::params::DEFAULT_TANGENTIAL_DAMPING_RATIO;
use crate::contact::{characteristic_length, cundall_strack, normal_force, MaterialParams};

/// β_T of the tangential contact dashpot (see
/// [`crate::contact::params::DEFAULT_TANGENTIAL_DAMPING_RATIO`] for the physics and why the
/// area law needs it).
pub const TANGENTIAL_DAMPING_RATIO: f64 = DEFAULT_TANGENTIAL_DAMPING_RATIO;
use crate::geometry::overlap::polygon_overlap_or_gap_topology;
use crate::geometry::angle::wrap_angle;
use crate::geometry::topology::overlap_from_topology;
use crate::geometry::Scratch;

/// Mark a pair as not in contact and drop its history.
#[inline]
fn open(slot: &mut PairSlot, out: &mut [f64; 4]) {
    slot.ft = 0.0;
    slot.a_prev = 0.0;
    *out = [0.0; 4];
    slot.fnorm = 0.0;
    slot.area = 0.0;
    slot.sliding = false;
    slot.active = false;
}

/// Evaluate one pair for step size `dt`, writing [F_x, F_y, τ_i, τ_j] (force by i on j, torques
/// on i and j) to `out`; returns A / min(area_i, area_j) (0 if apart).
#[inline]
pub fn compute_pair(
    slot: &mut PairSlot,
    out: &mut [f64; 4],
    g: &Grains,
    params: &MaterialParams,
    dt: f64,
    s: &mut Scratch,
) -> f64 {
    evaluate(slot, out, g, None, params, dt, s)
}

/// Relative allowance on a separation gap for its rounding (a few 1e-16 of the grain size, so
/// this is generous), and the absolute one in units of r_i + r_j.
const GAP_REL_MARGIN: f64 = 1e-6;
const GAP_ABS_MARGIN: f64 = 1e-9;

/// [`compute_pair`] with separation certificates. `travel` holds, per grain, the bound T on
/// the distance any of its points has moved since the last neighbour-list rebuild
/// ([`super::neighbors::NeighborList::travel`]). When the pair is found apart with a gap g
/// along a separating axis, it stays apart, and its evaluation would again only find it apart,
/// while the two grains' points move by less than g in total, i.e. while
/// T_i + T_j < T_i⁰ + T_j⁰ + g (⁰: now). That bound, less a rounding allowance, is stored in
/// [`PairSlot::clear_until`], and until T_i + T_j reaches it the pair is skipped: its slot and
/// `out` already hold exactly what the evaluation would write (an open pair, zero force), so
/// the results are the same to the bit. On the settled hexagon pile this skips most of the
/// ~3000 of 5600 Verlet pairs that are apart.
#[inline]
pub fn compute_pair_certified(
    slot: &mut PairSlot,
    out: &mut [f64; 4],
    g: &Grains,
    travel: &[f64],
    params: &MaterialParams,
    dt: f64,
    s: &mut Scratch,
) -> f64 {
    evaluate(slot, out, g, Some(travel), params, dt, s)
}

/// Store the separation certificate of a pair just found apart with gap `gap` (see
/// [`compute_pair_certified`]); no-op without travel bounds or a usable gap.
#[inline]
fn certify(slot: &mut PairSlot, travel: Option<&[f64]>, gap: f64, rsum: f64) {
    if let Some(t) = travel {
        let now = t[slot.i as usize] + t[slot.j as usize];
        let budget = gap * (1.0 - GAP_REL_MARGIN) - GAP_ABS_MARGIN * rsum - f64::EPSILON * now;
        // always written: the field may hold a contact's certificate, which means otherwise
        slot.clear_until = if budget > 0.0 { now + budget } else { 0.0 };
    }
}

/// The placement of grain j seen from grain i: R(−θ_i)·(c_j − c_i) [m] and θ_j − θ_i [rad],
/// with the orientation frames the polygons are placed with.
#[inline]
fn relative_placement(g: &Grains, i: usize, j: usize) -> [f64; 3] {
    let (pi, pj) = (g.pos[i], g.pos[j]);
    let (dx, dy) = (pj[0] - pi[0], pj[1] - pi[1]);
    let (c, s) = (pi[2], pi[3]);
    [dx * c + dy * s, dy * c - dx * s, g.theta[j] - g.theta[i]]
}

/// Keep the topology certificate of a contact of margin `delta` ([`topology_margin`]): the
/// distance budget, less rounding allowances, in `clear_until` and the placement it holds
/// around in `anchor` (none if no budget is left).
#[inline]
fn certify_topology(slot: &mut PairSlot, g: &Grains, delta: f64, rsum: f64) {
    let budget = delta * (1.0 - GAP_REL_MARGIN) - GAP_ABS_MARGIN * rsum;
    if budget > 0.0 {
        slot.clear_until = budget;
        slot.anchor = relative_placement(g, slot.i as usize, slot.j as usize);
    } else {
        slot.clear_until = 0.0;
    }
}

/// Whether a contact's topology certificate still holds: in i's frame, every point of j has
/// moved by at most |Δc| + r_j·|Δφ| since the certificate (the change of j's placement, see
/// [`relative_placement`]), which must stay below the budget (see
/// [`crate::geometry::topology`]).
#[inline]
fn topology_holds(slot: &PairSlot, g: &Grains, rj: f64) -> bool {
    let q = relative_placement(g, slot.i as usize, slot.j as usize);
    let room = slot.clear_until - rj * wrap_angle(q[2] - slot.anchor[2]).abs();
    let (ex, ey) = (q[0] - slot.anchor[0], q[1] - slot.anchor[1]);
    room > 0.0 && ex * ex + ey * ey < room * room
}

#[inline(always)]
fn evaluate(
    slot: &mut PairSlot,
    out: &mut [f64; 4],
    g: &Grains,
    travel: Option<&[f64]>,
    params: &MaterialParams,
    dt: f64,
    s: &mut Scratch,
) -> f64 {
    let (i, j) = (slot.i as usize, slot.j as usize);
    let (ri, rj) = (g.radius[i], g.radius[j]);
    let held = match travel {
        // in contact, and its topology still certainly holds
        Some(_) if slot.active => slot.clear_until > 0.0 && topology_holds(slot, g, rj),
        Some(t) if t[i] + t[j] < slot.clear_until => {
            return 0.0; // still certainly apart: the slot is open and `out` is zero
        }
        _ => false,
    };
    let (pi, pj) = (g.pos[i], g.pos[j]);
    let (dx, dy) = (pj[0] - pi[0], pj[1] - pi[1]);
    let d2 = dx * dx + dy * dy;
    if d2 >= (ri + rj) * (ri + rj) {
        if slot.active || slot.a_prev != 0.0 {
            open(slot, out);
        }
        if travel.is_some() {
            certify(slot, travel, d2.sqrt() - (ri + rj), ri + rj);
        }
        return 0.0;
    }
    let (a, b) = (g.polygon(i), g.polygon(j));
    let fast = if held { overlap_from_topology(&a, &b, slot.topology, s.polygon()) } else { None };
    let o = match fast {
        Some(o) => o,
        None => {
            // a contact of the last step almost always persists: skip the separation
            // pre-test for it
            match polygon_overlap_or_gap_topology(&a, &b, s, slot.active, &mut slot.hints) {
                Ok((o, held)) => {
                    slot.clear_until = 0.0;
                    if let (Some((topo, delta)), Some(_)) = (held, travel) {
                        slot.topology = topo;
                        certify_topology(slot, g, delta, ri + rj);
                    }
                    o
                }
                Err(gap) => {
                    open(slot, out);
                    certify(slot, travel, gap, ri + rj);
                    return 0.0;
                }
            }
        }
    };
    let n = match o.tangent {
        Some(t) => [t[1], -t[0]],
        None => {
            let d = d2.sqrt();
            if d > 0.0 {
                [dx / d, dy / d]
            } else {
                [1.0, 0.0]
            }
        }
    };
    let t = [-n[1], n[0]];
    let p = o.centroid;
    let ra = [p[0] - pi[0], p[1] - pi[1]];
    let rb = [p[0] - pj[0], p[1] - pj[1]];
    let la = (ra[0] * ra[0] + ra[1] * ra[1]).sqrt();
    let lb = (rb[0] * rb[0] + rb[1] * rb[1]).sqrt();
    let l = characteristic_length(la, lb);
    let rate = if slot.a_prev < 0.0 {
        0.0
    } else {
        (o.area - slot.a_prev) / dt
    };
    let m_eff = 1.0 / (g.inv_mass[i] + g.inv_mass[j]);
    // √(m Y)/l, shared by the normal and the tangential dashpot
    let visc = if l > 0.0 {
        params.damping * (m_eff * params.youngs_modulus).sqrt() / l
    } else {
        0.0
    };
    let fn_ = normal_force(
        params.youngs_modulus,
        params.damping,
        m_eff,
        o.area,
        rate,
        l,
    )
    .total;
    let (vi, vj) = (g.vel[i], g.vel[j]);
    let vrel = [
        vj[0] - vj[2] * rb[1] - (vi[0] - vi[2] * ra[1]),
        vj[1] + vj[2] * rb[0] - (vi[1] + vi[2] * ra[0]),
    ];
    let vt = vrel[0] * t[0] + vrel[1] * t[1];
    let tan = cundall_strack(
        slot.ft,
        params.tangential_stiffness,
        dt,
        vt,
        params.friction,
        fn_,
    );
    let ft_total = tan.force - TANGENTIAL_DAMPING_RATIO * visc * o.width * vt;
    let f = [fn_ * n[0] + ft_total * t[0], fn_ * n[1] + ft_total * t[1]];
    slot.ft = tan.force;
    slot.a_prev = o.area;
    *out = [
        f[0],
        f[1],
        -(ra[0] * f[1] - ra[1] * f[0]),
        rb[0] * f[1] - rb[1] * f[0],
    ];
    slot.p = p;
    slot.n = n;
    slot.fnorm = fn_;
    slot.area = o.area;
    slot.sliding = tan.sliding;
    slot.active = true;
    o.area / g.area[i].min(g.area[j])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::config::GrainInit;

    fn two(dx: f64, vy_rel: f64) -> Grains {
        let init = [
            GrainInit {
                sides: 4,
                radius: 0.005,
                x: 0.0,
                y: 0.0,
                angle: std::f64::consts::FRAC_PI_4,
            },
            GrainInit {
                sides: 4,
                radius: 0.005,
                x: dx,
                y: 0.0,
                angle: std::f64::consts::FRAC_PI_4,
            },
        ];
        let mut g = Grains::new(&init, &MaterialParams::default());
        g.vel[1][1] = vy_rel;
        g
    }

    #[test]
    fn face_contact_force_is_along_x_and_balanced() {
        let side = 0.005 * 2f64.sqrt();
        let delta = 1e-6;
        let g = two(side - delta, 0.0);
        let mut slot = PairSlot {
            i: 0,
            j: 1,
            a_prev: -1.0,
            ..Default::default()
        };
        let mut s = Scratch::default();
        let p = MaterialParams::default();
        let mut out = [0.0; 4];
        let frac = compute_pair(&mut slot, &mut out, &g, &p, 1e-6, &mut s);
        assert!(slot.active && frac > 0.0);
        assert!((slot.area - side * delta).abs() < 1e-6 * side * delta);
        // the tangent is the chord through the two intersection points: for a rectangular overlap
        // δ × side it may be the diagonal (collinear edges), tilting n by at most δ/side
        assert!(slot.n[1].abs() <= 1.01 * delta / side, "{:?}", slot.n);
        // l = 4·(side/2)²/side = side (P at the middle of the face, |r| ≈ side/2)
        let expect = p.youngs_modulus * side * delta / (side - delta);
        assert!(
            (slot.fnorm - expect).abs() < 1e-6 * expect,
            "{} vs {expect}",
            slot.fnorm
        );
        let lever = 0.5 * side;
        assert!(out[2].abs() <= 1.01 * lever * slot.fnorm * delta / side);
        assert!(out[3].abs() <= 1.01 * lever * slot.fnorm * delta / side);
    }

    /// A separation certificate is sound: a pair certified apart is found apart again by the
    /// full evaluation after any motion of the two grains (translation and rotation) that stays
    /// within the certified budget, so skipping it cannot change a result. Tight cases: the
    /// grains move straight towards each other and turn, using up 99.9 % of the budget.
    #[test]
    fn certified_pairs_stay_apart_within_the_budget() {
        use std::f64::consts::PI;
        let mut s = 0x9e3779b97f4a7c15u64;
        let mut rnd = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let p = MaterialParams::default();
        let mut sc = Scratch::default();
        let (mut certified, mut tight_budget) = (0, 0.0f64);
        for case in 0..20000 {
            let sides = [3u32, 4, 5, 6, 8, 13, 64];
            let (na, nb) = (sides[case % 7], sides[(case / 7) % 7]);
            let (ra, rb) = (0.002 + 0.004 * rnd(), 0.002 + 0.004 * rnd());
            let phi = 2.0 * PI * rnd();
            let d = (ra + rb) * (0.8 + 0.3 * rnd());
            let init = [
                GrainInit { sides: na, radius: ra, x: 0.01, y: -0.02, angle: 7.0 * rnd() - 3.5 },
                GrainInit {
                    sides: nb,
                    radius: rb,
                    x: 0.01 + d * phi.cos(),
                    y: -0.02 + d * phi.sin(),
                    angle: 7.0 * rnd() - 3.5,
                },
            ];
            let mut g = Grains::new(&init, &p);
            let mut slot = PairSlot { i: 0, j: 1, a_prev: -1.0, ..Default::default() };
            let mut out = [0.0; 4];
            compute_pair_certified(&mut slot, &mut out, &g, &[0.0, 0.0], &p, 1e-6, &mut sc);
            if slot.active || slot.clear_until <= 0.0 {
                continue;
            }
            certified += 1;
            let budget = 0.999 * slot.clear_until;
            tight_budget = tight_budget.max(budget / (ra + rb));
            // split the budget between the two translations and rotations (|Δx| + |Δy| + r|Δθ|
            // per grain, as the drift counts it); translate towards each other
            let w: [f64; 4] = [rnd(), rnd(), rnd(), rnd()];
            let sum: f64 = w.iter().sum();
            let (ux, uy) = (phi.cos(), phi.sin());
            let moves = [(w[0], w[1], ra, 1.0), (w[2], w[3], rb, -1.0)];
            for (k, &(wt, wr, r, towards)) in moves.iter().enumerate() {
                let step = budget * wt / sum / (ux.abs() + uy.abs()); // L1 norm of the move
                let turn = budget * wr / sum / r * if rnd() < 0.5 { -1.0 } else { 1.0 };
                g.pos[k][0] += towards * step * ux;
                g.pos[k][1] += towards * step * uy;
                g.theta[k] += turn;
                let (sn, cs) = g.theta[k].sin_cos();
                g.pos[k][2] = cs;
                g.pos[k][3] = sn;
            }
            let mut fresh = PairSlot { i: 0, j: 1, a_prev: -1.0, ..Default::default() };
            let frac = compute_pair(&mut fresh, &mut out, &g, &p, 1e-6, &mut sc);
            assert!(
                !fresh.active && frac == 0.0 && out == [0.0; 4],
                "N={na},{nb}: certified apart with budget {budget:e} but overlapping after the move"
            );
        }
        assert!(certified > 5000, "only {certified} pairs certified");
        assert!(tight_budget > 0.01, "budgets too small to test anything: {tight_budget}");
    }

    #[test]
    fn sliding_contact_opposes_relative_motion() {
        let side = 0.005 * 2f64.sqrt();
        let g = two(side - 1e-6, 10.0); // j moves up relative to i; t = (0, 1) for n = +x
        let mut slot = PairSlot {
            i: 0,
            j: 1,
            a_prev: -1.0,
            ..Default::default()
        };
        let mut s = Scratch::default();
        let mut out = [0.0; 4];
        compute_pair(
            &mut slot,
            &mut out,
            &g,
            &MaterialParams::default(),
            1e-6,
            &mut s,
        );
        assert!(slot.sliding);
        assert!(out[1] < 0.0, "friction on j must point down: {out:?}");
        assert!((slot.ft.abs() - 0.5 * slot.fnorm).abs() < 1e-9 * slot.fnorm);
        // separated pairs drop their history
        let g2 = two(0.02, 0.0);
        compute_pair(
            &mut slot,
            &mut out,
            &g2,
            &MaterialParams::default(),
            1e-6,
            &mut s,
        );
        assert!(!slot.active && slot.ft == 0.0 && out == [0.0; 4]);
    }

    /// `clear_until` is a distance budget for a contact and a path-length threshold for a pair
    /// apart. A held contact that opens where the separation leaves no budget (grains just
    /// touching) must not keep its old budget as a threshold: with T_i + T_j below it, the pair
    /// would be skipped as "certainly apart" even after it closes again.
    #[test]
    fn a_contact_opening_without_a_gap_budget_drops_its_distance_budget() {
        let p = MaterialParams::default();
        let mut sc = Scratch::default();
        // axis-aligned squares of half-side h, edge to edge: gap 0, no separation budget
        let h = 0.005 * std::f64::consts::FRAC_1_SQRT_2;
        let mut g = two(2.0 * h, 0.0);
        // a contact with a budget of 1 mm, certified at a placement far from this one, so that
        // its topology is not held and the full evaluation finds the pair apart
        let mut slot = PairSlot { i: 0, j: 1, active: true, clear_until: 1e-3, anchor: [1.0, 1.0, 0.0], ..Default::default() };
        let mut out = [0.0; 4];
        let travel = [0.0, 0.0];
        compute_pair_certified(&mut slot, &mut out, &g, &travel, &p, 1e-6, &mut sc);
        assert!(!slot.active);
        assert_eq!(slot.clear_until, 0.0, "the old budget survived as a threshold");
        // closing again (with T unchanged, as in a test that moves grains by hand) is found
        g.pos[1][0] -= 1e-5;
        compute_pair_certified(&mut slot, &mut out, &g, &travel, &p, 1e-6, &mut sc);
        assert!(slot.active && slot.area > 0.0);
    }

    /// Every contact evaluated from its held topology ([`crate::geometry::topology`]) in a
    /// dense, jostling packing of polygons of 3 to 8, 13 and 64 sides equals a fresh clipping of
    /// the same positions: area, force point and normal, up to rounding.
    #[test]
    fn held_topologies_match_a_fresh_clipping_in_a_moving_packing() {
        use crate::geometry::{polygon_overlap, Scratch};
        use crate::world::{BoxWalls, World, WorldConfig};
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (r, cols, rows) = (0.0025, 14, 14);
        // circumcircles overlap by 8 % of the diameter: contacts from the first step, none deep
        let pitch = 2.0 * r * 0.92;
        let mut init = Vec::new();
        for row in 0..rows {
            for col in 0..cols {
                let sides = [3, 4, 5, 6, 7, 8, 13, 64][rng.random_range(0..8)];
                init.push(GrainInit {
                    sides,
                    // round grains somewhat smaller: their circumcircles are nearly filled
                    radius: if sides > 8 { 0.955 * r } else { r },
                    x: (col as f64 + 0.5 + 0.5 * (row % 2) as f64) * pitch,
                    y: (row as f64 + 0.5) * pitch * 0.87,
                    angle: rng.random_range(-3.2..3.2),
                });
            }
        }
        let cfg = WorldConfig {
            params: MaterialParams::table_i(0.5),
            dt: 1e-6,
            gravity: 9.81,
            walls: BoxWalls { left: -0.1 * r, right: (cols as f64 + 0.6) * pitch, bottom: 0.0, top: rows as f64 * pitch },
            threads: 1,
        };
        let mut w = World::new(cfg, &init).unwrap();
        for k in 0..init.len() {
            w.set_velocity(k, [rng.random_range(-0.05..0.05), rng.random_range(-0.05..0.05), rng.random_range(-5.0..5.0)]);
        }
        let mut s = Scratch::default();
        let (mut held, mut contacts) = (0usize, 0usize);
        for _ in 0..1500 {
            let before: Vec<(bool, f64, [f64; 3])> =
                w.nl.pairs.iter().map(|p| (p.active, p.clear_until, p.anchor)).collect();
            let rebuilds = w.nl.rebuilds;
            w.step().unwrap();
            if w.nl.rebuilds != rebuilds {
                continue; // a new list: its slots are not those of `before`
            }
            let g = &w.grains;
            for (p, &(active, until, anchor)) in w.nl.pairs.iter().zip(&before) {
                let (i, j) = (p.i as usize, p.j as usize);
                contacts += p.active as usize;
                let was = PairSlot { clear_until: until, anchor, ..*p };
                if !(active && until > 0.0 && topology_holds(&was, g, g.radius[j])) {
                    continue;
                }
                held += 1;
                let o = polygon_overlap(&g.polygon(i), &g.polygon(j), &mut s).expect("a held contact overlaps");
                assert!(p.active);
                // the same exact vertices, computed by other operations: each carries a few ulp
                // of its coordinates (≲ r·ε), which move the area by at most that times the
                // perimeter (< 4r), so |ΔA| ≲ 4·r²·ε·(a few) < 1e-14·r²
                assert!((p.area - o.area).abs() <= 1e-14 * r * r, "area {} vs {}", p.area, o.area);
                assert!((p.p[0] - o.centroid[0]).abs() <= 1e-15 && (p.p[1] - o.centroid[1]).abs() <= 1e-15);
                // n = (t_y, −t_x), or the line of centres where the chords give no tangent
                // (e.g. four crossings joined by straight pieces)
                let n = match o.tangent {
                    Some(t) => [t[1], -t[0]],
                    None => {
                        let (dx, dy) = (g.pos[j][0] - g.pos[i][0], g.pos[j][1] - g.pos[i][1]);
                        let d = dx.hypot(dy);
                        [dx / d, dy / d]
                    }
                };
                assert!((p.n[0] - n[0]).abs() <= 1e-9 && (p.n[1] - n[1]).abs() <= 1e-9, "n {:?} vs {n:?}", p.n);
            }
        }
        // most contact evaluations of the run took the held topology
        assert!(held * 2 > contacts, "{held} of {contacts} contact evaluations held");
    }
}
