//! The paper's 15 figures (numbered in its source order, issue 5) as SVG, with plotters' SVG
//! backend and the shared [`style`].
//!
//! Data figures (4–9, 11–15) are drawn from [`crate::statistics::Stats`]; the geometry figures
//! (1–3, 10) re-read one steady-state frame of a recorded run listed in `DIR/summary.json`
//! and run the per-frame analysis ([`crate::frame_analysis::analyze_frame`]) on it. A figure
//! whose data are missing is written as an SVG that says which runs it needs
//! ([`style::missing`]) and [`Outcome::Missing`] is returned.

pub mod cell_order;
pub mod facets;
pub mod geometry;
pub mod h_hat;
pub mod means;
pub mod orientation;
pub mod panel;
pub mod style;

use std::path::{Path, PathBuf};

use crate::statistics::{Campaign, Stats};

/// Errors while drawing.
#[derive(Debug, thiserror::Error)]
pub enum FigError {
    #[error("drawing failed: {0}")]
    Plot(String),
    #[error("I/O error on {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("unknown figure {0} (figures are 1–15; `cells plot --list`)")]
    Unknown(u32),
    #[error(transparent)]
    Analysis(#[from] crate::Error),
    #[error(transparent)]
    Record(#[from] quadron::Error),
}

impl FigError {
    /// From any plotters error.
    pub fn plot(e: impl std::fmt::Display) -> FigError {
        FigError::Plot(e.to_string())
    }
}

/// A figure of the registry.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct FigureInfo {
    pub number: u32,
    /// File stem used by `--all` (`fig04_pk.svg`).
    pub name: &'static str,
    pub title: &'static str,
    /// What it is drawn from.
    pub source: &'static str,
}

/// The figures, in the paper's source order.
pub const FIGURES: [FigureInfo; 15] = [
    FigureInfo { number: 1, name: "setup", title: "Biaxial set-up over a recorded frame (box, walls, v_y, P0)", source: "recorded run (.mcap from summary.json)" },
    FigureInfo { number: 2, name: "k8_cell", title: "A k = 8 cell: grains, contacts, cell polygon, quadrons A_pc", source: "recorded run" },
    FigureInfo { number: 3, name: "cells_by_k", title: "Steady-state cells coloured by k; force chains and rattlers", source: "recorded runs N = 5, 64 at μ = 0.01, 0.5, 10" },
    FigureInfo { number: 4, name: "pk", title: "Steady-state P(k | N)", source: "frames.parquet" },
    FigureInfo { number: 5, name: "h_hat_collapse", title: "Collapsed P(ĥ), ĥ = h/h̄_k(μ), with Weibull fits", source: "cells.parquet" },
    FigureInfo { number: 6, name: "fit_params", title: "Weibull (m, λ) and k-Gamma (k, θ) parameters against N", source: "cells.parquet" },
    FigureInfo { number: 7, name: "dpk_de", title: "dP(k | N)/dε against strain", source: "frames.parquet" },
    FigureInfo { number: 8, name: "ratio_vs_strain", title: "Mean σ1/σ2 per k against strain", source: "cells.parquet" },
    FigureInfo { number: 9, name: "ratio_vs_mu", title: "Steady-state σ1/σ2 per k against μ", source: "cells.parquet" },
    FigureInfo { number: 10, name: "ellipses", title: "Cells with their fitted ellipses", source: "recorded run" },
    FigureInfo { number: 11, name: "alpha_vs_strain", title: "Mean aspect ratio α per k (k ≥ 4) against strain", source: "cells.parquet" },
    FigureInfo { number: 12, name: "alpha_vs_mu", title: "Steady-state α per k against μ", source: "cells.parquet" },
    FigureInfo { number: 13, name: "theta_c", title: "Steady-state distribution of the cell orientation θc", source: "cells.parquet" },
    FigureInfo { number: 14, name: "dtheta_pdf", title: "PDF of Δθ = θc − θs per k", source: "cells.parquet" },
    FigureInfo { number: 15, name: "dtheta_tau_heatmap", title: "Heatmap of cells in the (Δθ, τ/p) plane", source: "cells.parquet" },
];

/// Registry entry of figure `n`.
pub fn info(n: u32) -> Result<&'static FigureInfo, FigError> {
    FIGURES.iter().find(|f| f.number == n).ok_or(FigError::Unknown(n))
}

/// What was written.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub enum Outcome {
    /// Drawn with this many data series (curves, bar groups, heatmap = 1, geometry layers).
    Drawn { series: usize },
    /// Placeholder written: the data it needs are missing.
    Missing { reason: String },
}

/// Everything a figure may draw from.
pub struct Inputs<'a> {
    /// The analysis directory.
    pub dir: &'a Path,
    pub campaign: Option<&'a Campaign>,
    pub stats: Option<&'a Stats>,
}

/// Draw figure `n` into `out`.
pub fn render(n: u32, inp: &Inputs, out: &Path) -> Result<Outcome, FigError> {
    let fi = info(n)?;
    let r: Drawn = match n {
        1 | 2 | 3 | 10 => geometry::render(n, inp, out),
        _ => match inp.stats {
            None => Err(DrawErr::Missing(format!(
                "It is drawn from {src}, which was not found in {dir}: run `cells analyze RUNS… --out {dir}` on the campaign runs.",
                src = fi.source,
                dir = inp.dir.display()
            ))),
            Some(s) => match n {
                4 => cell_order::fig4(s, out),
                7 => cell_order::fig7(s, out),
                5 => h_hat::fig5(s, out),
                6 => h_hat::fig6(s, out),
                8 => means::fig8(s, out),
                9 => means::fig9(s, out),
                11 => means::fig11(s, out),
                12 => means::fig12(s, out),
                13 => orientation::fig13(s, out),
                14 => orientation::fig14(s, out),
                15 => orientation::fig15(s, out),
                _ => unreachable!("figure numbers are checked by info()"),
            },
        },
    };
    match r {
        Ok(series) => Ok(Outcome::Drawn { series }),
        Err(DrawErr::Missing(reason)) => {
            style::missing(out, n, fi.title, &reason)?;
            Ok(Outcome::Missing { reason })
        }
        Err(DrawErr::Fig(e)) => Err(e),
    }
}

/// A figure either lacks data (a message saying which runs it needs) or failed to draw.
pub enum DrawErr {
    Missing(String),
    Fig(FigError),
}

impl From<FigError> for DrawErr {
    fn from(e: FigError) -> Self {
        DrawErr::Fig(e)
    }
}

/// Result of one figure function: the number of series drawn.
pub type Drawn = Result<usize, DrawErr>;

/// Label of a friction value.
pub fn mu_label(mu: f64) -> String {
    format!("μ = {}", style::tick(mu))
}

/// File name of figure `n` under `--all`: `figNN_name.svg`.
pub fn file_name(f: &FigureInfo) -> String {
    format!("fig{:02}_{}.svg", f.number, f.name)
}

/// Draw every figure into `dir` (in parallel); results in figure order.
pub fn render_all(inp: &Inputs, dir: &Path) -> Vec<(FigureInfo, PathBuf, Result<Outcome, FigError>)> {
    use rayon::prelude::*;
    FIGURES
        .par_iter()
        .map(|f| {
            let p = dir.join(file_name(f));
            let r = render(f.number, inp, &p);
            (*f, p, r)
        })
        .collect()
}
