//! Angles: wrapping and a cheap `atan2` with a bounded error.
//!
//! [`fast_atan2`] is used only to *locate* the vertex of a polygon nearest a direction (the
//! result is then checked against both neighbours, see [`super::overlap`]), so its small error
//! never changes the overlap. [`SELECT_MARGIN`] widens the angular window of the edge selection
//! against rounding.

use std::f64::consts::PI;

/// Safety margin \[rad\] added to angular windows computed with [`fast_atan2`]; the maximum
/// error of `fast_atan2` is below 1e-5 rad (tested).
pub const SELECT_MARGIN: f64 = 1e-3;

/// atan2(y, x) to within 1e-5 rad, in (−π, π]; a degree-11 odd minimax polynomial for atan on
/// [0, 1] and the usual octant reduction.
#[inline]
pub fn fast_atan2(y: f64, x: f64) -> f64 {
    octant_atan2(y, x, |a| {
        let s = a * a;
        a * (0.999_977_26
            + s * (-0.332_623_47
                + s * (0.193_543_46
                    + s * (-0.116_432_87 + s * (0.052_653_32 - s * 0.011_721_20)))))
    })
}

/// atan2(y, x) to within 2e-3 rad, in [−π, π]: the octant reduction of [`fast_atan2`] with
/// the short approximation atan a ≈ (π/4)·a − a(a − 1)(0.2447 + 0.0663 a) on [0, 1]
/// (max. error 1.5e-3 rad). Used only as the starting guess of a search that is exact whatever
/// the guess ([`super::overlap::select_chain`]); it is cheaper than [`fast_atan2`] (a
/// dependency chain of 3 instead of 6 multiply-adds after the division).
#[inline]
pub fn coarse_atan2(y: f64, x: f64) -> f64 {
    octant_atan2(y, x, |a| 0.25 * PI * a - a * (a - 1.0) * (0.2447 + 0.0663 * a))
}

/// The octant reduction shared by [`fast_atan2`] and [`coarse_atan2`]: `atan01` approximates
/// atan on [0, 1]; it is applied to min(|x|, |y|)/max(|x|, |y|) and the result is reflected
/// into the octant of (x, y). 0 at the origin.
#[inline(always)]
fn octant_atan2(y: f64, x: f64, atan01: impl Fn(f64) -> f64) -> f64 {
    let ax = x.abs();
    let ay = y.abs();
    let (mn, mx) = if ax < ay { (ax, ay) } else { (ay, ax) };
    if mx == 0.0 {
        return 0.0;
    }
    let mut r = atan01(mn / mx);
    if ay > ax {
        r = 0.5 * PI - r;
    }
    if x < 0.0 {
        r = PI - r;
    }
    if y < 0.0 {
        -r
    } else {
        r
    }
}

/// Wrap an angle to (−π, π].
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    if a > -PI && a <= PI {
        return a;
    }
    let w = a - 2.0 * PI * (a / (2.0 * PI)).round();
    if w <= -PI {
        w + 2.0 * PI
    } else if w > PI {
        w - 2.0 * PI
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_atan2_error_is_bounded() {
        let mut worst: f64 = 0.0;
        for k in 0..200_000 {
            let t = -PI + 2.0 * PI * (k as f64 + 0.5) / 200_000.0;
            let (y, x) = (3.0 * t.sin(), 3.0 * t.cos());
            worst = worst.max((fast_atan2(y, x) - y.atan2(x)).abs());
        }
        assert!(worst < 1e-5, "worst error {worst}");
        assert!(worst * 50.0 < SELECT_MARGIN);
        assert_eq!(fast_atan2(0.0, 0.0), 0.0);
    }

    #[test]
    fn coarse_atan2_error_is_bounded() {
        let mut worst: f64 = 0.0;
        for k in 0..200_000 {
            let t = -PI + 2.0 * PI * (k as f64 + 0.5) / 200_000.0;
            let (y, x) = (0.7 * t.sin(), 0.7 * t.cos());
            let c = coarse_atan2(y, x);
            assert!((-PI..=PI).contains(&c));
            worst = worst.max((c - y.atan2(x)).abs());
        }
        assert!(worst < 2e-3, "worst error {worst}");
        assert_eq!(coarse_atan2(0.0, 0.0), 0.0);
    }

    #[test]
    fn wrap_angle_range() {
        for &a in &[0.0, PI, -PI, 3.0 * PI, -3.0 * PI, 7.5, -7.5, 100.0, 1e-3] {
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            assert!(((a - w) / (2.0 * PI) - ((a - w) / (2.0 * PI)).round()).abs() < 1e-9);
        }
    }
}
