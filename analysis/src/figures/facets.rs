//! Small multiples that read at one column width: a grid of panels sharing their axes, with
//! tick labels only on the outer panels, one axis description per figure, row and column
//! headers, and a single legend strip on top.
//!
//! Every figure of the paper is printed at `\columnwidth` (≈ 8.5 cm). A facet figure is always
//! [`WIDTH`] px wide and its fonts are sized against that width, so printed at one column its
//! tick labels are ≈ 6.7 pt and its axis descriptions ≈ 7.2 pt whatever the number of panels
//! (a 4 × 5 grid of self-labelled 520 px panels, the earlier layout, printed at 1.9 pt).

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::panel::{draw_series, finite_range, Series};
use super::style::{self, colour, trim, FONT};
use super::FigError;

/// Figure width \[px\]: text sizes below are chosen for this width printed at 8.5 cm.
pub const WIDTH: u32 = 1000;
const TICK: u32 = 34;
const LABEL: u32 = 37;
const LEGEND: u32 = 34;
const HEADER: u32 = 34;
/// Rough advance of one character [px per px of font size], for layout only.
const CHAR_W: f64 = 0.52;

/// How panels are arranged and headed.
#[derive(Clone, Debug)]
pub enum Layout {
    /// `rows × cols` panels; a header over each column (top row) and beside each row (right).
    Grid { rows: Vec<String>, cols: Vec<String> },
    /// Panels in reading order, `cols` to a row, each with a title strip above it.
    Wrap { titles: Vec<String>, cols: usize },
}

/// Which panels share a y axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShareY {
    /// One y range for the whole figure.
    All,
    /// One y range per row.
    Row,
    /// Every panel its own range and tick labels.
    None,
}

/// A facet figure.
#[derive(Clone, Debug)]
pub struct Facets {
    pub layout: Layout,
    /// Series of each panel, in reading order.
    pub panels: Vec<Vec<Series>>,
    pub x_label: String,
    pub y_label: String,
    pub x_log: bool,
    pub x_range: Option<(f64, f64)>,
    pub y_share: ShareY,
    /// Draw a thin line at y = 0 (derivatives).
    pub zero_line: bool,
    /// Robust y range: cover the points between the `q` and `1 − q` quantiles of each shared
    /// group (error bars ignored) instead of all of them; points beyond are drawn as ▲/▼ on
    /// the panel's edge and the legend says so. `None`: every point is inside the axes.
    pub y_clip: Option<f64>,
}

impl Facets {
    fn shape(&self) -> (usize, usize) {
        match &self.layout {
            Layout::Grid { rows, cols } => (rows.len(), cols.len()),
            Layout::Wrap { titles, cols } => {
                let c = (*cols).clamp(1, titles.len().max(1));
                (titles.len().div_ceil(c), c)
            }
        }
    }
}

/// "Nice" tick values covering `[lo, hi]`, about `target` of them (steps 1, 2, 2.5, 5 × 10ⁿ).
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, usize) {
    if !(hi > lo) || !lo.is_finite() || !hi.is_finite() {
        return (vec![lo], 0);
    }
    let raw = (hi - lo) / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let (step_n, extra) = [(1.0, 0), (2.0, 0), (2.5, 1), (5.0, 0), (10.0, 0)].into_iter().find(|&(s, _)| s * mag >= 0.75 * raw).unwrap_or((10.0, 0));
    let step = step_n * mag;
    let decimals = ((-step.log10().floor()) as i64 + extra).clamp(0, 8) as usize;
    let first = (lo / step).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    ((first..=last).map(|i| i as f64 * step).collect(), decimals)
}

/// Log-axis labels: the powers of ten within `[lo, hi]` (x values, not log10).
fn decades(lo: f64, hi: f64) -> Vec<f64> {
    let (a, b) = (lo.log10().ceil() as i32, (hi.log10() + 1e-9).floor() as i32);
    (a..=b).map(|e| 10f64.powi(e)).collect()
}

fn text_w(s: &str, size: u32) -> i32 {
    (s.chars().count() as f64 * CHAR_W * size as f64).ceil() as i32
}

fn font(size: u32, h: HPos, v: VPos) -> TextStyle<'static> {
    TextStyle::from((FONT, size).into_font()).pos(Pos::new(h, v))
}

/// One legend entry: label, colour, dashed, marker only.
type Entry = (String, usize, bool, bool);

fn legend_entries(f: &Facets) -> Vec<Entry> {
    let mut v: Vec<Entry> = Vec::new();
    for s in f.panels.iter().flatten() {
        if !s.label.is_empty() && !v.iter().any(|e| e.0 == s.label) {
            v.push((s.label.clone(), s.colour, s.dashed, !s.line));
        }
    }
    v
}

/// Lay the legend out in rows within `width`; returns (x offset, row) per entry and the rows.
fn legend_rows(entries: &[Entry], width: i32) -> (Vec<(i32, i32)>, i32) {
    let (mut x, mut row, mut pos) = (0, 0, Vec::new());
    for e in entries {
        let w = 42 + text_w(&e.0, LEGEND) + 20;
        if x > 0 && x + w > width {
            x = 0;
            row += 1;
        }
        pos.push((x, row));
        x += w;
    }
    (pos, if entries.is_empty() { 0 } else { row + 1 })
}

/// Draw the figure into an SVG at `out`; returns the number of non-empty series drawn.
pub fn draw_facets(out: &Path, f: &Facets) -> Result<usize, FigError> {
    let (nr, nc) = f.shape();
    let wrap = matches!(f.layout, Layout::Wrap { .. });
    let row_headers = matches!(&f.layout, Layout::Grid { rows, .. } if rows.iter().any(|r| !r.is_empty()));
    let tick_w = 4 + text_w("−0.000", TICK);
    let (left, right, bottom) = (LABEL as i32 + 16 + tick_w, if row_headers { HEADER as i32 + 20 } else { 16 }, TICK as i32 + LABEL as i32 + 34);
    let gap_x = if f.y_share == ShareY::None { tick_w + 12 } else { 24 };
    let strip = HEADER as i32 + 14;
    let gap_y = if wrap { strip + 4 } else { 14 };
    let entries = legend_entries(f);
    let (legend_pos, legend_n) = legend_rows(&entries, WIDTH as i32 - 32);
    let legend_h = if legend_n > 0 { legend_n * (LEGEND as i32 + 14) + 10 } else { 0 };
    let top = legend_h + strip;
    let pw = (WIDTH as i32 - left - right - (nc as i32 - 1) * gap_x) / nc as i32;
    let ph = ((pw as f64 * 0.72) as i32).clamp(130, 320);
    let height = top + nr as i32 * ph + (nr as i32 - 1) * gap_y + bottom;

    let root = SVGBackend::new(out, (WIDTH, height as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(FigError::plot)?;

    // Shared ranges.
    let tx = |x: f64| if f.x_log { x.log10() } else { x };
    let xs = f.panels.iter().flatten().flat_map(|s| s.points.iter().map(|q| tx(q.0)));
    let (x0, x1) = f.x_range.map(|(a, b)| (tx(a), tx(b))).or_else(|| finite_range(xs)).unwrap_or((0.0, 1.0));
    let y_of = |ps: &[&Vec<Series>]| {
        if let Some(q) = f.y_clip {
            let mut v: Vec<f64> = ps.iter().flat_map(|p| p.iter()).flat_map(|s| s.points.iter().map(|p| p.1)).filter(|y| y.is_finite()).collect();
            if !v.is_empty() {
                v.sort_unstable_by(f64::total_cmp);
                let at = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
                let (lo, hi) = (at(q), at(1.0 - q));
                let (lo, hi) = if f.zero_line { (lo.min(0.0), hi.max(0.0)) } else { (lo, hi) };
                return finite_range([lo, hi].into_iter()).unwrap_or((0.0, 1.0));
            }
        }
        let ys = ps.iter().flat_map(|p| p.iter()).flat_map(|s| {
            s.points.iter().enumerate().flat_map(move |(i, q)| {
                let e = s.err.as_ref().map(|e| e[i]).filter(|e| e.is_finite()).unwrap_or(0.0);
                [q.1 - e, q.1 + e]
            })
        });
        finite_range(ys.chain(f.zero_line.then_some(0.0))).unwrap_or((0.0, 1.0))
    };
    let all: Vec<&Vec<Series>> = f.panels.iter().collect();
    let y_all = y_of(&all);
    let y_range = |i: usize| match f.y_share {
        ShareY::All => y_all,
        ShareY::Row => y_of(&all.iter().skip(i / nc * nc).take(nc).copied().collect::<Vec<_>>()),
        ShareY::None => y_of(&all[i..=i]),
    };
    let x_text = |t: f64, dec: usize| if f.x_log { style::tick(10f64.powf(t)) } else { trim(format!("{t:.dec$}")) };
    let (x_ticks, x_dec) = if f.x_log { log_ticks(f, x0, x1, pw, &x_text) } else { linear_ticks(x0, x1, pw, gap_x / 2 - 4, &x_text) };

    let mut drawn = 0;
    let mut off_scale = false;
    for (i, series) in f.panels.iter().enumerate() {
        let (r, c) = (i / nc, i % nc);
        let (px, py) = (left + c as i32 * (pw + gap_x), top + r as i32 * (ph + gap_y));
        let area = root.clone().shrink((px, py), (pw, ph));
        let (y0, y1) = y_range(i);
        let (y_ticks, y_dec) = vertical_ticks(y0, y1, ph);
        let mut chart = ChartBuilder::on(&area).build_cartesian_2d(x0..x1, y0..y1).map_err(FigError::plot)?;
        let grid = RGBColor(225, 225, 225).stroke_width(1);
        chart.draw_series(x_ticks.iter().map(|&t| PathElement::new(vec![(t, y0), (t, y1)], grid))).map_err(FigError::plot)?;
        chart.draw_series(y_ticks.iter().map(|&t| PathElement::new(vec![(x0, t), (x1, t)], grid))).map_err(FigError::plot)?;
        if f.zero_line && y0 < 0.0 && y1 > 0.0 {
            chart.draw_series(std::iter::once(PathElement::new(vec![(x0, 0.0), (x1, 0.0)], RGBColor(120, 120, 120).stroke_width(1)))).map_err(FigError::plot)?;
        }
        for s in series {
            if draw_series(&mut chart, s, &tx, false)? {
                drawn += 1;
            }
            let c = colour(s.colour).filled();
            for &(x, y) in s.points.iter().filter(|p| p.0.is_finite() && (p.1 > y1 || p.1 < y0)) {
                let (bx, by) = chart.backend_coord(&(tx(x), if y > y1 { y1 } else { y0 }));
                let (d, tip) = if y > y1 { (9, by - 1) } else { (-9, by + 1) };
                root.draw(&Polygon::new(vec![(bx, tip), (bx - 6, tip + d), (bx + 6, tip + d)], c)).map_err(FigError::plot)?;
                off_scale = true;
            }
        }
        area.draw(&Rectangle::new([(0, 0), (pw - 1, ph - 1)], RGBColor(90, 90, 90).stroke_width(1))).map_err(FigError::plot)?;
        // Tick labels on the outer panels only (every panel when y is not shared).
        let last_in_col = r == nr - 1 || i + nc >= f.panels.len();
        if last_in_col {
            for &t in &x_ticks {
                let (bx, by) = chart.backend_coord(&(t, y0));
                root.draw(&PathElement::new(vec![(bx, by), (bx, by + 6)], BLACK.stroke_width(1))).map_err(FigError::plot)?;
                root.draw(&Text::new(x_text(t, x_dec), (bx, by + 9), font(TICK, HPos::Center, VPos::Top))).map_err(FigError::plot)?;
            }
        }
        if c == 0 || f.y_share == ShareY::None {
            for &t in &y_ticks {
                let (bx, by) = chart.backend_coord(&(x0, t));
                root.draw(&PathElement::new(vec![(bx - 6, by), (bx, by)], BLACK.stroke_width(1))).map_err(FigError::plot)?;
                root.draw(&Text::new(format!("{t:.y_dec$}").replace('-', "−"), (bx - 9, by), font(TICK, HPos::Right, VPos::Center))).map_err(FigError::plot)?;
            }
        }
        // Headers.
        match &f.layout {
            Layout::Wrap { titles, .. } => {
                root.draw(&Text::new(titles[i].clone(), (px + pw / 2, py - 8), font(HEADER, HPos::Center, VPos::Bottom))).map_err(FigError::plot)?;
            }
            Layout::Grid { rows, cols } => {
                if r == 0 {
                    root.draw(&Text::new(cols[c].clone(), (px + pw / 2, py - 8), font(HEADER, HPos::Center, VPos::Bottom))).map_err(FigError::plot)?;
                }
                if c == nc - 1 && row_headers {
                    let st = TextStyle::from((FONT, HEADER).into_font().transform(FontTransform::Rotate90)).pos(Pos::new(HPos::Center, VPos::Center));
                    root.draw(&Text::new(rows[r].clone(), (px + pw + 10 + HEADER as i32 / 2, py + ph / 2), st)).map_err(FigError::plot)?;
                }
            }
        }
    }
    // Axis descriptions, once.
    let plot_mid_x = left + (WIDTH as i32 - left - right) / 2;
    root.draw(&Text::new(f.x_label.clone(), (plot_mid_x, height - 10), font(LABEL, HPos::Center, VPos::Bottom))).map_err(FigError::plot)?;
    if !f.y_label.is_empty() {
        let st = TextStyle::from((FONT, LABEL).into_font().transform(FontTransform::Rotate270)).pos(Pos::new(HPos::Center, VPos::Center));
        root.draw(&Text::new(f.y_label.clone(), (LABEL as i32 / 2 + 6, top + (height - top - bottom) / 2), st)).map_err(FigError::plot)?;
    }
    // Legend strip.
    for (e, &(dx, row)) in entries.iter().zip(&legend_pos) {
        let (x, y) = (16 + dx, 8 + row * (LEGEND as i32 + 14) + LEGEND as i32 / 2);
        let c = colour(e.1);
        let st = c.stroke_width(style::LINE + 1);
        if e.3 {
            root.draw(&Circle::new((x + 18, y), 6, c.filled())).map_err(FigError::plot)?;
        } else if e.2 {
            root.draw(&PathElement::new(vec![(x, y), (x + 14, y)], st)).map_err(FigError::plot)?;
            root.draw(&PathElement::new(vec![(x + 22, y), (x + 36, y)], st)).map_err(FigError::plot)?;
        } else {
            root.draw(&PathElement::new(vec![(x, y), (x + 36, y)], st)).map_err(FigError::plot)?;
        }
        root.draw(&Text::new(e.0.clone(), (x + 44, y), font(LEGEND, HPos::Left, VPos::Center))).map_err(FigError::plot)?;
    }
    if off_scale {
        let note = "▲▼ beyond the axis";
        root.draw(&Text::new(note, (WIDTH as i32 - right, height - 10), font(LEGEND, HPos::Right, VPos::Bottom))).map_err(FigError::plot)?;
    }
    root.present().map_err(FigError::plot)?;
    Ok(drawn)
}

/// As many nice linear ticks as fit `pw` px with their labels apart (at most 5); a label that
/// would reach more than `overhang` px past the panel edge is dropped.
fn linear_ticks(x0: f64, x1: f64, pw: i32, overhang: i32, text: &dyn Fn(f64, usize) -> String) -> (Vec<f64>, usize) {
    let px = |t: f64| (t - x0) / (x1 - x0) * pw as f64;
    let mut best = nice_ticks(x0, x1, 1);
    for target in 2..=5 {
        let (t, d) = nice_ticks(x0, x1, target);
        let w = |v: f64| text_w(&text(v, d), TICK) as f64;
        let t: Vec<f64> = t.into_iter().filter(|&v| px(v) - w(v) / 2.0 >= -overhang as f64 && px(v) + w(v) / 2.0 <= (pw + overhang) as f64).collect();
        let apart = t.windows(2).all(|p| px(p[1]) - px(p[0]) >= (w(p[0]) + w(p[1])) / 2.0 + 14.0);
        if apart && t.len() > best.0.len() {
            best = (t, d);
        }
    }
    best
}

/// As many nice ticks (at most 5) as fit `ph` px with a quarter of a label height between their labels.
fn vertical_ticks(y0: f64, y1: f64, ph: i32) -> (Vec<f64>, usize) {
    let mut best = nice_ticks(y0, y1, 1);
    for target in 2..=5 {
        let (t, d) = nice_ticks(y0, y1, target);
        let gap = if t.len() > 1 { (t[1] - t[0]) / (y1 - y0) * ph as f64 } else { f64::INFINITY };
        if gap >= 1.25 * TICK as f64 && t.len() > best.0.len() {
            best = (t, d);
        }
    }
    best
}

/// Log-axis ticks (log10 x): at the data x values when their labels fit apart, else at the
/// powers of ten.
fn log_ticks(f: &Facets, x0: f64, x1: f64, pw: i32, text: &dyn Fn(f64, usize) -> String) -> (Vec<f64>, usize) {
    let mut v: Vec<f64> = f.panels.iter().flatten().filter(|s| !s.dashed).flat_map(|s| s.points.iter().map(|q| q.0)).filter(|x| *x > 0.0 && x.is_finite()).map(f64::log10).collect();
    v.sort_unstable_by(f64::total_cmp);
    v.dedup();
    let px = |t: f64| (t - x0) / (x1 - x0) * pw as f64;
    let fits = v.windows(2).all(|w| px(w[1]) - px(w[0]) >= (text_w(&text(w[0], 0), TICK) + text_w(&text(w[1], 0), TICK)) as f64 / 2.0 + 12.0);
    if !v.is_empty() && fits {
        return (v, 0);
    }
    (decades(10f64.powf(x0), 10f64.powf(x1)).into_iter().map(f64::log10).collect(), 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_ticks_cover_the_range_with_round_steps() {
        let (t, d) = nice_ticks(0.0, 0.16, 3);
        assert_eq!((t.len(), d), (4, 2));
        assert!((t[3] - 0.15).abs() < 1e-12);
        let (t, d) = nice_ticks(1.4, 2.6, 3);
        assert_eq!(d, 1);
        assert_eq!(t.len(), 3);
        assert!((t[0] - 1.5).abs() < 1e-12 && (t[2] - 2.5).abs() < 1e-12);
        let (t, d) = nice_ticks(-12.0, 17.0, 3);
        assert_eq!((t, d), (vec![-10.0, 0.0, 10.0], 0));
        assert_eq!(nice_ticks(1.0, 1.0, 3).0, vec![1.0]);
        assert_eq!(decades(0.01, 10.0), vec![0.01, 0.1, 1.0, 10.0]);
    }

    #[test]
    fn narrow_panels_keep_at_least_two_labelled_strain_ticks() {
        let text = |t: f64, d: usize| trim(format!("{t:.d$}"));
        let (t, _) = linear_ticks(-0.008, 0.168, 137, 8, &text);
        assert!(t.len() >= 2 && t[0] == 0.0, "{t:?}");
        // Wide panels get more, never labels that collide.
        let (t, d) = linear_ticks(-0.008, 0.168, 400, 8, &text);
        assert!(t.len() >= 3, "{t:?}");
        let px = |v: f64| (v + 0.008) / 0.176 * 400.0;
        for p in t.windows(2) {
            let w = |v: f64| text_w(&text(v, d), TICK) as f64;
            assert!(px(p[1]) - px(p[0]) >= (w(p[0]) + w(p[1])) / 2.0);
        }
    }

    #[test]
    fn legend_wraps_within_the_width() {
        let e: Vec<Entry> = (3..=12).map(|k| (format!("k = {k}"), 0, false, false)).collect();
        let (pos, rows) = legend_rows(&e, 860);
        assert_eq!(rows, 2);
        assert!(pos.iter().all(|&(x, _)| x + 44 + text_w("k = 12", LEGEND) <= 860));
    }
}
