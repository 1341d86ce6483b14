//! End criteria of the protocol phases.

use quadron::model::Wall;

use crate::config::SimConfig;
use crate::world::World;

/// Wall pressures [N/m] in the order left, right, bottom, top.
pub fn pressures(world: &World) -> [f64; 4] {
    [Wall::Left, Wall::Right, Wall::Bottom, Wall::Top].map(|w| world.wall_pressure(w))
}

/// True if every pressure is within `tol`·P0 of P0.
pub fn all_within(p: &[f64; 4], p0: f64, tol: f64) -> bool {
    p.iter().all(|&x| (x - p0).abs() <= tol * p0)
}

/// Earliest end of deposition: the free-fall time √(2·height/g) of the initial domain \[s\]
/// (before it the grains are still falling and the kinetic energy says nothing).
pub fn deposit_min_time(cfg: &SimConfig) -> f64 {
    (2.0 * cfg.domain.height / cfg.deposit.gravity).sqrt()
}

/// Deposition is over: past the free-fall time and E_k/N_g below the threshold.
pub fn deposit_done(world: &World, cfg: &SimConfig, min_time: f64) -> bool {
    world.time() >= min_time
        && world.kinetic_energy() / (world.grain_count() as f64) < cfg.deposit.kinetic_energy_per_grain
}

/// What one relaxation window measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowResult {
    /// max over walls of (max − min)/P0 within the window [-].
    pub fluctuation: f64,
    /// max over walls of |mean − P0|/P0 [-].
    pub mean_error: f64,
}

impl WindowResult {
    /// The relaxation criterion.
    pub fn settled(&self, fluctuation_tol: f64, pressure_tol: f64) -> bool {
        self.fluctuation <= fluctuation_tol && self.mean_error <= pressure_tol
    }
}

/// Consecutive (non-overlapping) windows of wall-pressure samples.
#[derive(Clone, Debug)]
pub struct RelaxWindow {
    len: u64,
    p0: f64,
    n: u64,
    min: [f64; 4],
    max: [f64; 4],
    sum: [f64; 4],
}

impl RelaxWindow {
    /// Windows of `len` samples around the target P0.
    pub fn new(len: u64, p0: f64) -> RelaxWindow {
        let mut w = RelaxWindow { len: len.max(1), p0, n: 0, min: [0.0; 4], max: [0.0; 4], sum: [0.0; 4] };
        w.reset();
        w
    }

    fn reset(&mut self) {
        self.n = 0;
        self.min = [f64::INFINITY; 4];
        self.max = [f64::NEG_INFINITY; 4];
        self.sum = [0.0; 4];
    }

    /// Add a sample; when the window is full, return its result and start a new one.
    pub fn push(&mut self, p: [f64; 4]) -> Option<WindowResult> {
        for (k, &x) in p.iter().enumerate() {
            self.min[k] = self.min[k].min(x);
            self.max[k] = self.max[k].max(x);
            self.sum[k] += x;
        }
        self.n += 1;
        if self.n < self.len {
            return None;
        }
        let mut r = WindowResult { fluctuation: 0.0, mean_error: 0.0 };
        for k in 0..4 {
            let mean = self.sum[k] / self.n as f64;
            r.fluctuation = r.fluctuation.max((self.max[k] - self.min[k]) / self.p0);
            r.mean_error = r.mean_error.max((mean - self.p0).abs() / self.p0);
        }
        self.reset();
        Some(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_reports_fluctuation_and_mean_error() {
        let mut w = RelaxWindow::new(4, 100.0);
        assert_eq!(w.push([100.0; 4]), None);
        assert_eq!(w.push([101.0, 100.0, 100.0, 100.0]), None);
        assert_eq!(w.push([99.0, 100.0, 100.0, 100.0]), None);
        let r = w.push([100.0, 100.0, 100.0, 104.0]).unwrap();
        assert!((r.fluctuation - 0.04).abs() < 1e-12);
        assert!((r.mean_error - 0.01).abs() < 1e-12);
        assert!(r.settled(0.05, 0.02) && !r.settled(0.03, 0.02) && !r.settled(0.05, 0.005));
        // The next window starts afresh.
        for _ in 0..3 {
            assert_eq!(w.push([100.0; 4]), None);
        }
        assert_eq!(w.push([100.0; 4]).unwrap(), WindowResult { fluctuation: 0.0, mean_error: 0.0 });
    }

    #[test]
    fn within_tolerance() {
        assert!(all_within(&[99.0, 101.0, 100.0, 100.5], 100.0, 0.01));
        assert!(!all_within(&[98.9, 100.0, 100.0, 100.0], 100.0, 0.01));
        assert!(!all_within(&[f64::NAN, 100.0, 100.0, 100.0], 100.0, 0.01));
    }
}
