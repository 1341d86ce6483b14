//! Phase 1a: generating and placing the grains.
//!
//! The initial domain (floor y = 0, walls x = ±half_width, top y = height) is the same for
//! every N. It is cut into a square lattice of cells of side c = 2·r_l·(1 + gap), so no
//! two circumcircles, and hence no two polygons, can overlap. The cells are filled row by row
//! from the floor up; each grain's size is drawn from an exactly 80/20 (configurable) shuffled
//! list, its centre is jittered uniformly inside its cell by as much as its size allows, and
//! its orientation is uniform in [−π, π). All draws come from one ChaCha8 stream seeded with
//! the run's seed, in a fixed order, so a seed fixes the placement bit for bit.

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::config::SimConfig;
use crate::world::GrainInit;

/// Relative clearance between neighbouring lattice cells' largest circumcircles [-].
pub const LATTICE_GAP: f64 = 0.05;

/// The placement lattice of the initial domain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lattice {
    /// Cell side c \[m\].
    pub spacing: f64,
    /// Cells per row.
    pub cols: u64,
    /// Rows.
    pub rows: u64,
    /// x of the left edge of the first column \[m\] (the lattice is centred in x).
    pub x0: f64,
}

impl Lattice {
    /// Cell side for a largest circum-radius r_l: c = 2·r_l·(1 + gap).
    pub fn spacing_for(radius_large: f64) -> f64 {
        2.0 * radius_large * (1.0 + LATTICE_GAP)
    }

    /// The lattice of `cfg`'s initial domain.
    pub fn of(cfg: &SimConfig) -> Lattice {
        let c = Lattice::spacing_for(cfg.grains.radius_large.max(cfg.grains.radius_small));
        let width = 2.0 * cfg.domain.half_width;
        let cols = (width / c).floor().max(0.0) as u64;
        let rows = (cfg.domain.height / c).floor().max(0.0) as u64;
        Lattice { spacing: c, cols, rows, x0: -0.5 * cols as f64 * c }
    }

    /// Number of cells.
    pub fn capacity(&self) -> u64 {
        self.cols * self.rows
    }

    /// Centre of cell `k` (row-major from the bottom-left) \[m\].
    pub fn centre(&self, k: u64) -> (f64, f64) {
        let (row, col) = (k / self.cols, k % self.cols);
        (self.x0 + (col as f64 + 0.5) * self.spacing, (row as f64 + 0.5) * self.spacing)
    }
}

/// Place `cfg.grains.count` grains in the initial domain, deterministically from `cfg.seed`.
/// The config must be valid (the count fits the lattice).
pub fn generate_grains(cfg: &SimConfig) -> Vec<GrainInit> {
    let g = &cfg.grains;
    let lattice = Lattice::of(cfg);
    let n = g.count as usize;
    assert!(n as u64 <= lattice.capacity(), "validated config: count fits the lattice");
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);

    let large = (cfg.large_count() as usize).min(n);
    let mut radii: Vec<f64> = (0..n).map(|k| if k < large { g.radius_large } else { g.radius_small }).collect();
    radii.shuffle(&mut rng);

    radii
        .into_iter()
        .enumerate()
        .map(|(k, radius)| {
            let (cx, cy) = lattice.centre(k as u64);
            // Free play of the centre so the circumcircle stays inside the cell's inscribed
            // circle shrunk by the gap: |offset| per axis ≤ c/2 − r·(1+gap).
            let play = (0.5 * lattice.spacing - radius * (1.0 + LATTICE_GAP)).max(0.0);
            let dx = if play > 0.0 { rng.random_range(-play..play) } else { 0.0 };
            let dy = if play > 0.0 { rng.random_range(-play..play) } else { 0.0 };
            let angle = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            GrainInit { sides: g.sides, radius, x: cx + dx, y: cy + dy, angle }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Preset;

    fn assert_no_overlap_inside(cfg: &SimConfig, grains: &[GrainInit]) {
        for (a, ga) in grains.iter().enumerate() {
            assert!(ga.x - ga.radius >= -cfg.domain.half_width && ga.x + ga.radius <= cfg.domain.half_width);
            assert!(ga.y - ga.radius >= 0.0 && ga.y + ga.radius <= cfg.domain.height);
            for gb in &grains[a + 1..] {
                let d = ((ga.x - gb.x).powi(2) + (ga.y - gb.y).powi(2)).sqrt();
                assert!(d > ga.radius + gb.radius, "circumcircles overlap: {ga:?} {gb:?}");
            }
        }
    }

    #[test]
    fn no_overlaps_in_every_preset_and_at_full_capacity() {
        for p in Preset::ALL {
            let mut cfg = p.config();
            assert_no_overlap_inside(&cfg, &generate_grains(&cfg));
            cfg.grains.count = Lattice::of(&cfg).capacity() as u32;
            cfg.grains.fraction_small = 0.0; // all large: the tightest case
            assert_no_overlap_inside(&cfg, &generate_grains(&cfg));
        }
    }

    #[test]
    fn mix_is_eighty_twenty() {
        for p in Preset::ALL {
            let cfg = p.config();
            let grains = generate_grains(&cfg);
            assert_eq!(grains.len(), cfg.grains.count as usize);
            let small = grains.iter().filter(|g| g.radius == cfg.grains.radius_small).count();
            let large = grains.iter().filter(|g| g.radius == cfg.grains.radius_large).count();
            assert_eq!(small + large, grains.len());
            assert_eq!(large, (0.2 * grains.len() as f64).round() as usize);
            assert!(grains.iter().all(|g| g.sides == cfg.grains.sides));
        }
    }

    #[test]
    fn deterministic_for_a_seed_and_different_across_seeds() {
        let mut cfg = Preset::Quick.config();
        let a = generate_grains(&cfg);
        let b = generate_grains(&cfg);
        let key = |v: &[GrainInit]| v.iter().map(|g| (g.radius.to_bits(), g.x.to_bits(), g.y.to_bits(), g.angle.to_bits())).collect::<Vec<_>>();
        assert_eq!(key(&a), key(&b));
        cfg.seed += 1;
        assert_ne!(key(&a), key(&generate_grains(&cfg)));
    }

    #[test]
    fn orientations_are_spread() {
        let cfg = Preset::Paper.config();
        let grains = generate_grains(&cfg);
        let mean_cos = grains.iter().map(|g| g.angle.cos()).sum::<f64>() / grains.len() as f64;
        assert!(mean_cos.abs() < 0.1, "{mean_cos}");
        assert!(grains.iter().all(|g| (-std::f64::consts::PI..std::f64::consts::PI).contains(&g.angle)));
    }

    #[test]
    fn same_domain_for_every_n() {
        let mut cfg = Preset::Paper.config();
        let l6 = Lattice::of(&cfg);
        cfg.grains.sides = 64;
        assert_eq!(Lattice::of(&cfg), l6);
    }
}
