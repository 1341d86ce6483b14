//! Fits of the scaled-stress-ratio forms with standard errors and goodness of fit.
//!
//! Two methods (both reported side by side by `cells stats`):
//! - [`Method::Mle`]: maximum likelihood on the raw sample; standard errors from the **observed
//!   Fisher information** (inverse of the negative Hessian of ℓ at the estimate, analytic for
//!   both forms). No bootstrap.
//! - [`Method::BinnedLsq`]: unconstrained least squares of the density to a histogram PDF
//!   ([`super::binned`]); standard errors from s²(JᵀJ)⁻¹ of that regression (bins treated as
//!   independent, so they are indicative only). This is what the paper's m = 3.1, λ = 0.949
//!   (mean 0.849 ≠ 1 for a unit-mean ĥ) suggest was done.

use super::binned::{self, Histogram};
use super::gamma::{self, KGamma};
use super::goodness;
use super::weibull::{self, Weibull};
use super::StatsError;

/// Which form.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// Weibull (m, λ), Eq. 4.
    Weibull,
    /// k-Gamma (k, θ), Eq. 5.
    KGamma,
}

impl Family {
    /// Both forms.
    pub const ALL: [Family; 2] = [Family::Weibull, Family::KGamma];
    /// Name used in tables.
    pub fn name(self) -> &'static str {
        match self {
            Family::Weibull => "weibull",
            Family::KGamma => "k_gamma",
        }
    }
    /// Parameter names (in order).
    pub fn params(self) -> [&'static str; 2] {
        match self {
            Family::Weibull => ["m", "lambda"],
            Family::KGamma => ["k", "theta"],
        }
    }
}

/// How the parameters were estimated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Maximum likelihood, observed-information standard errors.
    Mle,
    /// Least squares to the binned PDF.
    BinnedLsq,
}

impl Method {
    /// Name used in tables.
    pub fn name(self) -> &'static str {
        match self {
            Method::Mle => "mle",
            Method::BinnedLsq => "binned_lsq",
        }
    }
}

/// A fitted two-parameter density.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub enum Dist {
    Weibull(Weibull),
    KGamma(KGamma),
}

impl Dist {
    /// Build from a family and its two parameters.
    pub fn new(f: Family, a: f64, b: f64) -> Dist {
        match f {
            Family::Weibull => Dist::Weibull(Weibull { m: a, lambda: b }),
            Family::KGamma => Dist::KGamma(KGamma { k: a, theta: b }),
        }
    }
    /// Parameters (m, λ) or (k, θ).
    pub fn params(&self) -> [f64; 2] {
        match self {
            Dist::Weibull(w) => [w.m, w.lambda],
            Dist::KGamma(g) => [g.k, g.theta],
        }
    }
    /// Density.
    pub fn pdf(&self, x: f64) -> f64 {
        match self {
            Dist::Weibull(w) => w.pdf(x),
            Dist::KGamma(g) => g.pdf(x),
        }
    }
    /// CDF.
    pub fn cdf(&self, x: f64) -> f64 {
        match self {
            Dist::Weibull(w) => w.cdf(x),
            Dist::KGamma(g) => g.cdf(x),
        }
    }
    /// Mean of the fitted density.
    pub fn mean(&self) -> f64 {
        match self {
            Dist::Weibull(w) => w.mean(),
            Dist::KGamma(g) => g.mean(),
        }
    }
    /// Log-likelihood of a sample.
    pub fn log_likelihood(&self, x: &[f64]) -> f64 {
        match self {
            Dist::Weibull(w) => weibull::log_likelihood(w, x),
            Dist::KGamma(g) => gamma::log_likelihood(g, x),
        }
    }
}

/// A fit with its uncertainties and goodness of fit.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Fit {
    pub family: Family,
    pub method: Method,
    pub dist: Dist,
    /// Standard errors of the two parameters (same order as [`Dist::params`]).
    pub se: [f64; 2],
    /// Correlation of the two estimates.
    pub corr: f64,
    /// Sample size.
    pub n: usize,
    /// Log-likelihood of the whole sample at these parameters (also for the binned fit).
    pub log_likelihood: f64,
    /// AIC = 4 − 2ℓ.
    pub aic: f64,
    /// KS distance to the sample.
    pub ks: f64,
    /// Mean of the fitted density (1 for a unit-mean fit of ĥ).
    pub mean: f64,
}

/// Invert a 2×2 symmetric matrix; None when not positive definite.
pub fn inverse_2x2(a: [[f64; 2]; 2]) -> Option<[[f64; 2]; 2]> {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    if !(det > 0.0 && a[0][0] > 0.0) {
        return None;
    }
    Some([[a[1][1] / det, -a[0][1] / det], [-a[1][0] / det, a[0][0] / det]])
}

fn finish(family: Family, method: Method, dist: Dist, cov: Option<[[f64; 2]; 2]>, x: &[f64], sorted: &[f64]) -> Fit {
    let (se, corr) = match cov {
        Some(c) => {
            let se = [c[0][0].sqrt(), c[1][1].sqrt()];
            (se, c[0][1] / (se[0] * se[1]))
        }
        None => ([f64::NAN; 2], f64::NAN),
    };
    let ll = dist.log_likelihood(x);
    Fit {
        family,
        method,
        dist,
        se,
        corr,
        n: x.len(),
        log_likelihood: ll,
        aic: goodness::aic(ll, 2),
        ks: goodness::ks_sorted(sorted, |v| dist.cdf(v)),
        mean: dist.mean(),
    }
}

/// Maximum-likelihood fit with observed-information standard errors.
pub fn fit_mle(family: Family, x: &[f64]) -> Result<Fit, StatsError> {
    let mut sorted = x.to_vec();
    sorted.sort_unstable_by(f64::total_cmp);
    fit_mle_sorted(family, x, &sorted)
}

/// As [`fit_mle`] with a sorted copy of `x` supplied (for the KS distance).
pub fn fit_mle_sorted(family: Family, x: &[f64], sorted: &[f64]) -> Result<Fit, StatsError> {
    let (dist, info) = match family {
        Family::Weibull => {
            let w = weibull::mle(x)?;
            (Dist::Weibull(w), weibull::observed_information(&w, x))
        }
        Family::KGamma => {
            let g = gamma::mle(x)?;
            (Dist::KGamma(g), gamma::observed_information(&g, x))
        }
    };
    Ok(finish(family, Method::Mle, dist, inverse_2x2(info), x, sorted))
}

/// Least-squares fit to the histogram PDF `hist` of `x` (see [`super::binned`]), started from
/// the maximum-likelihood estimate.
pub fn fit_binned(family: Family, x: &[f64], sorted: &[f64], hist: &Histogram) -> Result<Fit, StatsError> {
    let start = fit_mle_sorted(family, x, sorted)?.dist.params();
    fit_binned_from(family, x, sorted, hist, start)
}

/// As [`fit_binned`], started from `start` (e.g. the maximum-likelihood parameters).
pub fn fit_binned_from(family: Family, x: &[f64], sorted: &[f64], hist: &Histogram, start: [f64; 2]) -> Result<Fit, StatsError> {
    let (p, cov) = binned::least_squares(hist, start, |a, b, v| Dist::new(family, a, b).pdf(v))?;
    Ok(finish(family, Method::BinnedLsq, Dist::new(family, p[0], p[1]), cov, x, sorted))
}
