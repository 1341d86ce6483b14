//! Figures 8, 9, 11, 12: mean σ1/σ2 and α per k against strain, and their steady-state values
//! against μ.

use std::path::Path;

use super::panel::{draw_grid, Panel, Series};
use super::{mu_label, DrawErr, Drawn};
use crate::statistics::means::{SteadyRow, StrainRow};
use crate::statistics::Stats;

fn distinct<T: PartialOrd + Copy>(mut v: Vec<T>) -> Vec<T> {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v.dedup();
    v
}

fn vs_strain(s: &Stats, out: &Path, y: fn(&StrainRow) -> f64, y_label: &str, k_min: u32, title: &str) -> Drawn {
    let rows: Vec<&StrainRow> = s.vs_strain.iter().filter(|r| r.k >= k_min && y(r).is_finite()).collect();
    if rows.is_empty() {
        return Err(DrawErr::Missing(format!("It needs cells.parquet rows with k ≥ {k_min} and a finite {y_label} from analysed runs covering the loading.")));
    }
    let sides = distinct(rows.iter().map(|r| r.sides).collect());
    let mus = distinct(rows.iter().map(|r| r.friction).collect());
    let mut panels = Vec::new();
    for &n in &sides {
        for &mu in &mus {
            let series = (k_min..=s.config.k_max)
                .map(|k| {
                    let pts = rows.iter().filter(|r| r.sides == n && r.friction == mu && r.k == k).map(|r| (r.strain, y(r))).collect();
                    let mut se = Series::new(format!("k = {k}"), (k - 3) as usize, pts);
                    se.markers = false;
                    se
                })
                .collect();
            panels.push(Panel { title: format!("N = {n}, {}", mu_label(mu)), x_label: "strain ε".into(), y_label: y_label.into(), series, legend: panels.is_empty(), ..Default::default() });
        }
    }
    Ok(draw_grid(out, (sides.len(), mus.len()), (520, 400), title, &panels)?)
}

fn vs_mu(s: &Stats, out: &Path, y: fn(&SteadyRow) -> (f64, f64), y_label: &str, k_min: u32, title: &str) -> Drawn {
    let rows: Vec<&SteadyRow> = s.steady.iter().filter(|r| r.k >= k_min && y(r).0.is_finite()).collect();
    if rows.is_empty() {
        return Err(DrawErr::Missing(format!("It needs steady-state cells (ε in the window) with k ≥ {k_min} from runs at several μ.")));
    }
    let sides = distinct(rows.iter().map(|r| r.sides).collect());
    let cols = sides.len().min(2);
    let grid = (sides.len().div_ceil(cols), cols);
    let panels: Vec<Panel> = sides
        .iter()
        .enumerate()
        .map(|(i, &n)| {
            let series = (k_min..=s.config.k_max)
                .map(|k| {
                    let sel: Vec<_> = rows.iter().filter(|r| r.sides == n && r.k == k).collect();
                    Series::new(format!("k = {k}"), (k - 3) as usize, sel.iter().map(|r| (r.friction, y(r).0)).collect()).with_err(sel.iter().map(|r| y(r).1).collect())
                })
                .collect();
            Panel { title: format!("N = {n}"), x_label: "friction μ".into(), y_label: y_label.into(), x_log: true, series, legend: i == 0, ..Default::default() }
        })
        .collect();
    Ok(draw_grid(out, grid, (640, 480), title, &panels)?)
}

/// Figure 8.
pub fn fig8(s: &Stats, out: &Path) -> Drawn {
    vs_strain(s, out, |r| r.ratio, "mean σ1/σ2", 3, "Mean cell stress ratio σ1/σ2 per k")
}

/// Figure 9 (bars: replicate standard deviation).
pub fn fig9(s: &Stats, out: &Path) -> Drawn {
    vs_mu(s, out, |r| (r.ratio, r.ratio_sd), "steady-state σ1/σ2", 3, "Steady-state σ1/σ2 (bars: replicate s.d.)")
}

/// Figure 11.
pub fn fig11(s: &Stats, out: &Path) -> Drawn {
    vs_strain(s, out, |r| r.alpha, "mean aspect ratio α", 4, "Mean cell aspect ratio α per k (k = 3 excluded)")
}

/// Figure 12 (bars: replicate standard deviation).
pub fn fig12(s: &Stats, out: &Path) -> Drawn {
    vs_mu(s, out, |r| (r.alpha, r.alpha_sd), "steady-state α", 4, "Steady-state aspect ratio α (bars: replicate s.d.)")
}
