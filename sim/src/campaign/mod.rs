//! Campaigns: the paper's grid N × μ × replicates as one command (`sim campaign`).
//!
//! `sim campaign --preset quick --sides 5,6,13,64 --mu 0.01,0.1,0.5,1,10 --replicates 5
//! --out runs/ [--jobs J]` writes `runs/manifest.json` ([`Manifest`]) and runs every
//! incomplete point, J at a time; a rerun skips finished runs and redoes killed ones
//! ([`run_is_complete`]). With `--slurm` it writes `runs/campaign.sbatch` instead
//! ([`slurm`]); every array task, like every local job, runs `sim campaign --out runs/
//! --task K`, so index K is the same run everywhere.

mod grid;
mod local;
mod manifest;
pub mod slurm;

pub use grid::{file_name, point_seed, Grid, GridPoint};
pub use local::{run_is_complete, run_local, run_point, LocalReport};
pub use manifest::{Manifest, MANIFEST_VERSION};
