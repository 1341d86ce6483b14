//! Campaign statistics (issue 5, paper Section III) from the tables `cells analyze` writes.
//!
//! [`Campaign::load`] reads `DIR/cells.parquet` and `DIR/frames.parquet` ([`columns`] is the
//! only place that knows the column names); [`Stats::compute`] builds every table; `cells stats`
//! prints them and writes them as Parquet ([`tables`]). One concept per module:
//!
//! - [`weibull`], [`gamma`] — the Weibull (Eq. 4) and k-Gamma (Eq. 5) forms, MLE, observed
//!   information; [`fit`] — fits with standard errors; [`binned`] — histogram PDFs and the
//!   least-squares fit to a binned PDF; [`goodness`] — ℓ, AIC, KS distance.
//! - [`cell_order`] — P(k | N, μ), P(k | N), dP(k | N, μ)/dε.
//! - [`means`] — σ1/σ2, α, θc against strain and in the steady state; PDFs of Δθ and θc;
//!   the (Δθ, τ/p) heatmap.
//! - [`scaled_h`] — ĥ = h/h̄_k(μ) and ĥ = h/h̄_k and their fits.
//! - [`synthetic`] — a synthetic analysed campaign with known structure (tests, benchmark).

pub mod binned;
pub mod cell_order;
pub mod columns;
pub mod fit;
pub mod gamma;
pub mod goodness;
pub mod groups;
pub mod means;
pub mod scaled_h;
pub mod synthetic;
pub mod tables;
pub mod weibull;

use std::path::{Path, PathBuf};

use columns::{CellTable, FrameTable, Runs};
use groups::Groups;

/// Errors of the statistics.
#[derive(Debug, thiserror::Error)]
pub enum StatsError {
    #[error("{n} usable samples, need at least {need}")]
    TooFewSamples { n: usize, need: usize },
    #[error("value {value} is not finite and positive")]
    NonPositive { value: f64 },
    #[error("all samples are equal")]
    Degenerate,
    #[error("{what} did not converge")]
    NoConvergence { what: &'static str },
    #[error("{path}: {message}")]
    Table { path: PathBuf, message: String },
    #[error("I/O error on {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path} not found: run `cells analyze RUNS… --out {dir}` first", dir = .path.parent().map(|p| p.display().to_string()).unwrap_or_default())]
    Missing { path: PathBuf },
}

/// Options of the statistics.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct StatsConfig {
    /// Steady-state strain window [ε0, ε1] (paper: 0.08–0.16).
    pub window: (f64, f64),
    /// Largest cell order in the per-k statistics and the ĥ fits (paper: 8).
    pub k_max: u32,
    /// Strain bin Δε of the curves against strain and of dP/dε.
    pub strain_bin: f64,
    /// ĥ histogram: bins on [0, h_max).
    pub h_bins: usize,
    pub h_max: f64,
    /// Angle histogram bins on [−90°, 90°].
    pub angle_bins: usize,
    /// Heatmap bins (Δθ × τ/p).
    pub heat_bins: (usize, usize),
    /// Also fit the binned PDFs by least squares.
    pub binned: bool,
}

impl Default for StatsConfig {
    fn default() -> Self {
        StatsConfig { window: (0.08, 0.16), k_max: 8, strain_bin: 0.005, h_bins: 40, h_max: 4.0, angle_bins: 36, heat_bins: (36, 30), binned: true }
    }
}

/// The analysed tables of a campaign.
#[derive(Clone, Debug, Default)]
pub struct Campaign {
    pub dir: PathBuf,
    pub runs: Runs,
    pub cells: CellTable,
    pub frames: FrameTable,
    pub groups: Groups,
}

impl Campaign {
    /// Read `dir/frames.parquet` and `dir/cells.parquet`.
    pub fn load(dir: &Path) -> Result<Campaign, StatsError> {
        let (fp, cp) = (dir.join("frames.parquet"), dir.join("cells.parquet"));
        for p in [&fp, &cp] {
            if !p.exists() {
                return Err(StatsError::Missing { path: p.clone() });
            }
        }
        let mut runs = Runs::default();
        let frames = columns::read_frames(&fp, &mut runs)?;
        let cells = columns::read_cells(&cp, &mut runs)?;
        let groups = Groups::new(&runs);
        Ok(Campaign { dir: dir.to_path_buf(), runs, cells, frames, groups })
    }
}

/// Every statistics table of a campaign.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Stats {
    pub config: StatsConfig,
    pub runs: usize,
    pub cells: usize,
    pub frames: usize,
    pub pk: Vec<cell_order::PkRow>,
    pub pk_by_sides: Vec<cell_order::PkNRow>,
    pub dp_de: Vec<cell_order::DpRow>,
    pub vs_strain: Vec<means::StrainRow>,
    pub steady: Vec<means::SteadyRow>,
    pub angle_pdfs: Vec<means::AnglePdf>,
    pub heatmap: Option<means::Heatmap>,
    pub h_hat: Vec<scaled_h::HatSample>,
}

impl Stats {
    /// Compute all tables.
    pub fn compute(c: &Campaign, cfg: &StatsConfig) -> Stats {
        let (g, w) = (&c.groups, cfg.window);
        let pk = cell_order::steady_pk(&c.frames, &c.runs, g, w);
        let pk_by_sides = cell_order::pk_by_sides(&pk);
        let ((dp_de, vs_strain), ((steady, angle_pdfs), (heatmap, h_hat))) = rayon::join(
            || rayon::join(|| cell_order::dp_de(&c.frames, g, cfg.strain_bin), || means::vs_strain(&c.cells, g, cfg.k_max, cfg.strain_bin)),
            || {
                rayon::join(
                    || rayon::join(|| means::steady(&c.cells, &c.runs, g, cfg.k_max, w), || means::angle_pdfs(&c.cells, g, cfg.k_max, w, cfg.angle_bins)),
                    || {
                        rayon::join(
                            || means::heatmap(&c.cells, cfg.k_max, w, cfg.heat_bins.0, cfg.heat_bins.1),
                            || {
                                let mut s = scaled_h::samples(&c.cells, &c.runs, g, cfg.k_max, w, cfg.h_max, cfg.h_bins);
                                scaled_h::fit_all(&mut s, cfg.binned);
                                s
                            },
                        )
                    },
                )
            },
        );
        Stats {
            config: *cfg,
            runs: c.runs.len(),
            cells: c.cells.len(),
            frames: c.frames.len(),
            pk,
            pk_by_sides,
            dp_de,
            vs_strain,
            steady,
            angle_pdfs,
            heatmap,
            h_hat,
        }
    }
}
