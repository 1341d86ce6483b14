//! Synthetic frames with the size and entropy of real ones, for round-trip tests and the
//! record-format benchmarks. Deterministic for a seed (a SplitMix64 stream; no RNG crate).
//!
//! Grains sit on a jittered triangular lattice in a 0.4 m wide box, 80 % small (r = 2.5 mm) /
//! 20 % large (r = 5 mm); contacts join lattice neighbours with force points between the
//! centres, unit normals, lognormal-like normal forces and the overlap area F·l/Y they imply.
//! The numbers are plausible, not physical: use recorded runs for physics.

use super::frame::Frame;
use super::ids::{WALL_BOTTOM, WALL_LEFT};
use crate::schema::{Contacts, Particles, Phase, Walls, SCHEMA_VERSION};

struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A frame of `grains` grains and about `contacts` contacts (at most 3 per grain), frame
/// index `frame`, at time `0.01 · frame` s.
pub fn synthetic_frame(grains: usize, contacts: usize, frame: u64, seed: u64) -> Frame {
    let mut rng = SplitMix(seed ^ frame.wrapping_mul(0x2545_F491_4F6C_DD1D));
    let spacing = 0.0065;
    let cols = ((0.4 / spacing) as usize).max(1);
    let t = 0.01 * frame as f64;
    let mut p = Particles {
        schema_version: SCHEMA_VERSION,
        frame,
        time: t,
        phase: Phase::Shear as i32,
        ..Default::default()
    };
    let rho = 2830.0;
    for k in 0..grains {
        let (row, col) = (k / cols, k % cols);
        let large = rng.unit() < 0.2;
        let r = if large { 0.005 } else { 0.0025 };
        let n = 6.0f64;
        let area = 0.5 * n * r * r * (std::f64::consts::TAU / n).sin();
        let m = rho * area;
        let x = -0.2 + spacing * (col as f64 + 0.5 * (row % 2) as f64) + 1e-4 * (rng.unit() - 0.5);
        let y = spacing * 0.866 * row as f64 + 1e-4 * (rng.unit() - 0.5);
        p.id.push(k as u32);
        p.sides.push(6);
        p.radius.push(r as f32);
        p.x.push(x as f32);
        p.y.push(y as f32);
        p.angle.push((std::f64::consts::PI * (2.0 * rng.unit() - 1.0)) as f32);
        p.vx.push((1e-4 * (rng.unit() - 0.5)) as f32);
        p.vy.push((1e-4 * (rng.unit() - 0.5)) as f32);
        p.omega.push((1e-2 * (rng.unit() - 0.5)) as f32);
        p.mass.push(m as f32);
        p.inertia.push((m * r * r / 6.0 * (1.0 + 2.0 * (std::f64::consts::PI / n).cos().powi(2))) as f32);
    }
    let mut c = Contacts { schema_version: SCHEMA_VERSION, frame, time: t, ..Default::default() };
    let per_grain = contacts as f64 / grains.max(1) as f64;
    let neighbours = |k: usize| -> [Option<usize>; 3] {
        let (row, col) = (k / cols, k % cols);
        let right = (col + 1 < cols).then_some(k + 1);
        let up = k + cols;
        let up2 = if row % 2 == 0 { (col > 0).then(|| up - 1) } else { (col + 1 < cols).then_some(up + 1) };
        [right, Some(up), up2]
    };
    for i in 0..grains {
        let mut js: Vec<u32> = neighbours(i)
            .into_iter()
            .flatten()
            .filter(|&j| j < grains && rng.unit() < per_grain / 3.0)
            .map(|j| j as u32)
            .collect();
        if i % cols == 0 && rng.unit() < 0.5 {
            js.push(WALL_LEFT);
        }
        if i < cols && rng.unit() < 0.5 {
            js.push(WALL_BOTTOM);
        }
        js.sort_unstable();
        for j in js {
            let (xi, yi) = (p.x[i] as f64, p.y[i] as f64);
            let (xj, yj) = match j {
                WALL_LEFT => (-0.2, yi),
                WALL_BOTTOM => (xi, 0.0),
                _ => (p.x[j as usize] as f64, p.y[j as usize] as f64),
            };
            let (dx, dy) = (xj - xi, yj - yi);
            let d = (dx * dx + dy * dy).sqrt().max(1e-9);
            let (nx, ny) = (dx / d, dy / d);
            let f = 20.0 * (-(rng.unit() + 1e-12).ln());
            let ft = 0.3 * f * (2.0 * rng.unit() - 1.0);
            c.i.push(i as u32);
            c.j.push(j);
            c.x.push((xi + 0.5 * dx) as f32);
            c.y.push((yi + 0.5 * dy) as f32);
            c.nx.push(nx as f32);
            c.ny.push(ny as f32);
            c.normal_force.push(f as f32);
            c.tangential_force.push(ft as f32);
            c.overlap_area.push((f * 0.005 / 1e9) as f32);
            c.sliding.push(rng.unit() < 0.05);
        }
    }
    let w = Walls {
        schema_version: SCHEMA_VERSION,
        frame: frame as i64,
        time: t,
        phase: Phase::Shear as i32,
        left: -0.2,
        right: 0.2,
        bottom: 0.0,
        top: 0.3 - 1e-3 * t,
        top_velocity: -0.01,
        force_left: 6000.0,
        force_right: 6000.0,
        force_bottom: 8000.0,
        force_top: 8000.0,
        pressure_left: 20_000.0,
        pressure_right: 20_000.0,
        pressure_bottom: 20_000.0,
        pressure_top: 20_000.0,
        strain: 1e-3 * frame as f64,
        ..Default::default()
    };
    Frame { particles: p, contacts: c, walls: w }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn synthetic_frames_are_consistent_and_deterministic() {
        let f = synthetic_frame(2500, 6000, 3, 7);
        assert_eq!(f.grain_count(), 2500);
        let n = f.contact_count();
        assert!((5000..7000).contains(&n), "{n} contacts");
        let c = &f.contacts;
        for col in [c.j.len(), c.x.len(), c.nx.len(), c.normal_force.len(), c.sliding.len()] {
            assert_eq!(col, n);
        }
        assert!(c.i.windows(2).all(|w| w[0] <= w[1]));
        assert_eq!(f, synthetic_frame(2500, 6000, 3, 7));
        assert_ne!(f, synthetic_frame(2500, 6000, 3, 8));
    }
}
