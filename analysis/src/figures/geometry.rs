//! Figures 1–3 and 10, drawn over real recorded frames.
//!
//! The runs come from `DIR/summary.json` (`runs[].meta.path`, tried as written and relative
//! to DIR). For each figure one steady-state frame is used: the recorded frame whose
//! `/walls` strain is closest to the middle of the window (default 0.12); it is analysed with
//! [`analyze_frame`] (default options), which gives the cell polygons (contact points as
//! vertices), orders k, centroids and fitted ellipses. Coordinates are drawn in mm with equal
//! x and y scales. Grains are the regular N-gons of their circum-radius and orientation.
//!
//! Figure 2 draws the quadrons of one k = 8 cell: for consecutive cell vertices (contacts)
//! c_i, c_{i+1} the grain p between them is the one both contacts share; the quadron is the
//! quadrilateral (c_i, grain point, c_{i+1}, cell centroid) with the grain point the mean of
//! p's contact points and the cell centroid the mean of the cell's vertices — the analysis
//! defaults (`GrainPoint::ContactMean`, `CellCentroid::VertexMean`), recomputed here from all of
//! p's recorded contacts (those to rattlers included, which the analysis drops).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use quadron::load::RecordReader;
use quadron::model::Frame;

use super::style::{self, colour, FONT};
use super::{mu_label, DrawErr, Drawn, FigError, Inputs};
use crate::frame_analysis::{analyze_frame, FrameResult, Options, StageTimes};

/// A run listed in summary.json.
#[derive(Clone, Debug)]
pub struct RecordedRun {
    pub path: PathBuf,
    pub sides: u32,
    pub friction: f64,
}

/// The recorded runs of `dir/summary.json` whose files exist.
pub fn recorded_runs(dir: &Path) -> Result<Vec<RecordedRun>, String> {
    let p = dir.join("summary.json");
    let text = std::fs::read_to_string(&p).map_err(|_| format!("It is drawn over a recorded frame, and {} was not found: run `cells analyze RUN.mcap… --out {}` first.", p.display(), dir.display()))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| format!("{} is not valid JSON: {e}", p.display()))?;
    let mut out = Vec::new();
    let mut absent = Vec::new();
    for r in v["runs"].as_array().into_iter().flatten() {
        let m = &r["meta"];
        let Some(path) = m["path"].as_str() else { continue };
        let cands = [PathBuf::from(path), dir.join(path)];
        match cands.iter().find(|c| c.exists()) {
            Some(c) => out.push(RecordedRun { path: c.clone(), sides: m["sides"].as_u64().unwrap_or(0) as u32, friction: m["friction"].as_f64().unwrap_or(f64::NAN) }),
            None => absent.push(path.to_string()),
        }
    }
    if out.is_empty() {
        return Err(format!(
            "It is drawn over a recorded frame, and none of the .mcap files listed in {} is readable{}.",
            p.display(),
            if absent.is_empty() { String::new() } else { format!(" (missing: {})", absent.join(", ")) }
        ));
    }
    Ok(out)
}

/// One analysed steady-state frame.
pub struct Scene {
    pub frame: Frame,
    pub result: FrameResult,
    pub run: quadron::Run,
    pub strain: f64,
}

/// Read the frame of `path` with strain closest to `target` and analyse it.
pub fn load_scene(path: &Path, target: f64) -> Result<Scene, FigError> {
    let r = RecordReader::open(path)?;
    let mut best: Option<(f64, Frame)> = None;
    for f in r.frames()? {
        let f = f?;
        let d = (f.walls.strain - target).abs();
        if best.as_ref().is_none_or(|(bd, _)| d < *bd) {
            best = Some((d, f));
        }
    }
    let (_, frame) = best.ok_or_else(|| FigError::Plot(format!("{} has no frame", path.display())))?;
    let result = analyze_frame(&frame, &Options::default(), &mut StageTimes::default())?;
    Ok(Scene { strain: frame.walls.strain, run: r.run().clone(), frame, result })
}

const MM: f64 = 1e3;

fn grain_outline(f: &Frame, g: usize) -> Vec<(f64, f64)> {
    let p = &f.particles;
    let n = p.sides[g].max(3) as usize;
    let (x, y, r, a) = (p.x[g] as f64, p.y[g] as f64, p.radius[g] as f64, p.angle[g] as f64);
    (0..n).map(|j| {
        let t = a + 2.0 * std::f64::consts::PI * j as f64 / n as f64;
        ((x + r * t.cos()) * MM, (y + r * t.sin()) * MM)
    }).collect()
}

fn cell_polygon(res: &FrameResult, c: usize) -> Vec<(f64, f64)> {
    let cc = &res.cells;
    let (a, b) = (cc.voff[c] as usize, cc.voff[c + 1] as usize);
    (a..b).map(|i| (cc.vx[i] as f64 * MM, cc.vy[i] as f64 * MM)).collect()
}

fn k_colour(k: u32) -> RGBColor {
    colour((k.clamp(3, 9) - 3) as usize)
}

type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

/// A chart with equal scales on [x0, x1] × [y0, y1] (mm).
fn chart<'a, 'b>(area: &'a DrawingArea<SVGBackend<'b>, Shift>, caption: &str, x: (f64, f64), y: (f64, f64)) -> Result<Chart<'a, 'b>, FigError> {
    let mut c = ChartBuilder::on(area)
        .margin(6)
        .caption(caption, (FONT, style::LEGEND))
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(FigError::plot)?;
    let fmt = |v: &f64| style::tick(*v);
    c.configure_mesh().disable_mesh().x_desc("x [mm]").y_desc("y [mm]").axis_desc_style((FONT, style::AXIS)).label_style((FONT, style::TICK)).x_labels(4).y_labels(4).x_label_formatter(&fmt).y_label_formatter(&fmt).draw().map_err(FigError::plot)?;
    Ok(c)
}

/// Square window of half-width `h` [mm] at the box centre, and the box aspect.
fn window(f: &Frame, frac: f64) -> ((f64, f64), (f64, f64)) {
    let w = &f.walls;
    let (cx, cy) = (0.5 * (w.left + w.right) * MM, 0.5 * (w.bottom + w.top) * MM);
    let h = frac * (w.right - w.left).min(w.top - w.bottom) * MM;
    ((cx - h, cx + h), (cy - h, cy + h))
}

fn inside(p: &[(f64, f64)], x: (f64, f64), y: (f64, f64)) -> bool {
    p.iter().all(|q| q.0 >= x.0 && q.0 <= x.1 && q.1 >= y.0 && q.1 <= y.1)
}

fn draw_grains(ch: &mut Chart, f: &Frame, x: (f64, f64), y: (f64, f64), fill: RGBAColor) -> Result<(), FigError> {
    let polys: Vec<Vec<(f64, f64)>> = (0..f.grain_count()).map(|g| grain_outline(f, g)).filter(|p| inside(p, x, y)).collect();
    ch.draw_series(polys.iter().map(|p| Polygon::new(p.clone(), fill.filled()))).map_err(FigError::plot)?;
    ch.draw_series(polys.iter().map(|p| {
        let mut q = p.clone();
        q.push(p[0]);
        PathElement::new(q, RGBColor(90, 90, 90).stroke_width(1))
    }))
    .map_err(FigError::plot)?;
    Ok(())
}

fn draw_cells(ch: &mut Chart, res: &FrameResult, x: (f64, f64), y: (f64, f64)) -> Result<(), FigError> {
    let cells: Vec<(u32, Vec<(f64, f64)>)> = (0..res.cells.len()).map(|c| (res.cells.k[c], cell_polygon(res, c))).filter(|(_, p)| inside(p, x, y)).collect();
    ch.draw_series(cells.iter().map(|(k, p)| Polygon::new(p.clone(), k_colour(*k).mix(0.75).filled()))).map_err(FigError::plot)?;
    Ok(())
}

fn k_legend<'a, 'b: 'a>(ch: &mut Chart<'a, 'b>) -> Result<(), FigError> {
    for k in 3..=9u32 {
        let label = if k == 9 { "k ≥ 9".to_string() } else { format!("k = {k}") };
        ch.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(FigError::plot)?
            .label(label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], k_colour(k).filled()));
    }
    ch.configure_series_labels().label_font((FONT, style::LEGEND)).background_style(WHITE.mix(0.9)).border_style(RGBColor(150, 150, 150)).position(SeriesLabelPosition::UpperRight).draw().map_err(FigError::plot)
}

/// Draw a geometry figure.
pub fn render(n: u32, inp: &Inputs, out: &Path) -> Drawn {
    let runs = recorded_runs(inp.dir).map_err(DrawErr::Missing)?;
    let target = inp.stats.map(|s| 0.5 * (s.config.window.0 + s.config.window.1)).unwrap_or(0.12);
    match n {
        1 => fig1(&runs[0], out),
        2 => fig2(&runs, target, out),
        3 => fig3(&runs, target, out),
        10 => fig10(&runs[0], target, out),
        _ => unreachable!("geometry figures are 1, 2, 3, 10"),
    }
}

fn fig1(run: &RecordedRun, out: &Path) -> Drawn {
    // The set-up at the start of shear (strain closest to 0).
    let s = load_scene(&run.path, 0.0)?;
    let w = &s.frame.walls;
    let (x0, x1, y0, y1) = (w.left * MM, w.right * MM, w.bottom * MM, w.top * MM);
    let pad = 0.18 * (x1 - x0);
    let (xr, yr) = ((x0 - pad, x1 + pad), (y0 - 0.4 * pad, y1 + pad));
    let aspect = (yr.1 - yr.0) / (xr.1 - xr.0);
    let root = SVGBackend::new(out, (640, (570.0 * aspect) as u32 + 90)).into_drawing_area();
    root.fill(&WHITE).map_err(FigError::plot)?;
    let title = format!("N = {}, μ = {}, {} grains", s.run.sides, style::tick(s.run.friction), s.frame.grain_count());
    let mut ch = chart(&root, &title, xr, yr)?;
    draw_grains(&mut ch, &s.frame, (x0 - 1.0, x1 + 1.0), (y0 - 1.0, y1 + 1.0), RGBColor(200, 200, 200).mix(1.0))?;
    let wall = BLACK.stroke_width(4);
    ch.draw_series([(x0, x1, y0, y0), (x0, x1, y1, y1), (x0, x0, y0, y1), (x1, x1, y0, y1)].map(|(a, b, c, d)| PathElement::new(vec![(a, c), (b, d)], wall))).map_err(FigError::plot)?;
    let red = colour(1).stroke_width(3);
    let (xm, ym) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let arrow = |from: (f64, f64), to: (f64, f64)| PathElement::new(vec![from, to], red);
    let head = 0.03 * (x1 - x0);
    ch.draw_series([
        arrow((xm, y1 + 0.8 * pad), (xm, y1 + 0.1 * pad)),
        arrow((xm - head, y1 + 0.1 * pad + head), (xm, y1 + 0.1 * pad)),
        arrow((xm + head, y1 + 0.1 * pad + head), (xm, y1 + 0.1 * pad)),
        arrow((x0 - 0.9 * pad, ym), (x0 - 0.1 * pad, ym)),
        arrow((x0 - 0.1 * pad - head, ym + head), (x0 - 0.1 * pad, ym)),
        arrow((x0 - 0.1 * pad - head, ym - head), (x0 - 0.1 * pad, ym)),
        arrow((x1 + 0.9 * pad, ym), (x1 + 0.1 * pad, ym)),
        arrow((x1 + 0.1 * pad + head, ym + head), (x1 + 0.1 * pad, ym)),
        arrow((x1 + 0.1 * pad + head, ym - head), (x1 + 0.1 * pad, ym)),
    ])
    .map_err(FigError::plot)?;
    let lab = (FONT, style::AXIS).into_font().color(&colour(1));
    ch.draw_series([
        Text::new(format!("v_y = {} mm/s", style::tick(s.run.top_velocity.abs() * MM)), (xm + 2.0 * head, y1 + 0.6 * pad), lab.clone()),
        Text::new("P0".to_string(), (x0 - 0.7 * pad, ym + 4.0 * head), lab.clone()),
        Text::new("P0".to_string(), (x1 + 0.3 * pad, ym + 4.0 * head), lab.clone()),
        Text::new(format!("P0 = {} kN/m (side walls, servo)", style::tick(s.run.pressure / 1e3)), (x0, y0 - 0.15 * pad), lab),
    ])
    .map_err(FigError::plot)?;
    root.present().map_err(FigError::plot)?;
    Ok(3)
}

/// The run of exactly (N, μ) (μ to a relative 1e-6), if listed.
fn pick(runs: &[RecordedRun], sides: u32, mu: f64) -> Option<&RecordedRun> {
    runs.iter().find(|r| r.sides == sides && (r.friction - mu).abs() <= 1e-6 * mu.abs().max(1e-12))
}

fn note<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, text: &str) -> Result<(), FigError> {
    let (w, h) = area.dim_in_pixel();
    let st = TextStyle::from((FONT, style::LEGEND).into_font()).pos(plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Center,
        plotters::style::text_anchor::VPos::Center,
    ));
    area.draw(&Text::new(text.to_string(), (w as i32 / 2, h as i32 / 2), st)).map_err(FigError::plot)
}

fn fig2(runs: &[RecordedRun], target: f64, out: &Path) -> Drawn {
    // The first run (any) with a simple k = 8 cell, else the highest order found.
    let mut found = None;
    for r in runs.iter().take(8) {
        let s = load_scene(&r.path, target)?;
        let best = (0..s.result.cells.len()).filter(|&c| s.result.cells.flags[c] == 0).max_by_key(|&c| {
            let k = s.result.cells.k[c];
            (k == 8, k.min(8))
        });
        if let Some(c) = best {
            let done = s.result.cells.k[c] == 8;
            found = Some((s, c));
            if done {
                break;
            }
        }
    }
    let Some((s, c)) = found else { return Err(DrawErr::Missing("No simple cell was found in the recorded steady-state frames listed in summary.json.".into())) };
    let k = s.result.cells.k[c];
    let poly = cell_polygon(&s.result, c);
    let (cx, cy) = (poly.iter().map(|p| p.0).sum::<f64>() / poly.len() as f64, poly.iter().map(|p| p.1).sum::<f64>() / poly.len() as f64);
    let ext = poly.iter().map(|p| (p.0 - cx).abs().max((p.1 - cy).abs())).fold(0.0, f64::max) * 1.9;
    let (xr, yr) = ((cx - ext, cx + ext), (cy - ext, cy + ext));
    // Contacts of the frame, in mm, with their grains.
    let ct = &s.frame.contacts;
    let pts: Vec<(f64, f64, u32, u32)> = (0..ct.i.len()).map(|i| (ct.x[i] as f64 * MM, ct.y[i] as f64 * MM, ct.i[i], ct.j[i])).collect();
    let grains_of = |v: (f64, f64)| pts.iter().find(|p| (p.0 - v.0).abs() < 1e-6 && (p.1 - v.1).abs() < 1e-6).map(|p| [p.2, p.3]);
    let grain_point = |g: u32| {
        let mine: Vec<&(f64, f64, u32, u32)> = pts.iter().filter(|p| p.2 == g || p.3 == g).collect();
        (mine.iter().map(|p| p.0).sum::<f64>() / mine.len() as f64, mine.iter().map(|p| p.1).sum::<f64>() / mine.len() as f64)
    };
    let mut quadrons = Vec::new();
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        if let (Some(ga), Some(gb)) = (grains_of(a), grains_of(b)) {
            if let Some(&g) = ga.iter().find(|g| gb.contains(g)) {
                quadrons.push(vec![a, grain_point(g), b, (cx, cy)]);
            }
        }
    }
    let root = SVGBackend::new(out, (600, 620)).into_drawing_area();
    root.fill(&WHITE).map_err(FigError::plot)?;
    let title = format!("k = {k} cell, N = {}, μ = {}, ε = {:.3}", s.run.sides, style::tick(s.run.friction), s.strain);
    let mut ch = chart(&root, &title, xr, yr)?;
    draw_grains(&mut ch, &s.frame, (xr.0 - ext, xr.1 + ext), (yr.0 - ext, yr.1 + ext), RGBColor(225, 225, 225).mix(1.0))?;
    ch.draw_series(quadrons.iter().map(|q| Polygon::new(q.clone(), colour(1).mix(0.45).filled())))
        .map_err(FigError::plot)?
        .label("quadrons A_pc")
        .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], colour(1).mix(0.45).filled()));
    ch.draw_series(quadrons.iter().map(|q| PathElement::new(vec![q[0], q[1], q[2], q[3], q[0]], colour(1).stroke_width(1)))).map_err(FigError::plot)?;
    let mut closed = poly.clone();
    closed.push(poly[0]);
    ch.draw_series([PathElement::new(closed, colour(0).stroke_width(3))])
        .map_err(FigError::plot)?
        .label("cell polygon")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour(0).stroke_width(3)));
    ch.draw_series(pts.iter().filter(|p| p.0 > xr.0 && p.0 < xr.1 && p.1 > yr.0 && p.1 < yr.1).map(|p| Circle::new((p.0, p.1), 4, BLACK.filled())))
        .map_err(FigError::plot)?
        .label("contacts")
        .legend(|(x, y)| Circle::new((x + 7, y), 4, BLACK.filled()));
    ch.configure_series_labels().label_font((FONT, style::LEGEND)).background_style(WHITE.mix(0.9)).border_style(RGBColor(150, 150, 150)).position(SeriesLabelPosition::UpperRight).draw().map_err(FigError::plot)?;
    root.present().map_err(FigError::plot)?;
    Ok(4)
}

fn fig3(runs: &[RecordedRun], target: f64, out: &Path) -> Drawn {
    let mut sides: Vec<u32> = runs.iter().map(|r| r.sides).collect();
    sides.sort_unstable();
    sides.dedup();
    // The paper's rows are N = 5 and 64; without them, the most and least angular N listed.
    let lo = if sides.contains(&5) { 5 } else { sides[0] };
    let hi = if sides.contains(&64) { 64 } else { *sides.last().unwrap() };
    let rows: Vec<u32> = if lo == hi { vec![lo] } else { vec![lo, hi] };
    let mus = [0.01, 0.5, 10.0];
    let wanted: Vec<String> = rows.iter().flat_map(|n| mus.iter().map(move |m| format!("N = {n}, μ = {m}"))).collect();
    if !rows.iter().any(|&n| mus.iter().any(|&m| pick(runs, n, m).is_some())) {
        return Err(DrawErr::Missing(format!("It needs recorded runs with {} (listed in summary.json); none is there.", wanted.join("; "))));
    }
    let root = SVGBackend::new(out, (360 * 4, 380 * rows.len() as u32 + 30)).into_drawing_area();
    root.fill(&WHITE).map_err(FigError::plot)?;
    let root = root.titled("Steady-state cells coloured by order k; right: force chains (width ∝ F_N), rattlers shaded", (FONT, style::LEGEND + 1)).map_err(FigError::plot)?;
    let (left, right) = root.split_horizontally(360 * 3);
    let areas = left.split_evenly((rows.len(), 3));
    let mut layers = 0;
    let mut legend_done = false;
    for (ri, &n) in rows.iter().enumerate() {
        for (ci, &mu) in mus.iter().enumerate() {
            let a = &areas[ri * 3 + ci];
            let Some(r) = pick(runs, n, mu) else {
                note(a, &format!("no recorded run N = {n}, μ = {mu}"))?;
                continue;
            };
            let s = load_scene(&r.path, target)?;
            let (x, y) = window(&s.frame, 0.22);
            let mut ch = chart(a, &format!("N = {n}, {}, ε = {:.3}", mu_label(mu), s.strain), x, y)?;
            draw_cells(&mut ch, &s.result, x, y)?;
            draw_grains(&mut ch, &s.frame, x, y, RGBColor(255, 255, 255).mix(0.0))?;
            if !legend_done {
                k_legend(&mut ch)?;
                legend_done = true;
            }
            layers += 2;
        }
    }
    // Force chains for the most angular N at μ = 10.
    // Equal scales: the plotting area (area less the y-label column, the x-label row and the
    // caption) is made square.
    let (w, h) = right.dim_in_pixel();
    let pad = (h as i32 - (w as i32 + 14)).max(0) / 2;
    let area = right.margin(pad, pad, 0, 0);
    match pick(runs, rows[0], 10.0) {
        None => note(&area, &format!("no recorded run N = {}, μ = 10", rows[0]))?,
        Some(r) => {
            let s = load_scene(&r.path, target)?;
            force_chains(&area, &s)?;
            layers += 2;
        }
    }
    root.present().map_err(FigError::plot)?;
    Ok(layers)
}

fn force_chains(area: &DrawingArea<SVGBackend<'_>, Shift>, s: &Scene) -> Result<(), FigError> {
    let (x, y) = window(&s.frame, 0.22);
    let mut ch = chart(area, &format!("N = {}, {}: force chains", s.run.sides, mu_label(s.run.friction)), x, y)?;
    let mut rat = vec![false; s.frame.grain_count()];
    for (k, &id) in s.result.grains.id.iter().enumerate() {
        if let Some(slot) = rat.get_mut(id as usize) {
            *slot = s.result.grains.rattler[k];
        }
    }
    let polys: Vec<(bool, Vec<(f64, f64)>)> = (0..s.frame.grain_count()).map(|g| (rat[g], grain_outline(&s.frame, g))).filter(|(_, p)| inside(p, x, y)).collect();
    ch.draw_series(polys.iter().map(|(r, p)| Polygon::new(p.clone(), if *r { colour(1).mix(0.8).filled() } else { RGBColor(235, 235, 235).filled() })))
        .map_err(FigError::plot)?
        .label("rattler")
        .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], colour(1).mix(0.8).filled()));
    let p = &s.frame.particles;
    let c = &s.frame.contacts;
    let fmax = c.normal_force.iter().cloned().fold(0.0f32, f32::max).max(f32::MIN_POSITIVE) as f64;
    let lines: Vec<((f64, f64), (f64, f64), u32)> = (0..c.i.len())
        .filter(|&i| (c.j[i] as usize) < p.x.len() && (c.i[i] as usize) < p.x.len())
        .map(|i| {
            let (a, b) = (c.i[i] as usize, c.j[i] as usize);
            ((p.x[a] as f64 * MM, p.y[a] as f64 * MM), (p.x[b] as f64 * MM, p.y[b] as f64 * MM), (1.0 + 7.0 * c.normal_force[i] as f64 / fmax).round() as u32)
        })
        .filter(|(a, b, _)| inside(&[*a, *b], x, y))
        .collect();
    ch.draw_series(lines.iter().map(|(a, b, w)| PathElement::new(vec![*a, *b], BLACK.stroke_width(*w))))
        .map_err(FigError::plot)?
        .label("contact force")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(3)));
    ch.configure_series_labels().label_font((FONT, style::LEGEND)).background_style(WHITE.mix(0.9)).border_style(RGBColor(150, 150, 150)).position(SeriesLabelPosition::UpperRight).draw().map_err(FigError::plot)
}

fn fig10(run: &RecordedRun, target: f64, out: &Path) -> Drawn {
    let s = load_scene(&run.path, target)?;
    let (x, y) = window(&s.frame, 0.18);
    let root = SVGBackend::new(out, (600, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(FigError::plot)?;
    let title = format!("Fitted ellipses, N = {}, μ = {}, ε = {:.3}", s.run.sides, style::tick(s.run.friction), s.strain);
    let mut ch = chart(&root, &title, x, y)?;
    draw_cells(&mut ch, &s.result, x, y)?;
    draw_grains(&mut ch, &s.frame, x, y, RGBColor(255, 255, 255).mix(0.0))?;
    let cc = &s.result.cells;
    let ellipses: Vec<Vec<(f64, f64)>> = (0..cc.len())
        .filter(|&c| cc.k[c] >= 4 && cc.ell_a[c].is_finite() && cc.ell_b[c].is_finite() && cc.theta_c[c].is_finite())
        .map(|c| {
            let (a, b, t) = (cc.ell_a[c] * MM, cc.ell_b[c] * MM, cc.theta_c[c].to_radians());
            let (x0, y0) = (cc.cx[c] * MM, cc.cy[c] * MM);
            (0..=48).map(|i| {
                let u = 2.0 * std::f64::consts::PI * i as f64 / 48.0;
                (x0 + a * u.cos() * t.cos() - b * u.sin() * t.sin(), y0 + a * u.cos() * t.sin() + b * u.sin() * t.cos())
            }).collect()
        })
        .filter(|p: &Vec<(f64, f64)>| inside(p, x, y))
        .collect();
    ch.draw_series(ellipses.iter().map(|p| PathElement::new(p.clone(), BLACK.stroke_width(2))))
        .map_err(FigError::plot)?
        .label("fitted ellipse")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(2)));
    k_legend(&mut ch)?;
    root.present().map_err(FigError::plot)?;
    Ok(3)
}
