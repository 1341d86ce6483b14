//! Shared figure style: Okabe–Ito colours (colour-blind safe), a marker per series for
//! grey-scale prints, font sizes chosen so a 640 px wide single panel printed at one column
//! width (≈ 8.5 cm, as the paper prints its figures) has text of 6.7–7.3 pt (plotters' SVG
//! backend writes `font-size` = size / 1.24; `tests/figures_*.rs` check ≥ 6 pt on every
//! figure), a viridis-like sequential map for heatmaps, and the "data missing" placeholder.
//! Multi-panel figures use [`super::facets`], sized against its own fixed width.

use std::path::Path;

use plotters::prelude::*;

use super::FigError;

/// Okabe–Ito palette, ordered for contrast on white (yellow last).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0x00, 0x72, 0xB2), // blue
    RGBColor(0xD5, 0x5E, 0x00), // vermillion
    RGBColor(0x00, 0x9E, 0x73), // bluish green
    RGBColor(0xCC, 0x79, 0xA7), // reddish purple
    RGBColor(0xE6, 0x9F, 0x00), // orange
    RGBColor(0x56, 0xB4, 0xE9), // sky blue
    RGBColor(0x00, 0x00, 0x00), // black
    RGBColor(0xF0, 0xE4, 0x42), // yellow
];

/// Colour of series `i`.
pub fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Font family.
pub const FONT: &str = "sans-serif";
/// Axis description, tick label, legend and title sizes \[px\].
pub const AXIS: u32 = 24;
pub const TICK: u32 = 22;
pub const LEGEND: u32 = 22;
pub const TITLE: u32 = 24;
/// Single-panel size \[px\].
pub const SINGLE: (u32, u32) = (640, 480);
/// Line width \[px\].
pub const LINE: u32 = 2;

/// Size of a grid of `rows × cols` panels of `panel` px.
pub fn grid_size(rows: usize, cols: usize, panel: (u32, u32)) -> (u32, u32) {
    (panel.0 * cols as u32, panel.1 * rows as u32 + 40)
}

/// Format a number with ≈ 2 significant digits for tick labels (no trailing zeros).
pub fn tick(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return "0".into();
    }
    let d = (2 - v.abs().log10().floor() as i32 - 1).clamp(0, 6) as usize;
    trim(format!("{v:.d$}"))
}

/// Drop trailing zeros of a decimal label: "0.10" → "0.1", "3.0" → "3".
pub fn trim(s: String) -> String {
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
}

/// Viridis-like sequential colour map, t ∈ [0, 1] (piecewise linear through 6 anchors).
pub fn viridis(t: f64) -> RGBColor {
    const A: [(f64, f64, f64); 6] = [(68., 1., 84.), (65., 68., 135.), (42., 120., 142.), (34., 168., 132.), (122., 209., 81.), (253., 231., 37.)];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let x = t * (A.len() - 1) as f64;
    let i = (x.floor() as usize).min(A.len() - 2);
    let f = x - i as f64;
    let l = |a: f64, b: f64| (a + (b - a) * f).round() as u8;
    RGBColor(l(A[i].0, A[i + 1].0), l(A[i].1, A[i + 1].1), l(A[i].2, A[i + 1].2))
}

/// Escape text for the SVG placeholder.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// Write the placeholder SVG of a figure whose data are missing: the title and which runs it
/// needs, line by line. No axes are drawn.
pub fn missing(out: &Path, number: u32, title: &str, reason: &str) -> Result<(), FigError> {
    let mut lines = vec![format!("Figure {number}: {title}"), "Not drawn: the data it needs are missing.".to_string()];
    for para in reason.split('\n') {
        let mut cur = String::new();
        for w in para.split_whitespace() {
            if cur.len() + w.len() > 70 {
                lines.push(std::mem::take(&mut cur));
            }
            if !cur.is_empty() {
                cur.push(' ');
            }
            cur.push_str(w);
        }
        lines.push(cur);
    }
    let h = 60 + 28 * lines.len();
    let mut s = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" data-missing=\"true\">\n<rect x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" fill=\"#FFFFFF\"/>\n",
        w = SINGLE.0
    );
    for (i, l) in lines.iter().enumerate() {
        let weight = if i == 0 { " font-weight=\"bold\"" } else { "" };
        s.push_str(&format!("<text x=\"20\" y=\"{}\" font-family=\"{FONT}\" font-size=\"{LEGEND}\"{weight}>{}</text>\n", 40 + 28 * i, esc(l)));
    }
    s.push_str("</svg>\n");
    std::fs::write(out, s).map_err(|e| FigError::Io { path: out.to_path_buf(), source: e })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_and_colours() {
        assert_eq!(tick(0.01), "0.01");
        assert_eq!(tick(10.0), "10");
        assert_eq!(tick(0.316), "0.32");
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(colour(8), PALETTE[0]);
    }
}
