//! Figures 8, 9, 11, 12: mean σ1/σ2 and α per k against strain, and their steady-state values
//! against μ, as small multiples that read at one column width ([`super::facets`]): rows N,
//! columns μ against strain; a panel per N against μ. Bars: replicate standard deviation.

use std::path::Path;

use super::facets::{draw_facets, Facets, Layout, ShareY};
use super::panel::Series;
use super::{mu_label, DrawErr, Drawn};
use crate::statistics::means::{SteadyRow, StrainRow};
use crate::statistics::Stats;

fn distinct<T: PartialOrd + Copy>(mut v: Vec<T>) -> Vec<T> {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v.dedup();
    v
}

/// `y_clip`: see [`Facets::y_clip`].
fn vs_strain(s: &Stats, out: &Path, y: fn(&StrainRow) -> f64, y_label: &str, k_min: u32, share: ShareY, y_clip: Option<f64>) -> Drawn {
    let rows: Vec<&StrainRow> = s.vs_strain.iter().filter(|r| r.k >= k_min && y(r).is_finite()).collect();
    if rows.is_empty() {
        return Err(DrawErr::Missing(format!("It needs cells.parquet rows with k ≥ {k_min} and a finite {y_label} from analysed runs covering the loading.")));
    }
    let sides = distinct(rows.iter().map(|r| r.sides).collect());
    let mus = distinct(rows.iter().map(|r| r.friction).collect());
    let mut panels = Vec::new();
    for &n in &sides {
        for &mu in &mus {
            panels.push(
                (k_min..=s.config.k_max)
                    .map(|k| {
                        let pts = rows.iter().filter(|r| r.sides == n && r.friction == mu && r.k == k).map(|r| (r.strain, y(r))).collect();
                        let mut se = Series::new(format!("k = {k}"), (k - 3) as usize, pts);
                        se.markers = false;
                        se
                    })
                    .collect(),
            );
        }
    }
    let layout = Layout::Grid { rows: sides.iter().map(|n| format!("N = {n}")).collect(), cols: mus.iter().map(|&m| mu_label(m)).collect() };
    Ok(draw_facets(out, &Facets { layout, panels, x_label: "shear strain ε".into(), y_label: y_label.into(), x_log: false, x_range: None, y_share: share, zero_line: false, y_clip })?)
}

fn vs_mu(s: &Stats, out: &Path, y: fn(&SteadyRow) -> (f64, f64), y_label: &str, k_min: u32) -> Drawn {
    let rows: Vec<&SteadyRow> = s.steady.iter().filter(|r| r.k >= k_min && y(r).0.is_finite()).collect();
    if rows.is_empty() {
        return Err(DrawErr::Missing(format!("It needs steady-state cells (ε in the window) with k ≥ {k_min} from runs at several μ.")));
    }
    let sides = distinct(rows.iter().map(|r| r.sides).collect());
    let panels = sides
        .iter()
        .map(|&n| {
            (k_min..=s.config.k_max)
                .map(|k| {
                    let sel: Vec<_> = rows.iter().filter(|r| r.sides == n && r.k == k).collect();
                    Series::new(format!("k = {k}"), (k - 3) as usize, sel.iter().map(|r| (r.friction, y(r).0)).collect()).with_err(sel.iter().map(|r| y(r).1).collect())
                })
                .collect()
        })
        .collect();
    let layout = Layout::Wrap { titles: sides.iter().map(|n| format!("N = {n}")).collect(), cols: 2 };
    Ok(draw_facets(out, &Facets { layout, panels, x_label: "friction coefficient μ".into(), y_label: y_label.into(), x_log: true, x_range: None, y_share: ShareY::All, zero_line: false, y_clip: None })?)
}

/// Figure 8. The mean of σ1/σ2 is heavy-tailed (one cell with σ2 → 0⁺ dominates its frame's
/// mean), so the axes cover the 2–98 % quantiles of the plotted means of each row and the rest
/// is marked on the panel edge: one spike does not flatten the other panels of its row.
pub fn fig8(s: &Stats, out: &Path) -> Drawn {
    vs_strain(s, out, |r| r.ratio, "mean cell stress ratio σ1/σ2", 3, ShareY::Row, Some(0.02))
}

/// Figure 9 (bars: replicate standard deviation).
pub fn fig9(s: &Stats, out: &Path) -> Drawn {
    vs_mu(s, out, |r| (r.ratio, r.ratio_sd), "steady-state σ1/σ2", 3)
}

/// Figure 11.
pub fn fig11(s: &Stats, out: &Path) -> Drawn {
    vs_strain(s, out, |r| r.alpha, "mean cell aspect ratio α", 4, ShareY::All, None)
}

/// Figure 12 (bars: replicate standard deviation).
pub fn fig12(s: &Stats, out: &Path) -> Drawn {
    vs_mu(s, out, |r| (r.alpha, r.alpha_sd), "steady-state aspect ratio α", 4)
}
