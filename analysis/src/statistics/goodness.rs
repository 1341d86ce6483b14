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

/// KS statistic of a **sorted** sample against a (non-decreasing) CDF, exactly.
///
/// D = max_i max(F(x_i) − i/n, (i+1)/n − F(x_i)). For large samples F is evaluated first at
/// every s-th order statistic (≈ 4096 blocks); inside a block [a, b] monotonicity bounds the
/// deviation by max(F(x_b) − a/n, (b+1)/n − F(x_a)), and only blocks whose bound exceeds the
/// best D found so far are evaluated point by point (branch and bound: the result is the
/// same as the full scan, at a fraction of the CDF evaluations).
pub fn ks_sorted(sorted: &[f64], cdf: impl Fn(f64) -> f64) -> f64 {
    let n = sorted.len();
    let nf = n as f64;
    let dev = |i: usize, f: f64| (f - i as f64 / nf).max((i + 1) as f64 / nf - f);
    if n <= 8192 {
        return (0..n).map(|i| dev(i, cdf(sorted[i]))).fold(0.0, f64::max);
    }
    let step = n.div_ceil(4096);
    let knots: Vec<usize> = (0..n).step_by(step).chain(std::iter::once(n - 1)).collect();
    let fk: Vec<f64> = knots.iter().map(|&i| cdf(sorted[i])).collect();
    let mut d = knots.iter().zip(&fk).map(|(&i, &f)| dev(i, f)).fold(0.0, f64::max);
    let mut blocks: Vec<(f64, usize)> = (0..knots.len() - 1)
        .map(|j| {
            let (a, b) = (knots[j], knots[j + 1]);
            ((fk[j + 1] - a as f64 / nf).max((b + 1) as f64 / nf - fk[j]), j)
        })
        .collect();
    blocks.sort_unstable_by(|x, y| y.0.total_cmp(&x.0));
    for (bound, j) in blocks {
        if bound <= d {
            break;
        }
        for i in knots[j] + 1..knots[j + 1] {
            d = d.max(dev(i, cdf(sorted[i])));
        }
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

    #[test]
    fn branch_and_bound_equals_the_full_scan() {
        // A sample that is not from the CDF (so D is set by one region) and a large one.
        let n = 100_000;
        let mut x: Vec<f64> = (0..n).map(|i| ((i as f64 + 0.5) / n as f64).powf(1.3)).collect();
        x.sort_unstable_by(f64::total_cmp);
        let cdf = |v: f64| v.clamp(0.0, 1.0);
        let full = (0..n).map(|i| (cdf(x[i]) - i as f64 / n as f64).max((i + 1) as f64 / n as f64 - cdf(x[i]))).fold(0.0, f64::max);
        assert_eq!(ks_sorted(&x, cdf), full);
    }
}
