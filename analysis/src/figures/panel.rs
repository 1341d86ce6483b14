//! Generic line/marker panels with error bars, dashed fit curves and a legend, laid out in a
//! grid — the building block of the data figures. A log-scaled x axis is drawn by plotting
//! log10 x and labelling the ticks with 10^v.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::style::{self, colour, trim, FONT};
use super::FigError;

/// A chart with f64 axes.
pub type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

/// One curve.
#[derive(Clone, Debug, Default)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// Symmetric error bar per point (NaN: none).
    pub err: Option<Vec<f64>>,
    /// Palette index.
    pub colour: usize,
    /// Dashed line (fits), no markers.
    pub dashed: bool,
    /// Draw markers at the points.
    pub markers: bool,
    /// Draw a line through the points.
    pub line: bool,
}

impl Series {
    /// A line with markers.
    pub fn new(label: impl Into<String>, colour: usize, points: Vec<(f64, f64)>) -> Self {
        Series { label: label.into(), points, colour, markers: true, line: true, ..Default::default() }
    }
    /// A dashed curve (a fit), no markers.
    pub fn dashed(label: impl Into<String>, colour: usize, points: Vec<(f64, f64)>) -> Self {
        Series { label: label.into(), points, colour, dashed: true, line: true, ..Default::default() }
    }
    /// With error bars.
    pub fn with_err(mut self, err: Vec<f64>) -> Self {
        self.err = Some(err);
        self
    }
}

/// One panel.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_log: bool,
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    pub series: Vec<Series>,
    pub legend: bool,
}

pub fn finite_range(v: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in v.filter(|x| x.is_finite()) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if lo > hi {
        return None;
    }
    if lo == hi {
        let d = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return Some((lo - d, hi + d));
    }
    let pad = 0.05 * (hi - lo);
    Some((lo - pad, hi + pad))
}

fn marker<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, s: &Series, pts: &[(f64, f64)], c: RGBColor) -> Result<(), FigError> {
    let st = c.filled();
    match s.colour % 4 {
        0 => chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, st))).map(|_| ()),
        1 => chart.draw_series(pts.iter().map(|&p| TriangleMarker::new(p, 5, st))).map(|_| ()),
        2 => chart.draw_series(pts.iter().map(|&p| EmptyElement::at(p) + Rectangle::new([(-4, -4), (4, 4)], st))).map(|_| ()),
        _ => chart.draw_series(pts.iter().map(|&p| Cross::new(p, 4, c.stroke_width(2)))).map(|_| ()),
    }
    .map_err(FigError::plot)
}

/// Draw one series (error bars, line or dashed curve or markers) on `chart`, x mapped by `tx`;
/// with `legend` its label is registered for the chart's legend. Returns false when it has no
/// finite point.
pub fn draw_series<'a, DB: DrawingBackend + 'a>(chart: &mut Chart<'a, DB>, s: &Series, tx: &dyn Fn(f64) -> f64, legend: bool) -> Result<bool, FigError> {
    let pts: Vec<(f64, f64)> = s.points.iter().map(|&(x, y)| (tx(x), y)).filter(|q| q.0.is_finite() && q.1.is_finite()).collect();
    if pts.is_empty() {
        return Ok(false);
    }
    let c = colour(s.colour);
    let st = c.stroke_width(style::LINE);
    if let Some(err) = &s.err {
        let bars: Vec<((f64, f64), f64)> =
            s.points.iter().zip(err).map(|(&(x, y), &e)| ((tx(x), y), e)).filter(|((x, y), e)| x.is_finite() && y.is_finite() && e.is_finite() && *e > 0.0).collect();
        chart.draw_series(bars.iter().map(|&((x, y), e)| PathElement::new(vec![(x, y - e), (x, y + e)], c.stroke_width(1)))).map_err(FigError::plot)?;
    }
    let (dashed, marker_only) = (s.dashed, !s.line);
    let anno = if s.dashed {
        chart.draw_series(DashedLineSeries::new(pts.clone(), 8, 5, st)).map_err(FigError::plot)?
    } else if s.line {
        chart.draw_series(LineSeries::new(pts.clone(), st)).map_err(FigError::plot)?
    } else {
        chart.draw_series(pts.iter().map(|&q| Circle::new(q, 3, c.filled()))).map_err(FigError::plot)?
    };
    if legend && !s.label.is_empty() {
        anno.label(s.label.as_str()).legend(move |(x, y)| -> DynElement<'static, DB, (i32, i32)> {
            if marker_only {
                Circle::new((x + 10, y), 4, c.filled()).into_dyn()
            } else if dashed {
                PathElement::new(vec![(x, y), (x + 8, y)], st).into_dyn()
            } else {
                PathElement::new(vec![(x, y), (x + 20, y)], st).into_dyn()
            }
        });
    }
    if s.markers && !s.dashed {
        marker(chart, s, &pts, c)?;
    }
    Ok(true)
}


/// Draw one panel on an area; returns the number of series drawn.
pub fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<usize, FigError> {
    let tx = |x: f64| if p.x_log { x.log10() } else { x };
    let xs = p.series.iter().flat_map(|s| s.points.iter().map(|q| tx(q.0)));
    let (x0, x1) = p.x_range.map(|(a, b)| (tx(a), tx(b))).or_else(|| finite_range(xs)).unwrap_or((0.0, 1.0));
    let ys = p.series.iter().flat_map(|s| {
        s.points.iter().enumerate().flat_map(move |(i, q)| {
            let e = s.err.as_ref().map(|e| e[i]).filter(|e| e.is_finite()).unwrap_or(0.0);
            [q.1 - e, q.1 + e]
        })
    });
    let (y0, y1) = p.y_range.or_else(|| finite_range(ys)).unwrap_or((0.0, 1.0));
    let mut b = ChartBuilder::on(area);
    b.margin(8).x_label_area_size(48).y_label_area_size(70);
    if !p.title.is_empty() {
        b.caption(&p.title, (FONT, style::TITLE));
    }
    let mut chart = b.build_cartesian_2d(x0..x1, y0..y1).map_err(FigError::plot)?;
    // Tick labels: decimals from the tick step (≈ span/6); a log axis is labelled at the data
    // x values (drawn below), not at plotters' linear key points of log10 x.
    let decimals = |span: f64| (-(span / 6.0).log10().floor()).clamp(0.0, 8.0) as usize;
    let (dx, dy) = (decimals(x1 - x0), decimals(y1 - y0));
    let fmt_x = |v: &f64| if p.x_log { String::new() } else { trim(format!("{v:.dx$}")) };
    let fmt_y = |v: &f64| trim(format!("{v:.dy$}"));
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .axis_desc_style((FONT, style::AXIS))
        .label_style((FONT, style::TICK))
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&fmt_x)
        .y_label_formatter(&fmt_y)
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(FigError::plot)?;
    let mut n = 0;
    for s in &p.series {
        if draw_series(&mut chart, s, &tx, true)? {
            n += 1;
        }
    }
    if p.x_log {
        let mut ticks: Vec<f64> = p.series.iter().filter(|s| !s.dashed).flat_map(|s| s.points.iter().map(|q| q.0)).filter(|x| x.is_finite() && *x > 0.0).collect();
        ticks.sort_unstable_by(f64::total_cmp);
        ticks.dedup();
        let base = area.get_base_pixel();
        for t in ticks {
            let (px, py) = chart.backend_coord(&(t.log10(), y0));
            let (px, py) = (px - base.0, py - base.1);
            area.draw(&PathElement::new(vec![(px, py), (px, py + 5)], BLACK.stroke_width(1))).map_err(FigError::plot)?;
            let font = TextStyle::from((FONT, style::TICK).into_font()).pos(Pos::new(HPos::Center, VPos::Top));
            area.draw(&Text::new(style::tick(t), (px, py + 8), font)).map_err(FigError::plot)?;
        }
    }
    if p.legend && p.series.iter().any(|s| !s.label.is_empty()) {
        chart
            .configure_series_labels()
            .label_font((FONT, style::LEGEND))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(150, 150, 150))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(FigError::plot)?;
    }
    Ok(n)
}

/// Draw `panels` in a `rows × cols` grid into an SVG; returns the series drawn.
pub fn draw_grid(out: &Path, grid: (usize, usize), panel_size: (u32, u32), title: &str, panels: &[Panel]) -> Result<usize, FigError> {
    let size = if grid == (1, 1) && title.is_empty() { panel_size } else { style::grid_size(grid.0, grid.1, panel_size) };
    let root = SVGBackend::new(out, size).into_drawing_area();
    root.fill(&WHITE).map_err(FigError::plot)?;
    let root = if title.is_empty() { root } else { root.titled(title, (FONT, style::TITLE + 2)).map_err(FigError::plot)? };
    let areas = root.split_evenly(grid);
    let mut n = 0;
    for (a, p) in areas.iter().zip(panels) {
        n += draw_panel(a, p)?;
    }
    root.present().map_err(FigError::plot)?;
    Ok(n)
}
