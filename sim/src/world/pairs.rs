//! Narrow phase and contact law of one grain–grain pair.
//!
//! For a candidate (i, j): bounding-circle reject, exact overlap ([`crate::geometry::polygon_overlap`]) giving
//! A, P and t; n = (t_y, −t_x) from i into j (if ∂A and ∂B do not cross, n falls back to the
//! direction of the centres); then F_N from [`normal_force`] with Ȧ = (A − A_prev)/Δt, F_T from
//! [`cundall_strack`] with v_T = (v_j + ω_j × r_j − v_i − ω_i × r_i)·t, the force by i on j
//! F = F_N n + (F_T + F_T,visc) t with the tangential dashpot F_T,visc = −β_T·γ√(m Y)·(w/l)·v_T
//! ([`TANGENTIAL_DAMPING_RATIO`]; outside the Coulomb cap, so also active at μ = 0), and the torques τ_i = r_i × (−F), τ_j = r_j × F. The history (F_T, A) is
//! stored in the pair's own slot, so pairs can be evaluated in any order or in parallel.

use super::grains::Grains;
use super::neighbors::PairSlot;
use crate::contact::params::DEFAULT_TANGENTIAL_DAMPING_RATIO;
use crate::contact::{characteristic_length, cundall_strack, normal_force, MaterialParams};

/// β_T of the tangential contact dashpot (see
/// [`crate::contact::params::DEFAULT_TANGENTIAL_DAMPING_RATIO`] for the physics and why the
/// area law needs it).
pub const TANGENTIAL_DAMPING_RATIO: f64 = DEFAULT_TANGENTIAL_DAMPING_RATIO;
use crate::geometry::overlap::polygon_overlap_hinted;
use crate::geometry::{PolygonRef, Scratch};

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
    let (i, j) = (slot.i as usize, slot.j as usize);
    let (pi, pj) = (g.pos[i], g.pos[j]);
    let (ri, rj) = (g.radius[i], g.radius[j]);
    let (dx, dy) = (pj[0] - pi[0], pj[1] - pi[1]);
    let d2 = dx * dx + dy * dy;
    if d2 >= (ri + rj) * (ri + rj) {
        if slot.active || slot.a_prev != 0.0 {
            open(slot, out);
        }
        return 0.0;
    }
    let a = PolygonRef {
        c: [pi[0], pi[1]],
        r: ri,
        theta: g.theta[i],
        cs: [pi[2], pi[3]],
        unit: &g.shapes[g.shape[i] as usize],
    };
    let b = PolygonRef {
        c: [pj[0], pj[1]],
        r: rj,
        theta: g.theta[j],
        cs: [pj[2], pj[3]],
        unit: &g.shapes[g.shape[j] as usize],
    };
    // a contact of the last step almost always persists: skip the separation pre-test for it
    let Some(o) = polygon_overlap_hinted(&a, &b, s, slot.active) else {
        open(slot, out);
        return 0.0;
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
}
