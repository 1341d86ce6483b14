//! Goodness of fit: log-likelihood ℓ, AIC = 2p − 2ℓ (p = 2 parameters for both forms), and the
//! one-sample Kolmogorov–Smirnov statistic D = sup_x |F_n(x) − F(x)|.
//!
//! D is reported as a distance, not a test: with parameters estimated from the same sample the
//! Kolmogorov p-value is not valid (it would need a Lilliefors-type correction), so none is
//! given. For the tens of thousands of cells per fit the sampling noise of D is ≈ 1/√n, which is
//! what differences in D should be compared against (√n·D is reported alongside).

/// Akaike information criterion for `params` fitted parameters.
pub fn aic(log_likelihood: f64, params: usize) -> f64 {
    2.0 * params as f64 - 2.0 * log_likelihood
}

/// KS statistic of a **sorted** sample against a CDF.
pub fn ks_sorted(sorted: &[f64], cdf: impl Fn(f64) -> f64) -> f64 {
    let n = sorted.len() as f64;
    let mut d: f64 = 0.0;
    for (i, &x) in sorted.iter().enumerate() {
        let f = cdf(x);
        let lo = i as f64 / n;
        let hi = (i + 1) as f64 / n;
        d = d.max((f - lo).abs()).max((hi - f).abs());
    }
    d
}

/// KS statistic of an unsorted sample (sorts a copy; NaNs are dropped).
pub fn ks(x: &[f64], cdf: impl Fn(f64) -> f64) -> f64 {
    let mut s: Vec<f64> = x.iter().copied().filter(|v| !v.is_nan()).collect();
    s.sort_unstable_by(f64::total_cmp);
    ks_sorted(&s, cdf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ks_of_exact_quantiles_is_half_a_step() {
        let n = 1000;
        let x: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) / n as f64).collect();
        let d = ks(&x, |v| v.clamp(0.0, 1.0));
        assert!((d - 0.5 / n as f64).abs() < 1e-12, "{d}");
        // A shifted CDF gives a larger distance.
        assert!(ks(&x, |v| (v - 0.1).clamp(0.0, 1.0)) > 0.09);
        assert_eq!(aic(-10.0, 2), 24.0);
    }
}
