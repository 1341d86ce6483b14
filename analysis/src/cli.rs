//! Command line of `cells` (clap derive).

use std::path::PathBuf;
use std::str::FromStr;

use clap::{Args, Parser, Subcommand};

use crate::quadrons::{CellCentroid, GrainPoint};
use crate::stress::CellWeight;

/// `cells`: cells, quadrons, cell stresses, ellipses and orientations of quadron recordings.
#[derive(Debug, Parser)]
#[command(name = "cells", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Analyse recorded runs into cells.parquet, frames.parquet, grains.parquet, summary.json.
    Analyze(AnalyzeArgs),
    /// Summarise one recording: config, channels, message counts, time range, schema versions.
    Info(InfoArgs),
    /// Throughput benchmark on a synthetic disordered packing (contacts/s, split by stage).
    Bench(BenchArgs),
    /// Campaign statistics: P(k), ĥ fits, means and orientation tables (also as Parquet).
    Stats(StatsArgs),
    /// The paper's figures as SVG (`--fig N`, `--all`, `--list`).
    Plot(PlotArgs),
}

/// `cells info FILE [--json]`.
#[derive(Debug, Args)]
pub struct InfoArgs {
    /// The recording (.mcap).
    pub file: PathBuf,
    /// Print JSON on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// A strain window `A:B` (ε from A to B inclusive).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window(pub f64, pub f64);

impl FromStr for Window {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (a, b) = s.split_once(':').ok_or_else(|| format!("expected A:B (e.g. 0.08:0.16), got {s:?}"))?;
        let a: f64 = a.trim().parse().map_err(|e| format!("bad window start {a:?}: {e}"))?;
        let b: f64 = b.trim().parse().map_err(|e| format!("bad window end {b:?}: {e}"))?;
        if !(a <= b) {
            return Err(format!("window start {a} must not exceed its end {b}"));
        }
        Ok(Window(a, b))
    }
}

/// Options shared by `analyze` and `bench`.
#[derive(Clone, Debug, Args)]
pub struct AnalysisOpts {
    /// Rattler threshold: grains with fewer contacts (grain or wall) are dropped, repeatedly.
    #[arg(long, default_value_t = 2)]
    pub min_contacts: u32,
    /// Weights of the cell stress: quadron = A_pc (paper Eq. 3), grain = A_p (2022 disc code).
    #[arg(long, value_enum, default_value_t = CellWeight::Quadron)]
    pub weight: CellWeight,
    /// Grain point of the quadrons.
    #[arg(long, value_enum, default_value_t = GrainPoint::ContactMean)]
    pub grain_point: GrainPoint,
    /// Cell centroid of the quadrons and ellipses.
    #[arg(long, value_enum, default_value_t = CellCentroid::VertexMean)]
    pub centroid: CellCentroid,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// `cells analyze run.mcap [more.mcap …] --out DIR`.
#[derive(Debug, Args)]
pub struct AnalyzeArgs {
    /// Recordings to analyse (in parallel).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Output directory (created if missing). Existing tables are replaced when the analysis
    /// completes, and left as they were if it fails.
    #[arg(long)]
    pub out: PathBuf,
    /// Analyse every K-th recorded frame.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub every: u64,
    /// Steady-state strain window for summary.json, `A:B`.
    #[arg(long, default_value = "0.08:0.16")]
    pub window: Window,
    /// Print summary.json on stdout as well.
    #[arg(long)]
    pub json: bool,
    /// Do not write grains.parquet.
    #[arg(long)]
    pub no_grains: bool,
    /// Also write a Foxglove scene (cells filled by k, fitted ellipses) to this MCAP file.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    #[command(flatten)]
    pub analysis: AnalysisOpts,
}

/// `cells bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Grains of the synthetic packing.
    #[arg(long, default_value_t = 2500)]
    pub grains: usize,
    /// Frames written and analysed.
    #[arg(long, default_value_t = 400)]
    pub frames: usize,
    /// Use grains from a file of `x y R theta` lines (e.g. shared/bench/settled_N64.txt) instead
    /// of the built-in jittered lattice; contacts where discs of radius R overlap.
    #[arg(long)]
    pub packing: Option<PathBuf>,
    /// Directory for the MCAP and tables (default: a fresh directory under the system temp dir).
    #[arg(long)]
    pub dir: Option<PathBuf>,
    /// Chunk compression of the benchmark recording: `zstd` (what `sim record` writes), `lz4` or
    /// `none`; shows what the decode stage costs with each.
    #[arg(long, default_value = "zstd", value_parser = parse_compression)]
    pub compression: quadron::record::Compression,
    /// Times the analysis of the same recording is timed; the report gives the medians over
    /// them and the fastest and slowest run (this host's speed varies by up to 2× within
    /// minutes: one run says little). Each is followed by a round with the stage timers on,
    /// for the split by stage (their clock reads are kept out of the timed rounds).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=100))]
    pub rounds: u32,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub analysis: AnalysisOpts,
}

/// Parse a chunk compression name (`zstd`, `lz4`, `none`).
fn parse_compression(s: &str) -> Result<quadron::record::Compression, String> {
    quadron::record::Compression::parse(s).ok_or_else(|| format!("unknown compression `{s}` (expected zstd, lz4 or none)"))
}

/// Options of the campaign statistics (shared by `stats` and `plot`).
#[derive(Clone, Debug, Args)]
pub struct StatsOpts {
    /// Steady-state strain window `A:B`.
    #[arg(long, default_value = "0.08:0.16")]
    pub window: Window,
    /// Largest cell order in the per-k statistics and ĥ fits (the paper stops at 8).
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(4..=11))]
    pub k_max: u32,
    /// Strain bin Δε of the curves against strain and of dP/dε (the only smoothing).
    #[arg(long, default_value_t = 0.005)]
    pub strain_bin: f64,
    /// Skip the least-squares fits to the binned PDF.
    #[arg(long)]
    pub no_binned: bool,
}

impl StatsOpts {
    /// The library configuration.
    pub fn config(&self) -> crate::statistics::StatsConfig {
        crate::statistics::StatsConfig {
            window: (self.window.0, self.window.1),
            k_max: self.k_max,
            strain_bin: self.strain_bin,
            binned: !self.no_binned,
            ..Default::default()
        }
    }
}

/// `cells stats DIR [--json]`.
#[derive(Debug, Args)]
pub struct StatsArgs {
    /// The `cells analyze` output directory (cells.parquet, frames.parquet).
    pub dir: PathBuf,
    /// Print JSON on stdout instead of text.
    #[arg(long)]
    pub json: bool,
    /// Directory for the Parquet tables (default DIR/stats).
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub opts: StatsOpts,
}

/// `cells plot --fig N --input DIR --out figN.svg` | `--all --input DIR --out figs/` | `--list`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// Figure number (1–15, paper source order).
    #[arg(long, conflicts_with_all = ["all", "list"])]
    pub fig: Option<u32>,
    /// All figures into the `--out` directory.
    #[arg(long, conflicts_with = "list")]
    pub all: bool,
    /// List the figures.
    #[arg(long)]
    pub list: bool,
    /// The `cells analyze` output directory.
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Output SVG file (`--fig`) or directory (`--all`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub opts: StatsOpts,
}

impl AnalysisOpts {
    /// The library options.
    pub fn options(&self) -> crate::frame_analysis::Options {
        crate::frame_analysis::Options {
            rattlers: crate::rattlers::RattlerOptions { min_contacts: self.min_contacts },
            grain_point: self.grain_point,
            centroid: self.centroid,
            weight: self.weight,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn cli_is_consistent_and_parses() {
        Cli::command().debug_assert();
        let c = Cli::try_parse_from(["cells", "analyze", "a.mcap", "b.mcap", "--out", "o", "--every", "3", "--window", "0.1:0.2"]).unwrap();
        match c.command {
            Command::Analyze(a) => {
                assert_eq!(a.files.len(), 2);
                assert_eq!(a.every, 3);
                assert_eq!(a.window, Window(0.1, 0.2));
                assert_eq!(a.analysis.min_contacts, 2);
            }
            _ => panic!(),
        }
        assert!(Cli::try_parse_from(["cells", "analyze", "a.mcap", "--out", "o", "--window", "0.2:0.1"]).is_err());
        assert!(Cli::try_parse_from(["cells", "analyze", "a.mcap", "--out", "o", "--every", "0"]).is_err());
        assert!(Cli::try_parse_from(["cells", "info", "a.mcap", "--json"]).is_ok());
    }
}
