//! The campaign grid: distinct N (polygon sides) × μ (friction) and the (N, μ) group of every
//! run; cell-order bins k = 3 … 11, 12+ as in `frames.parquet`.

use super::columns::Runs;
use crate::frame_analysis::{K_BINS, K_MAX};

/// Bin of a cell order: k = 3 … 11 → 0 … 8, k ≥ 12 → 9.
pub fn k_bin(k: u32) -> usize {
    (k as usize).clamp(3, K_MAX) - 3
}

/// Number of k bins.
pub const BINS: usize = K_BINS;

/// Sorted distinct N and μ and each run's (N, μ) indices.
#[derive(Clone, Debug, Default)]
pub struct Groups {
    pub sides: Vec<u32>,
    pub friction: Vec<f64>,
    /// (index into `sides`, index into `friction`) per run.
    pub of_run: Vec<(usize, usize)>,
}

impl Groups {
    /// Build from the runs.
    pub fn new(runs: &Runs) -> Self {
        let mut sides = runs.sides.clone();
        sides.sort_unstable();
        sides.dedup();
        let mut friction = runs.friction.clone();
        friction.sort_unstable_by(f64::total_cmp);
        friction.dedup_by(|a, b| a.to_bits() == b.to_bits());
        let of_run = (0..runs.len())
            .map(|r| {
                let s = sides.binary_search(&runs.sides[r]).unwrap();
                let f = friction.iter().position(|&m| m.to_bits() == runs.friction[r].to_bits()).unwrap();
                (s, f)
            })
            .collect();
        Groups { sides, friction, of_run }
    }
    /// Number of (N, μ) groups (dense: |N| × |μ|).
    pub fn len(&self) -> usize {
        self.sides.len() * self.friction.len()
    }
    /// No groups.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Dense index of (N index, μ index).
    pub fn index(&self, s: usize, f: usize) -> usize {
        s * self.friction.len() + f
    }
    /// Dense (N, μ) index of a run.
    pub fn of(&self, run: u32) -> usize {
        let (s, f) = self.of_run[run as usize];
        self.index(s, f)
    }
    /// (N, μ) values of a dense index.
    pub fn values(&self, g: usize) -> (u32, f64) {
        (self.sides[g / self.friction.len()], self.friction[g % self.friction.len()])
    }
}

/// Running mean and variance (Welford), plus the doubled-angle sums for axial angles.
#[derive(Clone, Copy, Debug, Default)]
pub struct Acc {
    pub n: u64,
    pub mean: f64,
    m2: f64,
}

impl Acc {
    /// Add a value (non-finite values are skipped).
    pub fn push(&mut self, x: f64) {
        if !x.is_finite() {
            return;
        }
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
    }
    /// Mean (NaN when empty).
    pub fn mean(&self) -> f64 {
        if self.n == 0 { f64::NAN } else { self.mean }
    }
    /// Sample standard deviation (n − 1; NaN below two values).
    pub fn sd(&self) -> f64 {
        if self.n < 2 { f64::NAN } else { (self.m2 / (self.n - 1) as f64).sqrt() }
    }
}

/// Mean of an axial angle θ \[deg\] (θ ≡ θ + 180°): θ̄ = ½ atan2(⟨sin 2θ⟩, ⟨cos 2θ⟩) in
/// (−90°, 90°], and the nematic order R = |⟨e^{2iθ}⟩| ∈ [0, 1].
#[derive(Clone, Copy, Debug, Default)]
pub struct AxialAcc {
    pub n: u64,
    c: f64,
    s: f64,
}

impl AxialAcc {
    /// Add an angle in degrees (non-finite skipped).
    pub fn push(&mut self, deg: f64) {
        if !deg.is_finite() {
            return;
        }
        let t = 2.0 * deg.to_radians();
        self.n += 1;
        self.c += t.cos();
        self.s += t.sin();
    }
    /// Axial mean \[deg\].
    pub fn mean(&self) -> f64 {
        if self.n == 0 {
            return f64::NAN;
        }
        let m = 0.5 * self.s.atan2(self.c).to_degrees();
        if m <= -90.0 { m + 180.0 } else { m }
    }
    /// Order parameter R.
    pub fn order(&self) -> f64 {
        if self.n == 0 { f64::NAN } else { (self.c * self.c + self.s * self.s).sqrt() / self.n as f64 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axial_mean_handles_wrap() {
        let mut a = AxialAcc::default();
        for d in [89.0, -89.0, 90.0, -88.0] {
            a.push(d);
        }
        assert!((a.mean().abs() - 90.0).abs() < 1.0, "{}", a.mean());
        assert!(a.order() > 0.99);
        let mut w = Acc::default();
        for x in [1.0, 2.0, 3.0, f64::NAN] {
            w.push(x);
        }
        assert_eq!((w.n, w.mean()), (3, 2.0));
        assert!((w.sd() - 1.0).abs() < 1e-12);
        assert_eq!(k_bin(3), 0);
        assert_eq!(k_bin(15), BINS - 1);
    }
}
