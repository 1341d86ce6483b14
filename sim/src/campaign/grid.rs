//! The campaign grid: N × μ × replicates, each point one run with its own seed.
//!
//! Points are numbered in a fixed order — sides outermost, then μ, then replicate — and that
//! index is the Slurm array index. A point's seed is a hash of (base seed, N, μ, replicate),
//! so it does not change when other values are added to the grid, and every (N, μ) pair
//! starts from its own random configuration (paper, Section II.A).

use serde::{Deserialize, Serialize};

use crate::config::Preset;

/// One run of a campaign.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridPoint {
    /// Position in the grid = Slurm array index.
    pub index: usize,
    /// Polygon sides N.
    pub sides: u32,
    /// Friction coefficient μ during shear.
    pub mu: f64,
    /// Replicate number, 0-based.
    pub replicate: u32,
    /// RNG seed of this run.
    pub seed: u64,
    /// Recording file name, relative to the campaign directory.
    pub file: String,
}

/// The grid of a campaign and how each run is configured.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// Preset each run starts from.
    pub preset: String,
    /// Optional TOML config merged over the preset (absolute path).
    pub config: Option<String>,
    /// Optional grain-count override.
    pub particles: Option<u32>,
    pub sides: Vec<u32>,
    pub mu: Vec<f64>,
    pub replicates: u32,
    pub base_seed: u64,
    /// Engine threads per run.
    pub threads: usize,
}

/// SplitMix64 finaliser: a fixed, well-mixed hash of 64 bits.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of grid point (N, μ, replicate) of a campaign with `base_seed`. Kept below 2^53 so
/// it survives JSON tools that read numbers as doubles.
pub fn point_seed(base_seed: u64, sides: u32, mu: f64, replicate: u32) -> u64 {
    let h = mix(mix(mix(base_seed) ^ sides as u64) ^ mu.to_bits()) ^ replicate as u64;
    mix(h) >> 11
}

/// File name of a run: `N6_mu0.5_r2.mcap`.
pub fn file_name(sides: u32, mu: f64, replicate: u32) -> String {
    format!("N{sides}_mu{mu}_r{replicate}.mcap")
}

impl Grid {
    /// Check the grid before anything runs.
    pub fn validate(&self) -> anyhow::Result<()> {
        anyhow::ensure!(!self.sides.is_empty(), "--sides needs at least one value");
        anyhow::ensure!(!self.mu.is_empty(), "--mu needs at least one value");
        anyhow::ensure!(self.replicates >= 1, "--replicates must be at least 1");
        anyhow::ensure!(self.threads >= 1, "--threads must be at least 1");
        for &n in &self.sides {
            anyhow::ensure!(n >= 3, "--sides: N = {n} is not a polygon (allowed: N >= 3)");
        }
        for &m in &self.mu {
            anyhow::ensure!(m.is_finite() && m >= 0.0, "--mu: {m} is not a friction coefficient (allowed: finite, >= 0)");
        }
        let mut s = self.sides.clone();
        s.sort_unstable();
        s.dedup();
        anyhow::ensure!(s.len() == self.sides.len(), "--sides lists a value twice");
        let mut m: Vec<u64> = self.mu.iter().map(|v| v.to_bits()).collect();
        m.sort_unstable();
        m.dedup();
        anyhow::ensure!(m.len() == self.mu.len(), "--mu lists a value twice");
        anyhow::ensure!(
            Preset::ALL.iter().any(|p| p.name() == self.preset),
            "unknown preset {:?}",
            self.preset
        );
        Ok(())
    }

    /// Every point, in array-index order (sides, then μ, then replicate).
    pub fn points(&self) -> Vec<GridPoint> {
        let mut out = Vec::new();
        for &sides in &self.sides {
            for &mu in &self.mu {
                for replicate in 0..self.replicates {
                    out.push(GridPoint {
                        index: out.len(),
                        sides,
                        mu,
                        replicate,
                        seed: point_seed(self.base_seed, sides, mu, replicate),
                        file: file_name(sides, mu, replicate),
                    });
                }
            }
        }
        out
    }

    /// The preset as the CLI enum.
    pub fn preset(&self) -> Preset {
        Preset::ALL.into_iter().find(|p| p.name() == self.preset).unwrap_or(Preset::Quick)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> Grid {
        Grid {
            preset: "tiny".into(),
            config: None,
            particles: None,
            sides: vec![5, 6, 13, 64],
            mu: vec![0.01, 0.1, 0.5, 1.0, 10.0],
            replicates: 5,
            base_seed: 1,
            threads: 1,
        }
    }

    #[test]
    fn points_enumerate_the_grid_in_index_order() {
        let g = grid();
        g.validate().unwrap();
        let p = g.points();
        assert_eq!(p.len(), 100);
        for (k, q) in p.iter().enumerate() {
            assert_eq!(q.index, k);
            assert_eq!(q.sides, g.sides[k / 25]);
            assert_eq!(q.mu, g.mu[(k / 5) % 5]);
            assert_eq!(q.replicate as usize, k % 5);
        }
        assert_eq!(p[7].file, "N5_mu0.1_r2.mcap");
    }

    #[test]
    fn seeds_are_distinct_and_independent_of_the_rest_of_the_grid() {
        let g = grid();
        let mut seeds: Vec<u64> = g.points().iter().map(|p| p.seed).collect();
        seeds.sort_unstable();
        seeds.dedup();
        assert_eq!(seeds.len(), 100);
        let mut small = grid();
        small.sides = vec![13];
        small.mu = vec![0.5];
        let q = &small.points()[3];
        let same = g.points().into_iter().find(|p| p.sides == 13 && p.mu == 0.5 && p.replicate == 3).unwrap();
        assert_eq!(q.seed, same.seed);
        assert!(seeds.iter().all(|&s| s < 1 << 53));
    }

    #[test]
    fn bad_grids_are_rejected_naming_the_flag() {
        for (f, want) in [
            (Box::new(|g: &mut Grid| g.sides = vec![2]) as Box<dyn Fn(&mut Grid)>, "--sides"),
            (Box::new(|g: &mut Grid| g.mu = vec![-1.0]), "--mu"),
            (Box::new(|g: &mut Grid| g.replicates = 0), "--replicates"),
            (Box::new(|g: &mut Grid| g.mu = vec![0.5, 0.5]), "--mu"),
        ] {
            let mut g = grid();
            f(&mut g);
            let e = g.validate().unwrap_err().to_string();
            assert!(e.contains(want), "{e}");
        }
    }
}
