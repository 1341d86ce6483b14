//! `manifest.json` of a campaign directory: the grid and every run's index, N, μ, replicate,
//! seed and file. The local runner and each Slurm array task read the same manifest, so index
//! K means the same run everywhere.

use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::{Deserialize, Serialize};

use super::grid::{Grid, GridPoint};

/// Manifest format version.
pub const MANIFEST_VERSION: u32 = 1;

/// The campaign's manifest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub version: u32,
    pub grid: Grid,
    pub runs: Vec<GridPoint>,
}

impl Manifest {
    /// The manifest of `grid`.
    pub fn new(grid: Grid) -> Manifest {
        let runs = grid.points();
        Manifest { version: MANIFEST_VERSION, grid, runs }
    }

    /// `DIR/manifest.json`.
    pub fn path(dir: &Path) -> PathBuf {
        dir.join("manifest.json")
    }

    /// Read `DIR/manifest.json`.
    pub fn read(dir: &Path) -> anyhow::Result<Manifest> {
        let p = Manifest::path(dir);
        let text = std::fs::read_to_string(&p).with_context(|| format!("cannot read {}", p.display()))?;
        let m: Manifest = serde_json::from_str(&text).with_context(|| format!("{} is not a campaign manifest", p.display()))?;
        anyhow::ensure!(
            m.version == MANIFEST_VERSION,
            "{}: manifest version {} is not supported (this build reads {MANIFEST_VERSION})",
            p.display(),
            m.version
        );
        Ok(m)
    }

    /// Write `DIR/manifest.json`, refusing to replace a manifest of a different grid (its runs
    /// would be mixed with this one's).
    pub fn write(&self, dir: &Path) -> anyhow::Result<()> {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let p = Manifest::path(dir);
        if p.exists() {
            let old = Manifest::read(dir)?;
            anyhow::ensure!(
                old == *self,
                "{} holds a different campaign; use another --out directory",
                p.display()
            );
            return Ok(());
        }
        let text = serde_json::to_string_pretty(self)?;
        let tmp = dir.join("manifest.json.tmp");
        std::fs::write(&tmp, text).with_context(|| format!("cannot write {}", tmp.display()))?;
        std::fs::rename(&tmp, &p).with_context(|| format!("cannot write {}", p.display()))?;
        Ok(())
    }

    /// Run `index`, or an error naming the valid range.
    pub fn point(&self, index: usize) -> anyhow::Result<&GridPoint> {
        self.runs
            .get(index)
            .with_context(|| format!("--task {index} is outside the campaign (0..={})", self.runs.len().saturating_sub(1)))
    }
}
