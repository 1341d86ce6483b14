//! Figures 4 and 7: the steady-state P(k | N) and its strain derivative dP(k | N, μ)/dε.

use std::path::Path;

use super::facets::{draw_facets, Facets, Layout, ShareY};
use super::panel::{draw_grid, Panel, Series};
use super::style::SINGLE;
use super::{mu_label, DrawErr, Drawn};
use crate::statistics::Stats;

/// k of a label "3" … "11", "12plus" (12+ is drawn at 12).
pub fn k_of(label: &str) -> u32 {
    label.trim_end_matches("plus").parse().unwrap_or(12)
}

/// Figure 4: P(k | N) against k, one curve per N, bars = RMS replicate spread.
pub fn fig4(s: &Stats, out: &Path) -> Drawn {
    let mut sides: Vec<u32> = s.pk_by_sides.iter().map(|r| r.sides).collect();
    sides.dedup();
    if sides.is_empty() {
        return Err(DrawErr::Missing("It needs frames.parquet rows in the steady-state window (ε ∈ [0.08, 0.16] by default) from at least one analysed run.".into()));
    }
    let series = sides
        .iter()
        .enumerate()
        .map(|(i, &n)| {
            let rows: Vec<_> = s.pk_by_sides.iter().filter(|r| r.sides == n).collect();
            Series::new(format!("N = {n}"), i, rows.iter().map(|r| (k_of(&r.k) as f64, r.p)).collect()).with_err(rows.iter().map(|r| r.sd).collect())
        })
        .collect();
    let p = Panel { x_label: "cell order k (12 = 12+)".into(), y_label: "P(k | N)".into(), x_range: Some((2.5, 12.5)), series, legend: true, ..Default::default() };
    Ok(draw_grid(out, (1, 1), SINGLE, "", &[p])?)
}

/// Figure 7: dP(k | N, μ)/dε against ε (strain bins, central differences), a panel per (N, μ)
/// (rows N, columns μ; y shared along a row), a curve per k = 3 … k_max.
pub fn fig7(s: &Stats, out: &Path) -> Drawn {
    if s.dp_de.is_empty() {
        return Err(DrawErr::Missing("It needs frames.parquet with at least two strain bins per (N, μ) (frames spread over the loading, not only the steady state).".into()));
    }
    let mut sides: Vec<u32> = s.dp_de.iter().map(|r| r.sides).collect();
    sides.sort_unstable();
    sides.dedup();
    let mut mus: Vec<f64> = s.dp_de.iter().map(|r| r.friction).collect();
    mus.sort_unstable_by(f64::total_cmp);
    mus.dedup();
    let mut panels = Vec::new();
    for &n in &sides {
        for &mu in &mus {
            panels.push(
                (3..=s.config.k_max)
                    .map(|k| {
                        let label = k.to_string();
                        let pts = s.dp_de.iter().filter(|r| r.sides == n && r.friction == mu && r.k == label).map(|r| (r.strain, r.dp_de)).collect();
                        let mut se = Series::new(format!("k = {k}"), (k - 3) as usize, pts);
                        se.markers = false;
                        se
                    })
                    .collect(),
            );
        }
    }
    let layout = Layout::Grid { rows: sides.iter().map(|n| format!("N = {n}")).collect(), cols: mus.iter().map(|&m| mu_label(m)).collect() };
    let f = Facets { layout, panels, x_label: "shear strain ε".into(), y_label: "dP(k | N)/dε".into(), x_log: false, x_range: None, y_share: ShareY::Row, zero_line: true, y_clip: None };
    Ok(draw_facets(out, &f)?)
}
