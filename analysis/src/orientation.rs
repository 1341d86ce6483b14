//! Step 8 — orientation of a cell relative to its stress (paper Sec. III, Eq. 6 and after).
//!
//! Δθ = θc − θs, wrapped to (−90°, 90°] (both are axial angles), and the stability measure
//!
//!   τ = (σ1 − σ2) sin(2Δθ) / [2(σ1 + σ2)]   [-]
//!
//! (the off-diagonal stress over the trace in the frame of the ellipse's major axis), plus τ/p
//! [m/N] with p = (σ1 + σ2)/2, the quantity of the paper's Δθ–τ/p scatter plot.

use crate::stress::{wrap_deg, Principal};

/// Orientation measures of one cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orientation {
    /// Δθ in (−90°, 90°] [deg].
    pub dtheta_deg: f64,
    /// τ [-].
    pub tau: f64,
    /// τ/p [m/N].
    pub tau_over_p: f64,
}

/// Orientation of a cell with major-axis angle `theta_c_deg` and principal stress `s`.
pub fn orientation(theta_c_deg: f64, s: &Principal) -> Orientation {
    let d = wrap_deg(theta_c_deg - s.theta_deg);
    let tau = (s.s1 - s.s2) * (2.0 * d.to_radians()).sin() / (2.0 * (s.s1 + s.s2));
    Orientation { dtheta_deg: d, tau, tau_over_p: tau / s.p }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stress::principal;

    #[test]
    fn aligned_and_45_degrees() {
        let s = principal([3.0, 0.0, 1.0]); // θs = 0, h = 0.5
        let o = orientation(0.0, &s);
        assert_eq!((o.dtheta_deg, o.tau), (0.0, 0.0));
        let o = orientation(45.0, &s);
        assert!((o.tau - 0.25).abs() < 1e-15); // (3−1)·1/(2·4)
        assert!((o.tau_over_p - 0.125).abs() < 1e-15);
        // wrap: θc = 80°, θs = −80° → Δθ = −20°
        let s = principal([1.0, -0.5, 0.0]);
        let o = orientation(s.theta_deg + 170.0, &s);
        assert!((o.dtheta_deg + 10.0).abs() < 1e-9);
    }
}
