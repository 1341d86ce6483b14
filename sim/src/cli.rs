//! Command-line interface of `sim` (clap derive).

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

use crate::config::{Overrides, Preset};

/// sim: soft-contact polygon DEM running the paper's biaxial protocol, recording to MCAP.
#[derive(Debug, Parser)]
#[command(name = "sim", version, about, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the protocol (deposit → compress → relax → shear to ε_max) and record it.
    Record(RecordArgs),
    /// Time the reference workload on a benchmark scene (particle-steps per second).
    Bench(BenchArgs),
    /// Run the grid N × μ × replicates (locally, as a Slurm array, or one point with --task).
    Campaign(CampaignArgs),
}

/// `sim record`: the config is the preset, then `--config` merged over it, then the flags.
#[derive(Debug, Args)]
pub struct RecordArgs {
    /// Output MCAP file.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// TOML config merged over the preset (every key optional; unknown keys are errors).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Starting point of the config.
    #[arg(long, value_enum, default_value_t = Preset::Paper)]
    pub preset: Preset,
    /// Polygon sides N (→ grains.sides).
    #[arg(long, value_name = "N")]
    pub sides: Option<u32>,
    /// Inter-particle friction μ during shear (→ material.friction).
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub mu: Option<f64>,
    /// RNG seed (→ seed).
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Number of grains (→ grains.count).
    #[arg(long, value_name = "P")]
    pub particles: Option<u32>,
    /// Step threads of the engine (results are identical for any count). They spin briefly
    /// between the loops of a step: give them cores of their own (more threads than free
    /// cores still work, but slower).
    #[arg(long, value_name = "T", default_value_t = 1)]
    pub threads: usize,
    /// Overwrite an existing output file.
    #[arg(long)]
    pub force: bool,
    /// Validate and print the effective config (TOML) on stdout; run nothing.
    #[arg(long)]
    pub dry_run: bool,
}

impl RecordArgs {
    /// The config overrides given on the command line.
    pub fn overrides(&self) -> Overrides {
        Overrides { sides: self.sides, friction: self.mu, seed: self.seed, particles: self.particles }
    }
}

/// `sim bench`: the reference workload of `shared/bench/README.md`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Scene file (`x y R theta` per line).
    #[arg(long, value_name = "FILE")]
    pub scene: PathBuf,
    /// Polygon sides N.
    #[arg(long, value_name = "N")]
    pub sides: u32,
    /// Steps to time.
    #[arg(long, default_value_t = 2000)]
    pub steps: usize,
    /// Worker threads; a comma-separated list (e.g. `1,2`) compares the counts, taking them in
    /// turn in every round (see `--rounds`).
    #[arg(long, value_name = "T[,T…]", value_delimiter = ',', default_value = "1")]
    pub threads: Vec<usize>,
    /// Rounds of timed runs: each round runs every thread count once, on a fresh world from
    /// the same relaxed pile; the report gives each count's median and its ratio to the first
    /// count's. With one round and one count, one world is timed right after its preparation.
    #[arg(long, default_value_t = 1)]
    pub rounds: usize,
    /// Print the report as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn cli_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn record_flags_parse_into_overrides() {
        let cli = Cli::try_parse_from([
            "sim", "record", "--out", "x.mcap", "--preset", "tiny", "--sides", "5", "--mu", "0.1",
            "--seed", "3", "--particles", "50", "--threads", "2", "--force",
        ])
        .unwrap();
        let Command::Record(a) = cli.command else { panic!() };
        assert_eq!(a.preset, Preset::Tiny);
        assert_eq!(a.overrides(), Overrides { sides: Some(5), friction: Some(0.1), seed: Some(3), particles: Some(50) });
        assert!(a.force && a.threads == 2);
    }

    #[test]
    fn bench_defaults() {
        let cli = Cli::try_parse_from(["sim", "bench", "--scene", "s.txt", "--sides", "6"]).unwrap();
        let Command::Bench(b) = cli.command else { panic!() };
        assert_eq!((b.steps, b.threads.clone(), b.rounds, b.json), (2000, vec![1], 1, false));
        let cli = Cli::try_parse_from(["sim", "bench", "--scene", "s", "--sides", "6", "--threads", "1,2", "--rounds", "5"]).unwrap();
        let Command::Bench(b) = cli.command else { panic!("not bench") };
        assert_eq!((b.threads, b.rounds), (vec![1, 2], 5));
    }
}

/// `sim campaign`: the grid of runs behind the paper's figures.
#[derive(Debug, Args)]
pub struct CampaignArgs {
    /// Campaign directory: manifest.json, one recording per run, logs/.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Preset of every run.
    #[arg(long, value_enum, default_value_t = Preset::Quick)]
    pub preset: Preset,
    /// TOML config merged over the preset for every run.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Polygon sides N, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = [5u32, 6, 13, 64])]
    pub sides: Vec<u32>,
    /// Friction coefficients μ, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = [0.01f64, 0.1, 0.5, 1.0, 10.0])]
    pub mu: Vec<f64>,
    /// Replicates per (N, μ), each with its own seed.
    #[arg(long, default_value_t = 5)]
    pub replicates: u32,
    /// Base seed; each run's seed is a hash of (seed, N, μ, replicate), recorded in the manifest.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Grain count of every run (default: the preset's).
    #[arg(long, value_name = "P")]
    pub particles: Option<u32>,
    /// Engine threads per run; keep jobs × threads within the cores (the step threads spin
    /// briefly between loops, and runs sharing cores lose time).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Runs at once (local), or the Slurm array throttle (0: none).
    #[arg(long, default_value_t = 2)]
    pub jobs: usize,
    /// Write a Slurm job-array script and the manifest instead of running.
    #[arg(long)]
    pub slurm: bool,
    /// Run only grid point K of DIR/manifest.json (what each local job and array task runs).
    #[arg(long, value_name = "K")]
    pub task: Option<usize>,
    /// Print the outcome as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}
