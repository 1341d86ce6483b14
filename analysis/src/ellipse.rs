//! Step 7 — the ellipse closest to a cell's contacts (paper Sec. III, after Jiang et al. 2022).
//!
//! **Method.** For a cell of order k ≥ 4 with contact points P_i and centroid ρ_c (the one of
//! [`crate::quadrons`]), let d_i = (P_i − ρ_c)/s, s the RMS of |P_i − ρ_c| (scale only). We fit
//! the *centred* conic A x² + B xy + C y² = 1 by linear least squares,
//! min Σ_i (A x_i² + B x_i y_i + C y_i² − 1)², written in the rotation-invariant basis
//! u = (A + C)/2, v = (A − C)/2, w = B/2 with regressors (x² + y², x² − y², 2xy), and solved with
//! Cramer's rule on the 3×3 normal matrix N — provided the fit is determined: λ_min(N) ≥
//! [`COND_MIN`] λ_max(N). Points near a centred parallelogram (the k = 4 cells of a square lattice,
//! and any k = 4 cell whose contacts sit near the midpoints of its grain quadrilateral, by
//! Varignon's theorem) leave a one-parameter family of ellipses (almost) undetermined; the
//! least-squares conic is then set by noise, and we use the fallback below instead.
//! If the conic is an ellipse (both eigenvalues λ_min ≤ λ_max of [[A, B/2], [B/2, C]] positive),
//! α = √(λ_max/λ_min) ≥ 1, semi-axes a = s/√λ_min, b = s/√λ_max, and θc is the direction of
//! the eigenvector of λ_min (the major axis).
//!
//! **Fallback** (flag [`ELLIPSE_FALLBACK`]): for k = 4 always — three conic parameters from four
//! points nearly interpolate them, and on a recorded 80-hexagon run that conic had median α 2.8
//! but 10 % of cells above α = 22 and a maximum of 1800, while the moment ellipse of the same
//! cells is bounded — and for k ≥ 5 if the fit is undetermined or a hyperbola, parabola or empty:
//! the
//! second-moment ellipse of the d_i: with S = ⟨d dᵀ⟩ and eigenvalues μ_1 ≥ μ_2,
//! α = √(μ_1/μ_2), θc along μ_1, semi-axes √(2μ) s (exact for points spread evenly on an
//! ellipse). If μ_2 ≈ 0 (collinear points) or k < 4 there is no ellipse ([`NO_ELLIPSE`], NaN).
//!
//! θc is an axial angle in (−90°, 90°] measured from +x.
//!
//! Both estimates recover an ellipse exactly from points spread evenly on it; the fallback share
//! is highest for k = 4 (see the `flags` column).

use crate::atan2::atan2;
use crate::cells::{ELLIPSE_FALLBACK, NO_ELLIPSE};
use crate::stress::wrap_deg;

/// A fitted ellipse.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ellipse {
    /// Aspect ratio α = a/b ≥ 1 [-].
    pub alpha: f64,
    /// Major-axis angle θc in (−90°, 90°] \[deg\].
    pub theta_deg: f64,
    /// Semi-major and semi-minor axes a ≥ b \[m\].
    pub a: f64,
    pub b: f64,
    /// [`ELLIPSE_FALLBACK`], [`NO_ELLIPSE`] or 0.
    pub flags: u16,
}

impl Ellipse {
    /// The "no ellipse" value.
    pub const NONE: Ellipse = Ellipse { alpha: f64::NAN, theta_deg: f64::NAN, a: f64::NAN, b: f64::NAN, flags: NO_ELLIPSE };
}

/// Fit the ellipse to the points (xs, ys) around the centre (cx, cy), in f64 whatever the
/// points' type (`cells analyze` passes the cells' f32 vertex columns: an interior cell's
/// vertices are contact points, which the record stores as f32, so no bit is lost).
#[inline(always)] // in both copies of `analyze_frame` (see `crate::cpu`)
pub fn fit<T: Copy + Into<f64>>(xs: &[T], ys: &[T], cx: f64, cy: f64) -> Ellipse {
    let k = xs.len();
    if k < 4 {
        return Ellipse::NONE;
    }
    let mut r2 = 0.0;
    for i in 0..k {
        r2 += (xs[i].into() - cx).powi(2) + (ys[i].into() - cy).powi(2);
    }
    let s = (r2 / k as f64).sqrt();
    if !(s > 0.0) {
        return Ellipse::NONE;
    }
    let inv = 1.0 / s;
    let mut nm = [[0.0f64; 3]; 3];
    let mut rhs = [0.0f64; 3];
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    // the normal equations only where they are used (k ≥ 5, see below); the moments always
    let conic = k >= 5;
    for i in 0..k {
        let (x, y) = ((xs[i].into() - cx) * inv, (ys[i].into() - cy) * inv);
        if conic {
            let r = [x * x + y * y, x * x - y * y, 2.0 * x * y];
            // N is symmetric: the upper triangle only (r[a] r[b] and r[b] r[a] are the same float)
            for a in 0..3 {
                rhs[a] += r[a];
                for b in a..3 {
                    nm[a][b] += r[a] * r[b];
                }
            }
        }
        sxx += x * x;
        sxy += x * y;
        syy += y * y;
    }
    (nm[1][0], nm[2][0], nm[2][1]) = (nm[0][1], nm[0][2], nm[1][2]);
    // Conditioning of the fit: λ_min/λ_max of the normal matrix. Four points near a centred
    // parallelogram (any k = 4 cell whose contacts sit near the midpoints of its grain
    // quadrilateral, by Varignon's theorem) leave a one-parameter family of ellipses almost
    // undetermined, and the least-squares conic is then set by noise (α of 10–100).
    // k = 4: three parameters from four points nearly interpolate, and the conic through them
    // is as often a needle (α in the hundreds on recorded packings) as an ellipse → moments
    // (and the eigenvalues, an acos and two cos, are not needed).
    let well = conic && well_conditioned(nm);
    let q = if well { solve_normal(nm, rhs) } else { [f64::NAN; 3] };
    let [u, v, w] = q;
    // conic matrix [[u+v, w], [w, u−v]]: eigenvalues u ± √(v² + w²)
    let rr = (v * v + w * w).sqrt();
    let (lmin, lmax) = (u - rr, u + rr);
    if well && lmin > 0.0 && lmin.is_finite() {
        // eigenvector of λ_max at angle φ = ½ atan2(2w, 2v); the major axis is at φ + 90°
        let phi = if rr == 0.0 { -90.0 } else { 0.5 * atan2(w, v).to_degrees() };
        return Ellipse {
            alpha: (lmax / lmin).sqrt(),
            theta_deg: wrap_deg(phi + 90.0),
            a: s / lmin.sqrt(),
            b: s / lmax.sqrt(),
            flags: 0,
        };
    }
    // second-moment fallback
    let kf = k as f64;
    let (sxx, sxy, syy) = (sxx / kf, sxy / kf, syy / kf);
    let c = 0.5 * (sxx + syy);
    let r = (0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy).sqrt();
    let (m1, m2) = (c + r, c - r);
    if !(m2 > 1e-12 * m1) {
        return Ellipse::NONE;
    }
    let theta = if r == 0.0 { 0.0 } else { 0.5 * atan2(2.0 * sxy, sxx - syy).to_degrees() };
    Ellipse {
        alpha: (m1 / m2).sqrt(),
        theta_deg: wrap_deg(theta),
        a: (2.0 * m1).sqrt() * s,
        b: (2.0 * m2).sqrt() * s,
        flags: ELLIPSE_FALLBACK,
    }
}

/// Smallest accepted λ_min/λ_max of the 3×3 normal matrix of the conic fit (unit-RMS coordinates,
/// basis (x² + y², x² − y², 2xy)); below it the fit falls back to the second-moment ellipse.
pub const COND_MIN: f64 = 1e-3;

/// λ_min/λ_max > [`COND_MIN`] for the normal matrix N (symmetric, positive semi-definite),
/// decided by the closed-form eigenvalues ([`sym3_eigenvalues`]: an acos and two cos) only where
/// a cheap bound cannot settle it.
///
/// With c2 = λ1λ2 + λ1λ3 + λ2λ3 (the sum of N's principal 2×2 minors) and tr = λ1 + λ2 + λ3,
/// λ_min = det/(λ_mid λ_max) ≥ det/c2 and λ_max ≤ tr, so λ_min/λ_max ≥ det/(c2 tr). Where that
/// bound exceeds twice the threshold (and det > 1e-8 tr³, so det and c2 carry no cancellation
/// error), the eigenvalue test passes too: the closed form is accurate to ~1e-7 λ_max even near
/// a double eigenvalue, far inside the factor-2 margin. The decision is therefore the one the
/// eigenvalues alone make, bit for bit in the fitted values.
fn well_conditioned(nm: [[f64; 3]; 3]) -> bool {
    let c00 = nm[1][1] * nm[2][2] - nm[1][2] * nm[2][1];
    let c01 = nm[1][2] * nm[2][0] - nm[1][0] * nm[2][2];
    let c02 = nm[1][0] * nm[2][1] - nm[1][1] * nm[2][0];
    let det = nm[0][0] * c00 + nm[0][1] * c01 + nm[0][2] * c02;
    let tr = nm[0][0] + nm[1][1] + nm[2][2];
    let c2 = c00 + (nm[0][0] * nm[2][2] - nm[0][2] * nm[2][0]) + (nm[0][0] * nm[1][1] - nm[0][1] * nm[1][0]);
    if det > 1e-8 * tr * tr * tr && det > 2.0 * COND_MIN * c2 * tr {
        return true;
    }
    let ev = sym3_eigenvalues(nm);
    ev[2] > COND_MIN * ev[0]
}

/// Eigenvalues of a symmetric 3×3 matrix, descending (closed form, Smith 1961).
pub fn sym3_eigenvalues(a: [[f64; 3]; 3]) -> [f64; 3] {
    let p1 = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    let q = (a[0][0] + a[1][1] + a[2][2]) / 3.0;
    let p2 = (a[0][0] - q).powi(2) + (a[1][1] - q).powi(2) + (a[2][2] - q).powi(2) + 2.0 * p1;
    if p2 <= 1e-300 {
        return [q, q, q];
    }
    let p = (p2 / 6.0).sqrt();
    let b = |i: usize, j: usize| (a[i][j] - if i == j { q } else { 0.0 }) / p;
    let det = b(0, 0) * (b(1, 1) * b(2, 2) - b(1, 2) * b(2, 1)) - b(0, 1) * (b(1, 0) * b(2, 2) - b(1, 2) * b(2, 0))
        + b(0, 2) * (b(1, 0) * b(2, 1) - b(1, 1) * b(2, 0));
    let r = (0.5 * det).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let l1 = q + 2.0 * p * phi.cos();
    let l3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    [l1, 3.0 * q - l1 - l3, l3]
}

/// Least-squares solution of the normal equations N q = b: Cramer's rule when N is well
/// conditioned (the common case, cheap), else the pseudo-inverse from [`sym3_eigen`] with
/// eigenvalues below 1e-9 of the largest dropped (minimum-norm solution).
fn solve_normal(nm: [[f64; 3]; 3], rhs: [f64; 3]) -> [f64; 3] {
    let c00 = nm[1][1] * nm[2][2] - nm[1][2] * nm[2][1];
    let c01 = nm[1][2] * nm[2][0] - nm[1][0] * nm[2][2];
    let c02 = nm[1][0] * nm[2][1] - nm[1][1] * nm[2][0];
    let det = nm[0][0] * c00 + nm[0][1] * c01 + nm[0][2] * c02;
    let tr = nm[0][0] + nm[1][1] + nm[2][2];
    // λ_min/λ_max ≥ det/tr³: above 1e-8 Cramer is accurate and no eigenvalue would be dropped
    if det > 1e-8 * tr * tr * tr {
        let c11 = nm[0][0] * nm[2][2] - nm[0][2] * nm[2][0];
        let c12 = nm[0][1] * nm[2][0] - nm[0][0] * nm[2][1];
        let c22 = nm[0][0] * nm[1][1] - nm[0][1] * nm[1][0];
        // N symmetric: inverse = adjugate / det (adjugate symmetric)
        let inv = [[c00, c01, c02], [c01, c11, c12], [c02, c12, c22]];
        let mut q = [0.0; 3];
        for a in 0..3 {
            q[a] = (inv[a][0] * rhs[0] + inv[a][1] * rhs[1] + inv[a][2] * rhs[2]) / det;
        }
        return q;
    }
    let (vals, vecs) = sym3_eigen(nm);
    let vmax = vals.iter().fold(0.0f64, |a, &x| a.max(x.abs()));
    let mut q = [0.0f64; 3];
    for c in 0..3 {
        if vals[c].abs() > 1e-9 * vmax {
            let proj = (0..3).map(|a| vecs[a][c] * rhs[a]).sum::<f64>() / vals[c];
            for a in 0..3 {
                q[a] += proj * vecs[a][c];
            }
        }
    }
    q
}

/// Eigen-decomposition of a symmetric 3×3 matrix by cyclic Jacobi rotations: eigenvalues and
/// eigenvectors as columns of the returned matrix.
pub fn sym3_eigen(mut a: [[f64; 3]; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _sweep in 0..32 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        let diag = a[0][0].abs() + a[1][1].abs() + a[2][2].abs();
        if off <= 1e-17 * diag || off == 0.0 {
            break;
        }
        for (p, q) in [(0usize, 1usize), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for r in 0..3 {
                let (arp, arq) = (a[r][p], a[r][q]);
                a[r][p] = c * arp - s * arq;
                a[r][q] = s * arp + c * arq;
            }
            for r in 0..3 {
                let (apr, aqr) = (a[p][r], a[q][r]);
                a[p][r] = c * apr - s * aqr;
                a[q][r] = s * apr + c * aqr;
            }
            for r in 0..3 {
                let (vrp, vrq) = (v[r][p], v[r][q]);
                v[r][p] = c * vrp - s * vrq;
                v[r][q] = s * vrp + c * vrq;
            }
        }
    }
    ([a[0][0], a[1][1], a[2][2]], v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn on_ellipse(a: f64, b: f64, th_deg: f64, k: usize, phase: f64) -> (Vec<f64>, Vec<f64>) {
        let t = th_deg.to_radians();
        (0..k)
            .map(|i| {
                let s = phase + 2.0 * std::f64::consts::PI * i as f64 / k as f64;
                let (x, y) = (a * s.cos(), b * s.sin());
                (1.0 + x * t.cos() - y * t.sin(), 2.0 + x * t.sin() + y * t.cos())
            })
            .unzip()
    }

    #[test]
    fn square_cell_is_a_circle() {
        let (xs, ys) = (vec![1.0, 0.0, -1.0, 0.0], vec![0.0, 1.0, 0.0, -1.0]);
        // five points of a regular pentagon: the conic fit itself
        let (px, py): (Vec<f64>, Vec<f64>) = (0..5).map(|i| { let t = 1.2566370614359172 * i as f64; (t.cos(), t.sin()) }).unzip();
        let e = fit(&px, &py, 0.0, 0.0);
        assert_eq!(e.flags, 0);
        assert!((e.alpha - 1.0).abs() < 1e-12 && (e.a - 1.0).abs() < 1e-12, "{e:?}");
        let e = fit(&xs, &ys, 0.0, 0.0);
        assert_eq!(e.flags, ELLIPSE_FALLBACK, "k = 4 uses the moment ellipse");
        assert!((e.alpha - 1.0).abs() < 1e-12 && (e.a - 1.0).abs() < 1e-12, "{e:?}");
        // a near-parallelogram must not produce a needle
        let e = fit(&[1.0, 0.001, -1.0, 0.0], &[0.0, 1.0, 0.002, -1.0], 0.0, 0.0);
        assert!(e.alpha < 1.1, "{e:?}");
    }

    #[test]
    fn too_few_or_collinear() {
        assert_eq!(fit(&[0.0, 1.0, 2.0], &[0.0; 3], 1.0, 0.0).flags, NO_ELLIPSE);
        let e = fit(&[0.0, 1.0, 2.0, 3.0], &[0.0; 4], 1.5, 0.0);
        assert_eq!(e.flags & NO_ELLIPSE, NO_ELLIPSE);
    }

    #[test]
    fn closed_form_eigenvalues() {
        let m = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 1.0]];
        let (l, _) = sym3_eigen(m);
        let mut l = l.to_vec();
        l.sort_by(|a, b| b.total_cmp(a));
        let c = sym3_eigenvalues(m);
        for i in 0..3 {
            assert!((l[i] - c[i]).abs() < 1e-12, "{l:?} {c:?}");
        }
    }

    proptest! {
        #[test]
        fn conditioning_bound_agrees_with_the_eigenvalues(
            pts in proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0), 5..12),
            squash in 1e-4f64..1.0,
        ) {
            // normal matrices of real fits, from round to nearly degenerate
            let mut nm = [[0.0f64; 3]; 3];
            for &(x, y) in &pts {
                let y = y * squash;
                let r = [x * x + y * y, x * x - y * y, 2.0 * x * y];
                for a in 0..3 {
                    for b in 0..3 {
                        nm[a][b] += r[a] * r[b];
                    }
                }
            }
            let ev = sym3_eigenvalues(nm);
            prop_assert_eq!(well_conditioned(nm), ev[2] > COND_MIN * ev[0]);
        }
    }

    #[test]
    fn eigen_3x3() {
        let m = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 1.0]];
        let (l, v) = sym3_eigen(m);
        for c in 0..3 {
            for r in 0..3 {
                let mv: f64 = (0..3).map(|k| m[r][k] * v[k][c]).sum();
                assert!((mv - l[c] * v[r][c]).abs() < 1e-12);
            }
        }
    }

    proptest! {
        #[test]
        fn points_on_an_ellipse_are_recovered(a in 1.05f64..4.0, th in -89.0f64..90.0, k in 5usize..12, phase in 0.0f64..6.3) {
            let (xs, ys) = on_ellipse(a, 1.0, th, k, phase);
            let e = fit(&xs, &ys, 1.0, 2.0);
            prop_assert_eq!(e.flags & NO_ELLIPSE, 0);
            prop_assert!((e.alpha - a).abs() < 1e-8 * a, "{:?}", e);
            prop_assert!(wrap_deg(e.theta_deg - th).abs() < 1e-6, "{:?}", e);
            prop_assert!((e.a - a).abs() < 1e-8 && (e.b - 1.0).abs() < 1e-8);
            prop_assert!(e.theta_deg > -90.0 && e.theta_deg <= 90.0);
        }
    }
}
