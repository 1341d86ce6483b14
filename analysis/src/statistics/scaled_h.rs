//! The scaled cell stress ratio and its fits (paper Section III, Eqs. 4–5, Figs. 5–6).
//!
//! h = (σ1 − σ2)/(σ1 + σ2) of steady-state simple cells with 3 ≤ k ≤ k_max and h > 0.
//! - [`Scaling::PerFriction`]: ĥ = h / h̄_k(μ), h̄ the mean over the cells of order k of one
//!   (N, μ) (all replicates pooled); one sample per (N, μ), pooled over k (Fig. 5).
//! - [`Scaling::Pooled`]: ĥ = h / h̄_k, h̄ the mean over all cells of order k of one N (all μ
//!   pooled, so each μ weighs by its cell count); one sample per N (Fig. 6).
//!
//! Each sample gets four fits: Weibull and k-Gamma, each by maximum likelihood (observed
//! information) and by least squares to the binned PDF (`bins` bins on [0, `h_max`)). Every
//! ĥ sample has mean exactly 1 by construction, so a unit-mean MLE fit has λΓ(1+1/m) ≈ 1 and
//! kθ = 1 exactly; the binned fit is unconstrained (the paper's m = 3.1, λ = 0.949 has mean
//! 0.849).

use rayon::prelude::*;

use super::binned::Histogram;
use super::columns::{CellTable, Runs};
use super::fit::{fit_binned_from, fit_mle_sorted, Family, Fit};
use super::groups::Groups;
use super::means::usable;

/// Which mean ĥ is scaled by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Scaling {
    /// ĥ = h / h̄_k(μ), per (N, μ).
    PerFriction,
    /// ĥ = h / h̄_k, per N.
    Pooled,
}

impl Scaling {
    /// Name in tables.
    pub fn name(self) -> &'static str {
        match self {
            Scaling::PerFriction => "h_over_mean_k_mu",
            Scaling::Pooled => "h_over_mean_k",
        }
    }
}

/// One ĥ sample with its histogram PDF and fits.
#[derive(Clone, Debug, serde::Serialize)]
pub struct HatSample {
    pub scaling: Scaling,
    pub sides: u32,
    /// μ for [`Scaling::PerFriction`], NaN for [`Scaling::Pooled`].
    pub friction: f64,
    #[serde(skip)]
    pub values: Vec<f64>,
    pub hist: Histogram,
    pub fits: Vec<Fit>,
    /// Fit errors (e.g. too few cells), by family and method.
    pub errors: Vec<String>,
}

/// Build the ĥ samples of both scalings (without fits).
pub fn samples(c: &CellTable, runs: &Runs, g: &Groups, k_max: u32, window: (f64, f64), h_max: f64, bins: usize) -> Vec<HatSample> {
    let _ = runs;
    let nk = (k_max - 2) as usize;
    let ns = g.sides.len();
    let sel = |i: usize| {
        let e = c.strain[i];
        usable(c, i, k_max) && e >= window.0 && e <= window.1 && c.h[i].is_finite() && c.h[i] > 0.0
    };
    // Means per (N, μ, k) and per (N, k).
    let mut sum_g = vec![(0.0f64, 0u64); g.len() * nk];
    let mut sum_s = vec![(0.0f64, 0u64); ns * nk];
    for i in (0..c.len()).filter(|&i| sel(i)) {
        let kk = (c.k[i] - 3) as usize;
        let gi = g.of(c.run[i]);
        let si = g.of_run[c.run[i] as usize].0;
        sum_g[gi * nk + kk].0 += c.h[i];
        sum_g[gi * nk + kk].1 += 1;
        sum_s[si * nk + kk].0 += c.h[i];
        sum_s[si * nk + kk].1 += 1;
    }
    let mean = |(s, n): (f64, u64)| s / n as f64;
    let mut per_g: Vec<Vec<f64>> = vec![Vec::new(); g.len()];
    let mut per_s: Vec<Vec<f64>> = vec![Vec::new(); ns];
    for i in (0..c.len()).filter(|&i| sel(i)) {
        let kk = (c.k[i] - 3) as usize;
        let gi = g.of(c.run[i]);
        let si = g.of_run[c.run[i] as usize].0;
        per_g[gi].push(c.h[i] / mean(sum_g[gi * nk + kk]));
        per_s[si].push(c.h[i] / mean(sum_s[si * nk + kk]));
    }
    let mut out = Vec::new();
    for (gi, v) in per_g.into_iter().enumerate() {
        if v.is_empty() {
            continue;
        }
        let (sides, friction) = g.values(gi);
        let hist = Histogram::of(&v, 0.0, h_max, bins);
        out.push(HatSample { scaling: Scaling::PerFriction, sides, friction, values: v, hist, fits: Vec::new(), errors: Vec::new() });
    }
    for (si, v) in per_s.into_iter().enumerate() {
        if v.is_empty() {
            continue;
        }
        let hist = Histogram::of(&v, 0.0, h_max, bins);
        out.push(HatSample { scaling: Scaling::Pooled, sides: g.sides[si], friction: f64::NAN, values: v, hist, fits: Vec::new(), errors: Vec::new() });
    }
    out
}

/// Fit every sample (in parallel): Weibull and k-Gamma, MLE and binned least squares.
pub fn fit_all(samples: &mut [HatSample], binned: bool) {
    samples.par_iter_mut().for_each(|s| {
        let mut sorted = s.values.clone();
        sorted.par_sort_unstable_by(f64::total_cmp);
        for fam in Family::ALL {
            let start = match fit_mle_sorted(fam, &s.values, &sorted) {
                Ok(f) => {
                    s.fits.push(f);
                    f.dist.params()
                }
                Err(e) => {
                    s.errors.push(format!("{} mle: {e}", fam.name()));
                    continue;
                }
            };
            if binned {
                match fit_binned_from(fam, &s.values, &sorted, &s.hist, start) {
                    Ok(f) => s.fits.push(f),
                    Err(e) => s.errors.push(format!("{} binned_lsq: {e}", fam.name())),
                }
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::statistics::fit::Method;

    #[test]
    fn scaled_samples_have_unit_mean_per_k_and_fit() {
        // One run, two orders with different mean h; ĥ has mean 1 within each order.
        let mut runs = Runs::default();
        runs.id.push("r".into());
        runs.sides.push(6);
        runs.friction.push(0.1);
        runs.seed.push(1);
        let g = Groups::new(&runs);
        let mut c = CellTable::default();
        for i in 0..2000 {
            let k = 3 + (i % 2) as u32;
            let u = (i / 2) as f64 / 1000.0 + 0.0005;
            let h = (if k == 3 { 0.2 } else { 0.4 }) * (-(1.0 - u).ln()).sqrt();
            c.run.push(0);
            c.strain.push(0.1);
            c.k.push(k);
            c.h.push(h);
            for v in [&mut c.ratio, &mut c.s2, &mut c.alpha, &mut c.theta_c, &mut c.dtheta, &mut c.tau_over_p] {
                v.push(1.0);
            }
            c.flags.push(0);
        }
        let mut s = samples(&c, &runs, &g, 8, (0.08, 0.16), 4.0, 40);
        assert_eq!(s.len(), 2);
        for x in &s {
            let m = x.values.iter().sum::<f64>() / x.values.len() as f64;
            assert!((m - 1.0).abs() < 1e-12);
        }
        fit_all(&mut s, true);
        for x in &s {
            assert_eq!(x.fits.len(), 4, "{:?}", x.errors);
            let w = x.fits.iter().find(|f| f.family == Family::Weibull && f.method == Method::Mle).unwrap();
            // Rayleigh = Weibull m = 2.
            assert!((w.dist.params()[0] - 2.0).abs() < 0.05, "{w:?}");
            assert!((w.mean - 1.0).abs() < 0.01);
            let g = x.fits.iter().find(|f| f.family == Family::KGamma && f.method == Method::Mle).unwrap();
            assert!((g.mean - 1.0).abs() < 1e-9);
        }
    }
}
