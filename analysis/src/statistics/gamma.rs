//! The k-Gamma form of the scaled cell stress ratio (paper Eq. 5):
//!
//! P(ĥ) = ĥ^{k−1} e^{−ĥ/θ} / (θ^k Γ(k)),  shape k > 0, scale θ > 0, mean kθ.
//!
//! (The paper's "k" is the Gamma shape, unrelated to the cell order k; we call it `k` here and
//! `shape` in tables.) The maximum-likelihood shape solves ln k − ψ(k) = s with
//! s = ln⟨x⟩ − ⟨ln x⟩ > 0 (Newton from Minka's closed-form start), then θ = ⟨x⟩/k. The observed
//! Fisher information is −∂²ℓ: ∂²ℓ/∂k² = −n ψ′(k), ∂²ℓ/∂k∂θ = −n/θ,
//! ∂²ℓ/∂θ² = n k/θ² − 2 Σx/θ³.

use statrs::function::gamma::{digamma, gamma_lr, ln_gamma};

use super::weibull::check_positive;
use super::StatsError;

/// k-Gamma parameters (shape k, scale θ).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct KGamma {
    /// Shape k [-].
    pub k: f64,
    /// Scale θ [same unit as x].
    pub theta: f64,
}

impl KGamma {
    /// Density P(x).
    pub fn pdf(&self, x: f64) -> f64 {
        if x <= 0.0 {
            return 0.0;
        }
        self.ln_pdf(x).exp()
    }
    /// ln P(x) for x > 0.
    pub fn ln_pdf(&self, x: f64) -> f64 {
        (self.k - 1.0) * x.ln() - x / self.theta - self.k * self.theta.ln() - ln_gamma(self.k)
    }
    /// Cumulative F(x) = γ(k, x/θ)/Γ(k) (regularised lower incomplete gamma).
    pub fn cdf(&self, x: f64) -> f64 {
        if x <= 0.0 { 0.0 } else { gamma_lr(self.k, x / self.theta) }
    }
    /// Mean kθ.
    pub fn mean(&self) -> f64 {
        self.k * self.theta
    }
}

/// Trigamma ψ′(x) for x > 0: recurrence ψ′(x) = ψ′(x+1) + 1/x² up to x ≥ 12, then the asymptotic
/// series 1/x + 1/(2x²) + Σ B_{2j}/x^{2j+1} (absolute error < 1e-14).
pub fn trigamma(mut x: f64) -> f64 {
    let mut acc = 0.0;
    while x < 12.0 {
        acc += 1.0 / (x * x);
        x += 1.0;
    }
    let r = 1.0 / x;
    let r2 = r * r;
    acc + r + 0.5 * r2 + r * r2 * (1.0 / 6.0 - r2 * (1.0 / 30.0 - r2 * (1.0 / 42.0 - r2 * (1.0 / 30.0 - r2 * 5.0 / 66.0))))
}

/// Maximum-likelihood k-Gamma fit.
pub fn mle(x: &[f64]) -> Result<KGamma, StatsError> {
    check_positive(x)?;
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let mean_ln = x.iter().map(|v| v.ln()).sum::<f64>() / n;
    let s = mean.ln() - mean_ln;
    if !(s > 0.0) {
        return Err(StatsError::Degenerate);
    }
    let mut k = (3.0 - s + ((s - 3.0).powi(2) + 24.0 * s).sqrt()) / (12.0 * s);
    for _ in 0..100 {
        let f = k.ln() - digamma(k) - s;
        let d = 1.0 / k - trigamma(k);
        let mut next = k - f / d;
        if !(next > 0.0) {
            next = 0.5 * k;
        }
        let done = (next - k).abs() <= 1e-13 * k;
        k = next;
        if done {
            return Ok(KGamma { k, theta: mean / k });
        }
    }
    Err(StatsError::NoConvergence { what: "k-Gamma shape" })
}

/// Log-likelihood ℓ(k, θ) = (k−1) Σ ln x − Σ x/θ − n k ln θ − n ln Γ(k).
pub fn log_likelihood(g: &KGamma, x: &[f64]) -> f64 {
    let (sl, sx) = x.iter().fold((0.0, 0.0), |(a, b), &v| (a + v.ln(), b + v));
    let n = x.len() as f64;
    (g.k - 1.0) * sl - sx / g.theta - n * g.k * g.theta.ln() - n * ln_gamma(g.k)
}

/// Observed Fisher information −∂²ℓ at (k, θ), as [[I_kk, I_kθ], [I_kθ, I_θθ]].
pub fn observed_information(g: &KGamma, x: &[f64]) -> [[f64; 2]; 2] {
    let n = x.len() as f64;
    let sx: f64 = x.iter().sum();
    let (k, t) = (g.k, g.theta);
    let hkk = -n * trigamma(k);
    let hkt = -n / t;
    let htt = n * k / (t * t) - 2.0 * sx / (t * t * t);
    [[-hkk, -hkt], [-hkt, -htt]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trigamma_known_values() {
        // ψ′(1) = π²/6, ψ′(1/2) = π²/2, ψ′(n+1) = ψ′(n) − 1/n².
        let pi2 = std::f64::consts::PI.powi(2);
        assert!((trigamma(1.0) - pi2 / 6.0).abs() < 1e-13);
        assert!((trigamma(0.5) - pi2 / 2.0).abs() < 1e-12);
        assert!((trigamma(3.0) - (pi2 / 6.0 - 1.0 - 0.25)).abs() < 1e-13);
        // Against a central difference of statrs' digamma.
        let x = 20.0;
        let fd = (digamma(x + 1e-4) - digamma(x - 1e-4)) / 2e-4;
        assert!((trigamma(x) - fd).abs() < 1e-8);
    }

    #[test]
    fn pdf_normalised_and_mle_of_quantiles() {
        let g = KGamma { k: 4.0, theta: 0.25 };
        let (mut s, dx) = (0.0, 1e-4);
        for i in 0..100000 {
            s += g.pdf((i as f64 + 0.5) * dx) * dx;
        }
        assert!((s - 1.0).abs() < 1e-6, "{s}");
        assert!((g.cdf(1.0) - 0.566529879).abs() < 1e-8, "{}", g.cdf(1.0));
        // Quantile sample by bisection on the CDF.
        let n = 4000;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let q = (i as f64 + 0.5) / n as f64;
                let (mut a, mut b) = (0.0, 20.0);
                for _ in 0..80 {
                    let c = 0.5 * (a + b);
                    if g.cdf(c) < q { a = c } else { b = c }
                }
                0.5 * (a + b)
            })
            .collect();
        let f = mle(&x).unwrap();
        assert!((f.k - 4.0).abs() < 0.02 && (f.theta - 0.25).abs() < 0.002, "{f:?}");
        let l0 = log_likelihood(&f, &x);
        for (dk, dt) in [(1e-3, 0.0), (-1e-3, 0.0), (0.0, 1e-4), (0.0, -1e-4)] {
            assert!(log_likelihood(&KGamma { k: f.k + dk, theta: f.theta + dt }, &x) < l0);
        }
        let i = observed_information(&f, &x);
        assert!(i[0][0] > 0.0 && i[1][1] > 0.0 && i[0][0] * i[1][1] > i[0][1] * i[0][1]);
    }
}
