//! atan2 inlined, for the two angles of every cell (θs of its stress, θc of its ellipse).
//!
//! glibc's `atan2` is correctly rounded, and it is a call of ≈ 75 instructions with branches on
//! the operands' exponents: 5.5 % of `cells analyze`'s time on the bench file (perf, one
//! thread). [`atan2`] here reduces the ratio of the smaller to the larger operand to
//! t ∈ [0, 1], then to |t'| ≤ 0.66 with atan(t) = π/4 + atan((t − 1)/(t + 1)) for t > 0.66,
//! and evaluates atan(t') = t' + t'³ P(t'²)/Q(t'²) with the degree-4/5 rational approximation
//! of S. L. Moshier's *Methods and Programs for Mathematical Functions* (1989; Cephes `atan`,
//! relative error ≤ 2e-16 on that interval). The octant is restored with π/2 and π split into
//! two doubles. Its error is within 2 ulp of the correctly rounded value (the tests check
//! that against libm over the whole plane); angles are written to the tables as f32 degrees,
//! 2⁻²⁹ of a degree being far below their resolution.
//!
//! Zero, infinite and NaN operands go to libm, so every special case (signed zeros, ±π at
//! x = −0, NaN payloads) is libm's own; so do operands both below 1e-290.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// fl(π/2) + PIO2_LO ≈ π/2 to twice the precision (PIO2_LO = π/2 − fl(π/2)).
const PIO2_LO: f64 = 6.123233995736766e-17;
/// fl(π) + PI_LO ≈ π to twice the precision.
const PI_LO: f64 = 1.2246467991473532e-16;
/// Numerator and denominator (leading 1 implied) of atan(t) = t + t³ P(t²)/Q(t²), |t| ≤ 0.66.
const P: [f64; 5] = [-8.750608600031904122785e-1, -1.615753718733365076637e1, -7.500855792314704667340e1, -1.228866684490136173410e2, -6.485021904942025371773e1];
const Q: [f64; 5] = [2.485846490142306297962e1, 1.650270098316988542046e2, 4.328810604912902668951e2, 4.853903996359136964868e2, 1.945506571482613964425e2];

/// atan(t) for |t| ≤ 0.66 \[rad\].
#[inline]
fn atan_small(t: f64) -> f64 {
    let z = t * t;
    let p = (((P[0] * z + P[1]) * z + P[2]) * z + P[3]) * z + P[4];
    let q = ((((z + Q[0]) * z + Q[1]) * z + Q[2]) * z + Q[3]) * z + Q[4];
    t + t * (z * p / q)
}

/// The angle of (x, y) from +x in (−π, π] \[rad\], as `y.atan2(x)` to within 2 ulp.
#[inline(always)] // in both copies of `analyze_frame` (see `crate::cpu`)
pub fn atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = if ay > ax { (ax, ay) } else { (ay, ax) };
    // zeros, infinities, NaN (a NaN fails the comparison): libm's special cases; and operands
    // so small that 0.66 · hi below loses its digits (subnormal)
    if !(lo > 0.0 && hi < f64::INFINITY && hi > 1e-290) {
        return y.atan2(x);
    }
    // a = atan(lo / hi) ∈ [0, π/4]
    let a = if lo <= 0.66 * hi { atan_small(lo / hi) } else { FRAC_PI_4 + (atan_small((lo - hi) / (lo + hi)) + 0.5 * PIO2_LO) };
    // the first quadrant, then the second, then the sign of y
    let b = if ay > ax { (FRAC_PI_2 - a) + PIO2_LO } else { a };
    let c = if x < 0.0 { (PI - b) + PI_LO } else { b };
    c.copysign(y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Distance in units in the last place of `b`.
    fn ulps(a: f64, b: f64) -> f64 {
        let ulp = f64::from_bits(b.abs().to_bits() + 1) - b.abs();
        (a - b).abs() / ulp
    }

    fn check(y: f64, x: f64) {
        let (f, l) = (atan2(y, x), y.atan2(x));
        if l.is_nan() {
            assert!(f.is_nan(), "atan2({y:e}, {x:e}) = {f:e}, libm NaN");
        } else {
            assert!(ulps(f, l) <= 2.0, "atan2({y:e}, {x:e}) = {f:e}, libm {l:e}: {} ulp", ulps(f, l));
            assert_eq!(f.is_sign_negative(), l.is_sign_negative(), "atan2({y:e}, {x:e})");
        }
    }

    #[test]
    fn special_cases_are_libms() {
        let v = [0.0, -0.0, 1.0, -1.0, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, f64::MIN_POSITIVE, 5e-324, f64::MAX];
        for &y in &v {
            for &x in &v {
                let (f, l) = (atan2(y, x), y.atan2(x));
                if l.is_nan() {
                    assert!(f.is_nan());
                } else if y == 0.0 || x == 0.0 || y.is_infinite() || x.is_infinite() {
                    assert_eq!(f.to_bits(), l.to_bits(), "atan2({y:e}, {x:e})");
                } else {
                    check(y, x);
                }
            }
        }
    }

    #[test]
    fn axes_diagonals_and_the_reduction_boundary() {
        for &(y, x) in &[(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0), (0.66, 1.0), (1.0, 0.66), (-0.66, -1.0), (1e-300, 1.0), (1.0, 1e-300), (1.0, -1e-300), (3.0, 4.0)] {
            check(y, x);
        }
        // just above and below t = 0.66 and t = 1
        let t = 0.66f64;
        for k in -4i64..=4 {
            let tt = f64::from_bits((t.to_bits() as i64 + k) as u64);
            check(tt, 1.0);
            check(1.0, -tt);
            check(1.0 + k as f64 * f64::EPSILON, 1.0);
        }
    }

    proptest! {
        #[test]
        fn within_two_ulp_of_libm_over_the_plane(a in -3.14159f64..3.14159, r in -30.0f64..30.0) {
            let m = 10f64.powf(r);
            check(m * a.sin(), m * a.cos());
        }

        #[test]
        fn within_two_ulp_of_libm_for_any_bits(y in any::<f64>(), x in any::<f64>()) {
            check(y, x);
        }

        #[test]
        fn within_two_ulp_of_libm_near_the_diagonals(t in 0.5f64..1.5, sy in any::<bool>(), sx in any::<bool>()) {
            let (y, x) = (if sy { -t } else { t }, if sx { -1.0 } else { 1.0 });
            check(y, x);
        }
    }
}
