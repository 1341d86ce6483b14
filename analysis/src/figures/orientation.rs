//! Figures 13–15: the steady-state θc distribution, the PDF of Δθ per k, and the (Δθ, τ/p)
//! heatmap.

use std::path::Path;

use plotters::prelude::*;

use super::panel::{draw_grid, Panel, Series};
use super::style::{self, viridis, FONT, SINGLE};
use super::{DrawErr, Drawn, FigError};
use crate::statistics::means::AnglePdf;
use crate::statistics::Stats;

fn pdf_series(a: &AnglePdf, label: String, colour: usize) -> Series {
    let mut s = Series::new(label, colour, a.hist.centres().into_iter().zip(a.hist.pdf()).collect());
    s.markers = false;
    s
}

/// Figure 13: PDF of θc (ellipse major axis against the horizontal) in the steady state, a
/// curve per N (all μ, 4 ≤ k ≤ k_max pooled).
pub fn fig13(s: &Stats, out: &Path) -> Drawn {
    let pdfs: Vec<&AnglePdf> = s.angle_pdfs.iter().filter(|a| a.quantity == "theta_c").collect();
    if pdfs.is_empty() {
        return Err(DrawErr::Missing("It needs steady-state cells with k ≥ 4 and a fitted ellipse (finite θc) in cells.parquet.".into()));
    }
    let series = pdfs.iter().enumerate().map(|(i, a)| pdf_series(a, format!("N = {}", a.group), i)).collect();
    let p = Panel { x_label: "cell orientation θc [deg]".into(), y_label: "PDF [1/deg]".into(), x_range: Some((-90.0, 90.0)), series, legend: true, ..Default::default() };
    Ok(draw_grid(out, (1, 1), SINGLE, "", &[p])?)
}

/// Figure 14: PDF of Δθ = θc − θs per k (steady state, all N and μ pooled).
pub fn fig14(s: &Stats, out: &Path) -> Drawn {
    let pdfs: Vec<&AnglePdf> = s.angle_pdfs.iter().filter(|a| a.quantity == "dtheta").collect();
    if pdfs.is_empty() {
        return Err(DrawErr::Missing("It needs steady-state cells with k ≥ 4, a fitted ellipse and a principal stress axis (finite Δθ) in cells.parquet.".into()));
    }
    let series = pdfs.iter().map(|a| pdf_series(a, format!("k = {}", a.group), (a.group - 3) as usize)).collect();
    let p = Panel { x_label: "Δθ = θc − θs [deg]".into(), y_label: "PDF [1/deg]".into(), x_range: Some((-90.0, 90.0)), series, legend: true, ..Default::default() };
    Ok(draw_grid(out, (1, 1), SINGLE, "", &[p])?)
}

/// Figure 15: relative frequency of cells in the (Δθ, τ/p) plane (steady state, k ≥ 4),
/// viridis colour scale with a colour bar.
pub fn fig15(s: &Stats, out: &Path) -> Drawn {
    let Some(m) = &s.heatmap else {
        return Err(DrawErr::Missing("It needs steady-state cells with k ≥ 4 and finite Δθ and τ/p in cells.parquet.".into()));
    };
    let draw = || -> Result<usize, FigError> {
        // The colour bar widens the figure past a single panel: fonts scale with the width so
        // the text prints at the single panels' size at one column width.
        const W: u32 = 820;
        let fs = |base: u32| (base as f64 * W as f64 / style::SINGLE.0 as f64).round() as u32;
        let root = SVGBackend::new(out, (W, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(FigError::plot)?;
        let (main, bar) = root.split_horizontally(650);
        let fmax = m.freq.iter().cloned().fold(0.0, f64::max).max(f64::MIN_POSITIVE);
        // τ/p is of order 1/P0 [m/N]; label it in units of 10^e m/N.
        let e = m.y_range[1].abs().log10().floor() as i32;
        let sc = 10f64.powi(-e);
        let (y0, y1) = (m.y_range[0] * sc, m.y_range[1] * sc);
        let mut chart = ChartBuilder::on(&main)
            .margin(10)
            .caption(format!("{} steady-state cells (k ≥ 4)", m.cells), (FONT, fs(style::LEGEND)))
            .x_label_area_size(60)
            .y_label_area_size(96)
            .build_cartesian_2d(m.x_range[0]..m.x_range[1], y0..y1)
            .map_err(FigError::plot)?;
        let fmt = |v: &f64| style::tick(*v);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("Δθ = θc − θs [deg]")
            .y_desc(format!("τ/p [10^{e} m/N]"))
            .axis_desc_style((FONT, fs(style::AXIS)))
            .label_style((FONT, fs(style::TICK)))
            .x_labels(5)
            .y_labels(5)
            .x_label_formatter(&fmt)
            .y_label_formatter(&fmt)
            .draw()
            .map_err(FigError::plot)?;
        let (dx, dy) = ((m.x_range[1] - m.x_range[0]) / m.nx as f64, (y1 - y0) / m.ny as f64);
        chart
            .draw_series((0..m.ny).flat_map(|iy| (0..m.nx).map(move |ix| (ix, iy))).filter(|&(ix, iy)| m.freq[iy * m.nx + ix] > 0.0).map(|(ix, iy)| {
                let x = m.x_range[0] + ix as f64 * dx;
                let y = y0 + iy as f64 * dy;
                Rectangle::new([(x, y), (x + dx, y + dy)], viridis(m.freq[iy * m.nx + ix] / fmax).filled())
            }))
            .map_err(FigError::plot)?;
        // Colour bar: relative frequency 0 … max.
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(40)
            .margin_bottom(70)
            .margin_right(44)
            .y_label_area_size(0)
            .right_y_label_area_size(86)
            .build_cartesian_2d(0.0..1.0, 0.0..fmax)
            .map_err(FigError::plot)?;
        let fmt2 = |v: &f64| style::tick(*v);
        cb.configure_mesh().disable_mesh().disable_x_axis().y_labels(4).y_label_formatter(&fmt2).label_style((FONT, fs(style::TICK))).draw().map_err(FigError::plot)?;
        let steps = 64;
        cb.draw_series((0..steps).map(|i| {
            let a = fmax * i as f64 / steps as f64;
            let b = fmax * (i + 1) as f64 / steps as f64;
            Rectangle::new([(0.0, a), (1.0, b)], viridis((i as f64 + 0.5) / steps as f64).filled())
        }))
        .map_err(FigError::plot)?;
        let vert = (FONT, fs(style::LEGEND)).into_font().transform(FontTransform::Rotate270);
        root.draw(&Text::new("relative frequency", (W as i32 - 30, 400), vert)).map_err(FigError::plot)?;
        root.present().map_err(FigError::plot)?;
        Ok(1)
    };
    Ok(draw()?)
}
