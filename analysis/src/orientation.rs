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
    /// Δθ in (−90°, 90°] \[deg\].
    pub dtheta_deg: f64,
    /// τ [-].
    pub tau: f64,
    /// τ/p [m/N].
    pub tau_over_p: f64,
}

/// Orientation of a cell with major-axis angle `theta_c_deg` and principal stress `s`.
pub fn orientation(theta_c_deg: f64, s: &Principal) -> Orientation {
    let d = wrap_deg(theta_c_deg - s.theta_deg);
    let tau = (s.s1 - s.s2) * sin_or_nan(2.0 * d.to_radians()) / (2.0 * (s.s1 + s.s2));
    Orientation { dtheta_deg: d, tau, tau_over_p: tau / s.p }
}

/// `x.sin()`, without the libm call for NaN (Δθ of a cell without an ellipse, half of all
/// cells), for which libm returns the operand itself (`x / x`), bit for bit.
#[inline]
fn sin_or_nan(x: f64) -> f64 {
    if x.is_nan() { x } else { x.sin() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stress::principal;

    #[test]
    fn nan_sine_is_the_operand_as_in_libm() {
        // the quiet NaNs arithmetic produces: the default one, its negation, other payloads
        for bits in [0x7ff8_0000_0000_0000u64, 0xfff8_0000_0000_0000, 0x7ff8_0000_dead_beef, 0xfffc_0000_0000_0001] {
            let x = f64::from_bits(bits);
            assert_eq!(sin_or_nan(x).to_bits(), x.sin().to_bits(), "{bits:x}");
        }
        assert_eq!(sin_or_nan(0.3).to_bits(), 0.3f64.sin().to_bits());
    }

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
