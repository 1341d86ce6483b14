//! Foxglove scene of the cells (`cells analyze --scene cells.mcap`): per analysed frame one
//! `SceneUpdate` on `/scene` at the frame's simulation time (the time base of `run.mcap`, so the
//! two files play side by side in Foxglove), with two entities replaced on every update:
//!
//! * `cells` — interior cells filled by order k (one triangle list per k, fan from the centroid;
//!   k = 3 … 11 and 12+, a fixed colour scale, semi-transparent), non-simple cells in grey;
//! * `ellipses` — the fitted ellipse of every cell with k ≥ 4 (a 48-segment line list).
//!
//! The file starts with a copy of the run's `/run` message, so `cells info` and the reader accept
//! it. With several input runs, the scene of run `R` goes to `<stem>-R.mcap`.

use std::path::{Path, PathBuf};

use quadron::scene::{color, entity, fox, line_list, point, SceneUpdate};

use crate::cells::NON_SIMPLE;
use crate::frame_analysis::{FrameResult, K_BINS, K_MAX};

/// Colour of cell-order bin b (k = b + 3), a qualitative palette, alpha 0.55.
pub fn k_color(b: usize) -> fox::Color {
    const P: [(f64, f64, f64); K_BINS] = [
        (0.12, 0.47, 0.71),
        (0.17, 0.63, 0.17),
        (1.00, 0.50, 0.05),
        (0.84, 0.15, 0.16),
        (0.58, 0.40, 0.74),
        (0.55, 0.34, 0.29),
        (0.89, 0.47, 0.76),
        (0.74, 0.74, 0.13),
        (0.09, 0.75, 0.81),
        (0.20, 0.20, 0.20),
    ];
    let (r, g, bl) = P[b.min(K_BINS - 1)];
    color(r, g, bl, 0.55)
}

/// The scene of one analysed frame.
pub fn cell_scene(r: &FrameResult) -> SceneUpdate {
    let t = r.row.time;
    let c = &r.cells;
    let mut fills: Vec<Vec<fox::Point3>> = vec![Vec::new(); K_BINS + 1];
    let mut rims: Vec<fox::Point3> = Vec::new();
    for i in 0..c.len() {
        let bin = if c.flags[i] & NON_SIMPLE != 0 { K_BINS } else { (c.k[i] as usize).clamp(3, K_MAX) - 3 };
        let (a, b) = (c.voff[i] as usize, c.voff[i + 1] as usize);
        let centre = point(c.cx[i], c.cy[i]);
        let pts = &mut fills[bin];
        for v in a..b {
            let w = if v + 1 == b { a } else { v + 1 };
            pts.push(centre.clone());
            pts.push(point(c.vx[v] as f64, c.vy[v] as f64));
            pts.push(point(c.vx[w] as f64, c.vy[w] as f64));
        }
        if c.alpha[i].is_finite() {
            let th = c.theta_c[i].to_radians();
            let (ct, st) = (th.cos(), th.sin());
            let seg = 48;
            let at = |s: usize| {
                let phi = std::f64::consts::TAU * s as f64 / seg as f64;
                let (x, y) = (c.ell_a[i] * phi.cos(), c.ell_b[i] * phi.sin());
                point(c.cx[i] + x * ct - y * st, c.cy[i] + x * st + y * ct)
            };
            for s in 0..seg {
                rims.push(at(s));
                rims.push(at(s + 1));
            }
        }
    }
    let mut cells = entity("cells", t);
    for (b, pts) in fills.into_iter().enumerate() {
        if pts.is_empty() {
            continue;
        }
        let col = if b == K_BINS { color(0.6, 0.6, 0.6, 0.55) } else { k_color(b) };
        cells.triangles.push(fox::TriangleListPrimitive { pose: None, points: pts, color: Some(col), colors: vec![], indices: vec![] });
    }
    let mut ellipses = entity("ellipses", t);
    if !rims.is_empty() {
        ellipses.lines.push(line_list(rims, color(0.0, 0.0, 0.0, 0.9), 0.08e-3));
    }
    SceneUpdate { deletions: vec![], entities: vec![cells, ellipses] }
}

/// Scene path for run `run` when `n_runs` runs share one `--scene` argument.
pub fn scene_path(base: &Path, run: &str, n_runs: usize) -> PathBuf {
    if n_runs <= 1 {
        return base.to_path_buf();
    }
    let stem = base.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "cells".into());
    base.with_file_name(format!("{stem}-{run}.mcap"))
}
