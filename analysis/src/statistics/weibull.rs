//! The Weibull form of the scaled cell stress ratio (paper Eq. 4):
//!
//! P(ĥ) = (m/λ) (ĥ/λ)^{m−1} exp(−(ĥ/λ)^m),  shape m > 0, scale λ > 0, ĥ ≥ 0 \[dimensionless\].
//!
//! Mean λ Γ(1 + 1/m). The maximum-likelihood estimate solves the profile equation for m,
//!
//! g(m) = 1/m + ⟨ln x⟩ − Σ x^m ln x / Σ x^m = 0,
//!
//! (g is strictly decreasing, so a safeguarded Newton iteration inside a bracket converges), then
//! λ = ⟨x^m⟩^{1/m}. Sums are taken over y = x / max x, which leaves g unchanged and cannot
//! overflow. The observed Fisher information is the analytic negative Hessian of the
//! log-likelihood at the estimate (see [`observed_information`]).

use statrs::function::gamma::gamma;

use super::StatsError;

/// Weibull parameters (shape m, scale λ).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Weibull {
    /// Shape m [-].
    pub m: f64,
    /// Scale λ [same unit as x].
    pub lambda: f64,
}

impl Weibull {
    /// Density P(x).
    pub fn pdf(&self, x: f64) -> f64 {
        if x < 0.0 {
            return 0.0;
        }
        let z = x / self.lambda;
        self.m / self.lambda * z.powf(self.m - 1.0) * (-z.powf(self.m)).exp()
    }
    /// ln P(x) for x > 0.
    pub fn ln_pdf(&self, x: f64) -> f64 {
        let z = x / self.lambda;
        (self.m / self.lambda).ln() + (self.m - 1.0) * z.ln() - z.powf(self.m)
    }
    /// Cumulative F(x) = 1 − exp(−(x/λ)^m).
    pub fn cdf(&self, x: f64) -> f64 {
        if x <= 0.0 {
            0.0
        } else {
            -(-(x / self.lambda).powf(self.m)).exp_m1()
        }
    }
    /// Mean λ Γ(1 + 1/m).
    pub fn mean(&self) -> f64 {
        self.lambda * gamma(1.0 + 1.0 / self.m)
    }
}

/// Check that a sample is usable for a fit on (0, ∞): at least 2 finite positive values, not all
/// equal.
pub(crate) fn check_positive(x: &[f64]) -> Result<(), StatsError> {
    if x.len() < 2 {
        return Err(StatsError::TooFewSamples { n: x.len(), need: 2 });
    }
    if let Some(&bad) = x.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        return Err(StatsError::NonPositive { value: bad });
    }
    let first = x[0];
    if x.iter().all(|&v| v == first) {
        return Err(StatsError::Degenerate);
    }
    Ok(())
}

/// Maximum-likelihood Weibull fit. Errors on fewer than two samples, non-positive or
/// non-finite values, or a constant sample.
pub fn mle(x: &[f64]) -> Result<Weibull, StatsError> {
    check_positive(x)?;
    let n = x.len() as f64;
    let xmax = x.iter().cloned().fold(f64::MIN, f64::max);
    let ly: Vec<f64> = x.iter().map(|&v| (v / xmax).ln()).collect();
    let mean_ly = ly.iter().sum::<f64>() / n;
    // g(m) and g'(m).
    let g = |m: f64| -> (f64, f64) {
        let (mut s0, mut s1, mut s2) = (0.0, 0.0, 0.0);
        for &l in &ly {
            let w = (m * l).exp();
            s0 += w;
            s1 += w * l;
            s2 += w * l * l;
        }
        let r = s1 / s0;
        (1.0 / m + mean_ly - r, -1.0 / (m * m) - (s2 / s0 - r * r))
    };
    // Bracket: g(lo) > 0 > g(hi).
    let (mut lo, mut hi) = (1e-3, 1.0);
    while g(hi).0 > 0.0 {
        lo = hi;
        hi *= 2.0;
        if hi > 1e6 {
            return Err(StatsError::NoConvergence { what: "Weibull shape bracket" });
        }
    }
    let mut m = 0.5 * (lo + hi);
    for _ in 0..200 {
        let (gv, gd) = g(m);
        if gv > 0.0 { lo = m } else { hi = m }
        let mut next = m - gv / gd;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - m).abs() <= 1e-13 * m {
            m = next;
            break;
        }
        m = next;
    }
    let mean_ym = ly.iter().map(|&l| (m * l).exp()).sum::<f64>() / n;
    Ok(Weibull { m, lambda: xmax * mean_ym.powf(1.0 / m) })
}

/// Log-likelihood ℓ(m, λ) = n ln m − n m ln λ + (m−1) Σ ln x − Σ (x/λ)^m.
pub fn log_likelihood(w: &Weibull, x: &[f64]) -> f64 {
    let (sl, sp) = x.iter().fold((0.0, 0.0), |(a, b), &v| {
        let t = (v / w.lambda).ln();
        (a + t, b + (w.m * t).exp())
    });
    x.len() as f64 * (w.m / w.lambda).ln() + (w.m - 1.0) * sl - sp
}

/// Observed Fisher information −∂²ℓ at (m, λ), as [[I_mm, I_mλ], [I_mλ, I_λλ]], with
/// z = x/λ, t = ln z:
/// ∂²ℓ/∂m² = −n/m² − Σ z^m t², ∂²ℓ/∂λ² = n m/λ² − m(m+1)/λ² Σ z^m,
/// ∂²ℓ/∂m∂λ = −n/λ + (1/λ) Σ z^m + (m/λ) Σ z^m t.
pub fn observed_information(w: &Weibull, x: &[f64]) -> [[f64; 2]; 2] {
    let (m, l) = (w.m, w.lambda);
    let n = x.len() as f64;
    let (mut s0, mut s1, mut s2) = (0.0, 0.0, 0.0);
    for &v in x {
        let t = (v / l).ln();
        let zm = (m * t).exp();
        s0 += zm;
        s1 += zm * t;
        s2 += zm * t * t;
    }
    let hmm = -n / (m * m) - s2;
    let hll = n * m / (l * l) - m * (m + 1.0) / (l * l) * s0;
    let hml = -n / l + s0 / l + m / l * s1;
    [[-hmm, -hml], [-hml, -hll]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pdf_integrates_to_one_and_cdf_matches() {
        let w = Weibull { m: 3.1, lambda: 0.949 };
        let (mut s, dx) = (0.0, 1e-4);
        for i in 0..40000 {
            s += w.pdf((i as f64 + 0.5) * dx) * dx;
        }
        assert!((s - 1.0).abs() < 1e-6, "{s}");
        assert!((w.cdf(1.0) - (1.0 - (-(1.0f64 / 0.949).powf(3.1)).exp())).abs() < 1e-15);
        // The paper's fit: mean 0.849, not 1 (README "points to handle with care").
        assert!((w.mean() - 0.8487).abs() < 1e-3, "{}", w.mean());
    }

    #[test]
    fn mle_of_quantile_sample_is_close() {
        // Deterministic "sample": the quantiles of W(2, 1.5) at (i − 0.5)/n.
        let w = Weibull { m: 2.0, lambda: 1.5 };
        let n = 20000;
        let x: Vec<f64> = (0..n).map(|i| w.lambda * (-(1.0 - (i as f64 + 0.5) / n as f64).ln()).powf(1.0 / w.m)).collect();
        let f = mle(&x).unwrap();
        assert!((f.m - 2.0).abs() < 0.01 && (f.lambda - 1.5).abs() < 0.005, "{f:?}");
        // The score vanishes at the estimate: ℓ is maximal against small perturbations.
        let l0 = log_likelihood(&f, &x);
        for (dm, dl) in [(1e-3, 0.0), (-1e-3, 0.0), (0.0, 1e-4), (0.0, -1e-4)] {
            assert!(log_likelihood(&Weibull { m: f.m + dm, lambda: f.lambda + dl }, &x) < l0);
        }
        let i = observed_information(&f, &x);
        assert!(i[0][0] > 0.0 && i[1][1] > 0.0 && i[0][0] * i[1][1] > i[0][1] * i[0][1]);
    }

    #[test]
    fn bad_samples_are_rejected() {
        assert!(matches!(mle(&[1.0]), Err(StatsError::TooFewSamples { .. })));
        assert!(matches!(mle(&[1.0, -1.0]), Err(StatsError::NonPositive { .. })));
        assert!(matches!(mle(&[2.0, 2.0, 2.0]), Err(StatsError::Degenerate)));
    }
}
