//! Step 6 — grain and cell stresses (paper Eqs. 2 and 3), compression positive.
//!
//! ## Grain stress
//! Paper Eq. 2 reads σ_p = (1/A_p) Σ_p' l_pp' ⊗ f_p'p with l_pp' from the centroid of p to the
//! contact with p' and f_p'p the force exerted by p' on p. For a grain squeezed between two
//! neighbours, l and f point in opposite directions and l ⊗ f is negative: that sum is
//! tension-positive. We report **compression positive**:
//!
//!   σ_p = −(1/A_p) Σ_c l_c ⊗ f_c,   l_c = P_c − r_p,   (l ⊗ f)_ab = l_a f_b   [N/m]
//!
//! with r_p the centre of mass. In the contact convention of `/contacts`, the force by i on j is
//! F = F_N n + F_T t (t = (−n_y, n_x)), so grain i receives −F and grain j receives +F:
//! M_i += (P − r_i) ⊗ F and M_j −= (P − r_j) ⊗ F, σ_p = sym(M_p)/A_p, sym(M) = (M + Mᵀ)/2.
//! Only kept contacts (see [`crate::rattlers`]) enter.
//!
//! ## Cell stress
//! Paper Eq. 3: σ_c = Σ_{p∈c} A_pc σ_p / Σ_{p∈c} A_pc ([`CellWeight::Quadron`], default). The
//! 2022 disc-study code weights by the grain's whole area A_p instead ([`CellWeight::Grain`]).
//!
//! ## Boundary identity
//! Summing M_p over kept grains, the internal contacts cancel (same point, opposite forces):
//!
//!   Σ_p A_p σ_p = sym[ Σ_wall P ⊗ F_wall + Σ_p r_p ⊗ F_net,p ],
//!
//! F_wall = force by the grain on the wall, F_net,p = net contact force on p (0 in static
//! equilibrium). For a box of width W and height H, Σ_wall P ⊗ F_wall has xx = W·F_side and
//! yy = H·F_top, i.e. the wall pressures times the box area. [`stress_identity`] returns all terms.

use crate::load::FrameView;

/// 2×2 tensor, row-major: [xx, xy, yx, yy].
pub type Tensor = [f64; 4];

/// How grain stresses are weighted in a cell stress.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
pub enum CellWeight {
    /// A_pc, the quadron area of p in c (paper Eq. 3).
    #[default]
    Quadron,
    /// A_p, the grain's whole area (2022 disc-study code).
    Grain,
}

/// The per-contact sums of a frame, from one pass over the kept contacts: the unnormalised grain
/// moments M_p = −Σ l ⊗ f (compression positive) [N·m], full tensors, and the two contact sums
/// of the boundary identity (net force per grain, Σ_wall P ⊗ F_wall). One pass computes each
/// contact's force once (three passes did it three times); every sum still takes its terms in
/// contact order, so the values are those of separate passes, bit for bit.
#[derive(Clone, Debug, Default)]
pub struct ContactSums {
    /// M_p per grain [N·m].
    pub moments: Vec<Tensor>,
    /// Net contact force on each grain \[N\].
    pub fnet: Vec<[f64; 2]>,
    /// B = Σ_wall P ⊗ F_wall, F_wall = force by the grain on the wall [N·m].
    pub boundary: Tensor,
}

/// [`ContactSums`] over the kept contacts (`active_contact`).
#[multiversion::multiversion(targets("x86_64+avx2+bmi1+bmi2+fma+lzcnt+popcnt+movbe+f16c"))]
pub fn contact_sums(v: &FrameView, active_contact: &[bool]) -> ContactSums {
    let n = v.n;
    let mut m_vec = vec![[0.0; 4]; n];
    let mut fnet_vec = vec![[0.0f64; 2]; n];
    // per-grain columns resliced to n: one bounds check of a grain index serves all four
    let (m, fnet) = (&mut m_vec[..n], &mut fnet_vec[..n]);
    let (gx, gy) = (&v.x[..n], &v.y[..n]);
    let mut b = [0.0; 4];
    // the contact columns resliced to m: no bounds check per column and contact
    let mm = v.m();
    let (ci, cj, active) = (&v.ci[..mm], &v.cj[..mm], &active_contact[..mm]);
    let (px, py, nx, ny, fnorm, ftan) = (&v.px[..mm], &v.py[..mm], &v.nx[..mm], &v.ny[..mm], &v.fnorm[..mm], &v.ftan[..mm]);
    for k in 0..mm {
        if !active[k] {
            continue;
        }
        let f = crate::load::contact_force(fnorm[k], ftan[k], nx[k], ny[k]);
        let p = [px[k] as f64, py[k] as f64];
        let i = ci[k] as usize;
        let c = [gx[i] as f64, gy[i] as f64];
        let l = [p[0] - c[0], p[1] - c[1]];
        let mi = &mut m[i];
        mi[0] += l[0] * f[0];
        mi[1] += l[0] * f[1];
        mi[2] += l[1] * f[0];
        mi[3] += l[1] * f[1];
        fnet[i][0] -= f[0];
        fnet[i][1] -= f[1];
        let j = cj[k] as usize;
        if j < n {
            let c = [gx[j] as f64, gy[j] as f64];
            let l = [p[0] - c[0], p[1] - c[1]];
            let mj = &mut m[j];
            mj[0] -= l[0] * f[0];
            mj[1] -= l[0] * f[1];
            mj[2] -= l[1] * f[0];
            mj[3] -= l[1] * f[1];
            fnet[j][0] += f[0];
            fnet[j][1] += f[1];
        } else {
            b[0] += p[0] * f[0];
            b[1] += p[0] * f[1];
            b[2] += p[1] * f[0];
            b[3] += p[1] * f[1];
        }
    }
    ContactSums { moments: m_vec, fnet: fnet_vec, boundary: b }
}

/// Symmetric stress (xx, xy, yy) of a moment divided by an area.
#[inline]
pub fn sym_over(m: &Tensor, area: f64) -> [f64; 3] {
    [m[0] / area, 0.5 * (m[1] + m[2]) / area, m[3] / area]
}

/// Principal values and derived measures of a symmetric 2D stress.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Principal {
    /// σ1 ≥ σ2 [N/m].
    pub s1: f64,
    pub s2: f64,
    /// p = (σ1 + σ2)/2 [N/m].
    pub p: f64,
    /// h = (σ1 − σ2)/(σ1 + σ2) [-].
    pub h: f64,
    /// σ1/σ2 [-].
    pub ratio: f64,
    /// θs, angle of the major principal axis (σ1) from +x, in (−90°, 90°] \[deg\].
    pub theta_deg: f64,
}

/// Principal decomposition of (σxx, σxy, σyy).
#[inline(always)] // in both copies of `analyze_frame` (see `crate::cpu`)
pub fn principal(s: [f64; 3]) -> Principal {
    let [xx, xy, yy] = s;
    let c = 0.5 * (xx + yy);
    let d = 0.5 * (xx - yy);
    let r = (d * d + xy * xy).sqrt();
    let (s1, s2) = (c + r, c - r);
    let theta = if r == 0.0 { 0.0 } else { 0.5 * crate::atan2::atan2(2.0 * xy, xx - yy) };
    Principal { s1, s2, p: c, h: r / c, ratio: s1 / s2, theta_deg: wrap_deg(theta.to_degrees()) }
}

/// Wrap an axial angle to (−90°, 90°] \[deg\].
///
/// `a % 180` is a libm `fmod` call (tens of ns, three per cell); for |a| < 180° — every angle
/// this crate wraps except differences of two wrapped angles near ±180° — it returns `a`
/// itself (fmod is exact and keeps the sign, −0 included), so it is skipped there. It is
/// skipped for NaN too (Δθ of every cell without an ellipse, half of them): fmod returns the
/// NaN operand itself (`(x·y)/(x·y)`), bit for bit.
pub fn wrap_deg(a: f64) -> f64 {
    let mut x = if !(a.abs() >= 180.0) { a } else { a % 180.0 };
    if x <= -90.0 {
        x += 180.0;
    } else if x > 90.0 {
        x -= 180.0;
    }
    x
}

/// All terms of the boundary identity Σ_p M_p = B + Σ_p r_p ⊗ F_net,p [N·m].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StressIdentity {
    /// Σ_p M_p over kept grains (= Σ_p A_p σ_p before symmetrisation).
    pub grains: Tensor,
    /// B = Σ_wall P ⊗ F_wall.
    pub boundary: Tensor,
    /// Σ_p r_p ⊗ F_net,p (vanishes in static equilibrium).
    pub imbalance: Tensor,
}

impl StressIdentity {
    /// max |grains − boundary − imbalance| / max(|boundary|, tiny): exact up to rounding.
    pub fn residual(&self) -> f64 {
        let scale = self.boundary.iter().chain(self.grains.iter()).fold(0.0f64, |a, x| a.max(x.abs())).max(1e-300);
        (0..4).map(|a| (self.grains[a] - self.boundary[a] - self.imbalance[a]).abs()).fold(0.0, f64::max) / scale
    }
}

/// Evaluate the boundary identity for a frame (used by the recorded-run end-to-end test).
pub fn stress_identity(v: &FrameView, active_grain: &[bool], active_contact: &[bool]) -> StressIdentity {
    contact_sums(v, active_contact).identity(v, active_grain)
}

impl ContactSums {
    /// The boundary identity over the kept grains `active_grain`.
    pub fn identity(&self, v: &FrameView, active_grain: &[bool]) -> StressIdentity {
        let mut grains = [0.0; 4];
        for g in 0..v.n {
            if active_grain[g] {
                for a in 0..4 {
                    grains[a] += self.moments[g][a];
                }
            }
        }
        let mut imbalance = [0.0; 4];
        for g in 0..v.n {
            if active_grain[g] {
                let r = v.centre(g);
                let f = self.fnet[g];
                imbalance[0] += r[0] * f[0];
                imbalance[1] += r[0] * f[1];
                imbalance[2] += r[1] * f[0];
                imbalance[3] += r[1] * f[1];
            }
        }
        StressIdentity { grains, boundary: self.boundary, imbalance }
    }
}

/// [`stress_identity`] of a recorded frame after rattler removal with `opts` — the entry point
/// for end-to-end tests on recorded runs. Returns the identity and the box area \[m²\], so
/// `boundary / box_area` is the mean stress implied by the walls.
pub fn frame_identity(frame: &quadron::model::Frame, opts: crate::rattlers::RattlerOptions) -> crate::Result<(StressIdentity, f64)> {
    let v = FrameView::new(frame)?;
    let r = crate::rattlers::find_rattlers(v.n, &v.ci, &v.cj, opts);
    let [l, rt, b, t] = v.bounds;
    Ok((stress_identity(&v, &r.active_grain, &r.active_contact), (rt - l) * (t - b)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn principal_of_diagonal_and_rotated() {
        let p = principal([3.0, 0.0, 1.0]);
        assert_eq!((p.s1, p.s2, p.p, p.h, p.ratio, p.theta_deg), (3.0, 1.0, 2.0, 0.5, 3.0, 0.0));
        let p = principal([1.0, 0.0, 3.0]);
        assert_eq!(p.theta_deg, 90.0);
        // σ1 = 3 along 45°: R diag(3,1) Rᵀ = [[2, 1], [1, 2]].
        let p = principal([2.0, 1.0, 2.0]);
        assert!((p.theta_deg - 45.0).abs() < 1e-12 && (p.s1 - 3.0).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn principal_reconstructs(s1 in 0.1f64..10.0, s2 in 0.1f64..10.0, th in -89.9f64..90.0) {
            let (a, b) = (s1.max(s2), s1.min(s2));
            let t = th.to_radians();
            let (c, s) = (t.cos(), t.sin());
            let xx = a * c * c + b * s * s;
            let yy = a * s * s + b * c * c;
            let xy = (a - b) * c * s;
            let p = principal([xx, xy, yy]);
            prop_assert!((p.s1 - a).abs() < 1e-9 && (p.s2 - b).abs() < 1e-9);
            if a - b > 1e-6 {
                prop_assert!(wrap_deg(p.theta_deg - th).abs() < 1e-6);
            }
        }

        #[test]
        fn wrap_skips_fmod_without_changing_a_bit(a in -179.999f64..179.999) {
            let mut x = a % 180.0;
            if x <= -90.0 {
                x += 180.0;
            } else if x > 90.0 {
                x -= 180.0;
            }
            prop_assert_eq!(wrap_deg(a).to_bits(), x.to_bits());
        }

        #[test]
        fn wrap_keeps_nan_bits_as_fmod_does(payload in 1u64..(1 << 51), negative in any::<bool>(), quiet in any::<bool>()) {
            // every NaN: quiet or signalling payload, either sign
            let bits = (u64::from(negative) << 63) | (0x7ff << 52) | (u64::from(quiet) << 51) | payload;
            let a = f64::from_bits(bits);
            let mut x = a % 180.0;
            if x <= -90.0 {
                x += 180.0;
            } else if x > 90.0 {
                x -= 180.0;
            }
            if quiet {
                prop_assert_eq!(wrap_deg(a).to_bits(), x.to_bits());
            } else {
                // fmod quiets a signalling NaN; wrap_deg returns it as it is (no such NaN is
                // ever computed: arithmetic results are quiet)
                prop_assert!(wrap_deg(a).is_nan() && x.is_nan());
            }
        }

        #[test]
        fn wrap_is_in_range(a in -1000.0f64..1000.0) {
            let w = wrap_deg(a);
            prop_assert!(w > -90.0 && w <= 90.0);
            prop_assert!(((a - w) / 180.0 - ((a - w) / 180.0).round()).abs() < 1e-9);
        }
    }
}
