//! Figures 5 and 6: the collapsed P(ĥ) with Weibull fits, and the fit parameters against N.

use std::path::Path;

use super::facets::{draw_facets, Facets, Layout, ShareY};
use super::panel::Series;
use super::{mu_label, DrawErr, Drawn};
use crate::statistics::fit::{Family, Fit, Method};
use crate::statistics::scaled_h::{HatSample, Scaling};
use crate::statistics::Stats;

fn find(h: &HatSample, fam: Family, m: Method) -> Option<&Fit> {
    h.fits.iter().find(|f| f.family == fam && f.method == m)
}

/// Figure 5: P(ĥ), ĥ = h/h̄_k(μ), a panel per N, a curve per μ (markers: histogram PDF), the
/// dashed curves the maximum-likelihood Weibull fits.
pub fn fig5(s: &Stats, out: &Path) -> Drawn {
    let samples: Vec<&HatSample> = s.h_hat.iter().filter(|h| h.scaling == Scaling::PerFriction).collect();
    if samples.is_empty() {
        return Err(DrawErr::Missing("It needs steady-state cells (ε in the window, 3 ≤ k ≤ k_max, h > 0) in cells.parquet.".into()));
    }
    let mut sides: Vec<u32> = samples.iter().map(|h| h.sides).collect();
    sides.sort_unstable();
    sides.dedup();
    let h_max = s.config.h_max;
    let panels = sides
        .iter()
        .map(|&n| {
            let mut series = Vec::new();
            for (i, h) in samples.iter().filter(|h| h.sides == n).enumerate() {
                let pts: Vec<(f64, f64)> = h.hist.centres().into_iter().zip(h.hist.pdf()).filter(|p| p.1 > 0.0).collect();
                let mut data = Series::new(mu_label(h.friction), i, pts);
                data.line = false;
                series.push(data);
                if let Some(f) = find(h, Family::Weibull, Method::Mle) {
                    let curve = (1..=200).map(|j| {
                        let x = h_max * j as f64 / 200.0;
                        (x, f.dist.pdf(x))
                    });
                    let label = if i == 0 { "Weibull fit (MLE)".to_string() } else { String::new() };
                    series.push(Series::dashed(label, i, curve.collect()));
                }
            }
            series
        })
        .collect();
    let layout = Layout::Wrap { titles: sides.iter().map(|n| format!("N = {n}")).collect(), cols: 2 };
    let f = Facets { layout, panels, x_label: "ĥ = h / h̄_k(μ)".into(), y_label: "P(ĥ)".into(), x_log: false, x_range: Some((0.0, h_max.min(3.0))), y_share: ShareY::All, zero_line: false, y_clip: None };
    Ok(draw_facets(out, &f)?)
}

/// Figure 6: Weibull m, λ and k-Gamma k, θ of ĥ = h/h̄_k against N (bars: observed-information
/// standard errors), by maximum likelihood and by least squares to the binned PDF; the paper's
/// m = 3.1, λ = 0.949 as dashed lines.
pub fn fig6(s: &Stats, out: &Path) -> Drawn {
    let samples: Vec<&HatSample> = s.h_hat.iter().filter(|h| h.scaling == Scaling::Pooled && !h.fits.is_empty()).collect();
    if samples.is_empty() {
        return Err(DrawErr::Missing("It needs steady-state cells (ε in the window, 3 ≤ k ≤ k_max, h > 0) in cells.parquet, enough for a fit per N.".into()));
    }
    let xs: Vec<f64> = samples.iter().map(|h| h.sides as f64).collect();
    let (x0, x1) = (xs.iter().cloned().fold(f64::INFINITY, f64::min) * 0.8, xs.iter().cloned().fold(0.0, f64::max) * 1.25);
    let spec = [(Family::Weibull, 0, "Weibull shape m", Some(3.1)), (Family::Weibull, 1, "Weibull scale λ", Some(0.949)), (Family::KGamma, 0, "k-Gamma shape k", None), (Family::KGamma, 1, "k-Gamma scale θ", None)];
    let panels = spec
        .iter()
        .map(|&(fam, j, _, paper)| {
            let mut series = Vec::new();
            for (ci, m) in [Method::Mle, Method::BinnedLsq].into_iter().enumerate() {
                let sel: Vec<(f64, &Fit)> = samples.iter().filter_map(|h| find(h, fam, m).map(|f| (h.sides as f64, f))).collect();
                if sel.is_empty() {
                    continue;
                }
                let name = if m == Method::Mle { "maximum likelihood" } else { "least squares, binned PDF" };
                series.push(Series::new(name, ci, sel.iter().map(|(x, f)| (*x, f.dist.params()[j])).collect()).with_err(sel.iter().map(|(_, f)| f.se[j]).collect()));
            }
            if let Some(v) = paper {
                series.push(Series::dashed("paper (Fig. 6)", 6, vec![(x0, v), (x1, v)]));
            }
            series
        })
        .collect();
    let layout = Layout::Wrap { titles: spec.iter().map(|s| s.2.to_string()).collect(), cols: 2 };
    let f = Facets { layout, panels, x_label: "polygon sides N".into(), y_label: String::new(), x_log: true, x_range: Some((x0, x1)), y_share: ShareY::None, zero_line: false, y_clip: None };
    Ok(draw_facets(out, &f)?)
}
