//! Histogram PDFs and the least-squares fit of a density to a binned PDF.
//!
//! A [`Histogram`] has `bins` equal bins on [lo, hi); the PDF of bin i is
//! count_i / (n_total · Δx), with n_total counting **all** finite values (those outside
//! [lo, hi) included), so the PDF integrates to the fraction inside the range.
//!
//! [`least_squares`] minimises Σ_i (f(x_i; a, b) − d_i)² over the bins (x_i = bin centre, d_i =
//! PDF) by Levenberg–Marquardt in (ln a, ln b) (keeps both positive) with a forward-difference
//! Jacobian. The covariance s²(JᵀJ)⁻¹ with s² = RSS/(bins − 2) is transformed back to (a, b) by
//! the delta method. No unit-mean constraint is imposed.

use super::fit::inverse_2x2;
use super::StatsError;

/// Equal-width histogram normalised as a PDF.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Histogram {
    pub lo: f64,
    pub hi: f64,
    /// Counts per bin.
    pub counts: Vec<u64>,
    /// Finite values seen (inside and outside the range).
    pub total: u64,
}

impl Histogram {
    /// Empty histogram with `bins` bins on [lo, hi).
    pub fn new(lo: f64, hi: f64, bins: usize) -> Self {
        assert!(hi > lo && bins > 0, "histogram needs hi > lo and bins > 0");
        Histogram { lo, hi, counts: vec![0; bins], total: 0 }
    }
    /// Histogram of a sample.
    pub fn of(x: &[f64], lo: f64, hi: f64, bins: usize) -> Self {
        let mut h = Self::new(lo, hi, bins);
        h.extend(x.iter().copied());
        h
    }
    /// Bin width Δx.
    pub fn width(&self) -> f64 {
        (self.hi - self.lo) / self.counts.len() as f64
    }
    /// Add values (NaN and ±∞ are ignored).
    pub fn extend(&mut self, x: impl IntoIterator<Item = f64>) {
        let (lo, w, nb) = (self.lo, self.width(), self.counts.len());
        for v in x {
            if !v.is_finite() {
                continue;
            }
            self.total += 1;
            if v >= lo {
                let b = ((v - lo) / w) as usize;
                if b < nb {
                    self.counts[b] += 1;
                } else if v == self.hi {
                    self.counts[nb - 1] += 1;
                }
            }
        }
    }
    /// Bin centres.
    pub fn centres(&self) -> Vec<f64> {
        let w = self.width();
        (0..self.counts.len()).map(|i| self.lo + (i as f64 + 0.5) * w).collect()
    }
    /// PDF per bin (NaN when the histogram is empty).
    pub fn pdf(&self) -> Vec<f64> {
        let norm = self.total as f64 * self.width();
        self.counts.iter().map(|&c| c as f64 / norm).collect()
    }
}

/// Least-squares fit of `f(a, b, x)` to the PDF of `hist`; returns the parameters and their
/// covariance (None if singular).
pub fn least_squares(
    hist: &Histogram,
    start: [f64; 2],
    f: impl Fn(f64, f64, f64) -> f64,
) -> Result<([f64; 2], Option<[[f64; 2]; 2]>), StatsError> {
    let xs = hist.centres();
    let ds = hist.pdf();
    let nb = xs.len();
    if nb < 3 || hist.total == 0 {
        return Err(StatsError::TooFewSamples { n: nb, need: 3 });
    }
    let model = |u: [f64; 2], x: f64| f(u[0].exp(), u[1].exp(), x);
    let rss = |u: [f64; 2]| xs.iter().zip(&ds).map(|(&x, &d)| (model(u, x) - d).powi(2)).sum::<f64>();
    let jac = |u: [f64; 2]| -> Vec<[f64; 2]> {
        let h = 1e-7;
        xs.iter()
            .map(|&x| {
                let f0 = model(u, x);
                [(model([u[0] + h, u[1]], x) - f0) / h, (model([u[0], u[1] + h], x) - f0) / h]
            })
            .collect()
    };
    let mut u = [start[0].ln(), start[1].ln()];
    let mut r0 = rss(u);
    let mut mu = 1e-3;
    for _ in 0..500 {
        let j = jac(u);
        let mut a = [[0.0; 2]; 2];
        let mut g = [0.0; 2];
        for (i, row) in j.iter().enumerate() {
            let r = model(u, xs[i]) - ds[i];
            for p in 0..2 {
                g[p] += row[p] * r;
                for q in 0..2 {
                    a[p][q] += row[p] * row[q];
                }
            }
        }
        let mut improved = false;
        while mu < 1e12 {
            let damped = [[a[0][0] * (1.0 + mu), a[0][1]], [a[1][0], a[1][1] * (1.0 + mu)]];
            let Some(inv) = inverse_2x2(damped) else {
                mu *= 10.0;
                continue;
            };
            let step = [-(inv[0][0] * g[0] + inv[0][1] * g[1]), -(inv[1][0] * g[0] + inv[1][1] * g[1])];
            let cand = [u[0] + step[0], u[1] + step[1]];
            let r1 = rss(cand);
            if r1.is_finite() && r1 < r0 {
                let rel = (r0 - r1) / r0.max(f64::MIN_POSITIVE);
                u = cand;
                r0 = r1;
                mu = (mu / 10.0).max(1e-12);
                improved = rel > 1e-14;
                break;
            }
            mu *= 10.0;
        }
        if !improved {
            break;
        }
    }
    if !r0.is_finite() {
        return Err(StatsError::NoConvergence { what: "binned least squares" });
    }
    let p = [u[0].exp(), u[1].exp()];
    // Covariance in (a, b) directly (Jacobian w.r.t. a, b = chain rule from ln a, ln b).
    let j = jac(u);
    let mut a = [[0.0; 2]; 2];
    for row in &j {
        let rj = [row[0] / p[0], row[1] / p[1]];
        for pi in 0..2 {
            for q in 0..2 {
                a[pi][q] += rj[pi] * rj[q];
            }
        }
    }
    let s2 = r0 / (nb as f64 - 2.0);
    let cov = inverse_2x2(a).map(|c| [[c[0][0] * s2, c[0][1] * s2], [c[1][0] * s2, c[1][1] * s2]]);
    Ok((p, cov))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::statistics::weibull::Weibull;

    #[test]
    fn histogram_normalisation_and_edges() {
        let h = Histogram::of(&[0.1, 0.2, 0.9, 1.0, 5.0, f64::NAN], 0.0, 1.0, 2);
        assert_eq!(h.counts, vec![2, 2]);
        assert_eq!(h.total, 5);
        let s: f64 = h.pdf().iter().sum::<f64>() * h.width();
        assert!((s - 0.8).abs() < 1e-12);
    }

    #[test]
    fn least_squares_recovers_an_exact_binned_density() {
        // Bins filled with the exact density (no noise): the fit returns the parameters.
        let w = Weibull { m: 3.1, lambda: 0.949 };
        let mut h = Histogram::new(0.0, 3.0, 60);
        let dx = h.width();
        let scale = 1e9;
        for (i, x) in h.centres().into_iter().enumerate() {
            h.counts[i] = (w.pdf(x) * dx * scale).round() as u64;
        }
        h.total = scale as u64;
        let (p, cov) = least_squares(&h, [2.0, 1.2], |a, b, x| Weibull { m: a, lambda: b }.pdf(x)).unwrap();
        assert!((p[0] - 3.1).abs() < 1e-4 && (p[1] - 0.949).abs() < 1e-5, "{p:?}");
        assert!(cov.is_some());
    }
}
