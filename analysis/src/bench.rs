//! Synthetic disordered packings for tests and `cells bench`.
//!
//! [`jittered_lattice`] builds a frame that looks like a recorded one: a triangular lattice of
//! discs (stored as 64-gons of circum-radius r) in a box, each site jittered and its radius
//! perturbed, a few sites left empty; two grains are in contact where their discs overlap, a grain
//! touches a wall where its disc crosses it. Contact point = middle of the overlap along the
//! centre line, normal force ∝ overlap, a random tangential force |F_T| ≤ 0.3 F_N. Forces are not
//! balanced (this is a workload, not a packing in equilibrium). [`from_discs`] does the same for
//! given discs (e.g. `shared/bench/settled_N64.txt`).

use quadron::model::{Frame, WALL_BOTTOM, WALL_LEFT, WALL_RIGHT, WALL_TOP};

/// SplitMix64: a tiny deterministic generator (no dependency).
#[derive(Clone, Debug)]
pub struct SplitMix(pub u64);

impl SplitMix {
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [a, b).
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.f64()
    }
}

/// Discs (x, y, r) → a frame with contacts where discs overlap and walls at `bounds`
/// (left, right, bottom, top). Contacts sorted by (i, j). Uses a cell list (O(n)).
pub fn from_discs(discs: &[(f64, f64, f64)], bounds: [f64; 4], seed: u64) -> Frame {
    let mut rng = SplitMix(seed);
    let n = discs.len();
    let mut f = Frame::default();
    let p = &mut f.particles;
    p.schema_version = quadron::SCHEMA_VERSION;
    p.id = (0..n as u32).collect();
    p.sides = vec![64; n];
    p.radius = discs.iter().map(|d| d.2 as f32).collect();
    p.x = discs.iter().map(|d| d.0 as f32).collect();
    p.y = discs.iter().map(|d| d.1 as f32).collect();
    p.angle = vec![0.0; n];
    p.vx = vec![0.0; n];
    p.vy = vec![0.0; n];
    p.omega = vec![0.0; n];
    p.mass = vec![1.0; n];
    p.inertia = vec![1.0; n];
    let rmax = discs.iter().fold(0.0f64, |a, d| a.max(d.2));
    let cell = 2.0 * rmax;
    let [l, r, b, t] = bounds;
    let nx = (((r - l) / cell).ceil() as usize).max(1);
    let ny = (((t - b) / cell).ceil() as usize).max(1);
    let key = |x: f64, y: f64| {
        let cx = (((x - l) / cell).floor().max(0.0) as usize).min(nx - 1);
        let cy = (((y - b) / cell).floor().max(0.0) as usize).min(ny - 1);
        (cx, cy)
    };
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); nx * ny];
    for (k, d) in discs.iter().enumerate() {
        let (cx, cy) = key(d.0, d.1);
        grid[cy * nx + cx].push(k as u32);
    }
    let c = &mut f.contacts;
    c.schema_version = quadron::SCHEMA_VERSION;
    let push = |c: &mut quadron::Contacts, i: u32, j: u32, px: f64, py: f64, nxv: f64, nyv: f64, ov: f64, rng: &mut SplitMix| {
        let fnn = 1e6 * ov;
        c.i.push(i);
        c.j.push(j);
        c.x.push(px as f32);
        c.y.push(py as f32);
        c.nx.push(nxv as f32);
        c.ny.push(nyv as f32);
        c.normal_force.push(fnn as f32);
        c.tangential_force.push((rng.range(-0.3, 0.3) * fnn) as f32);
        c.overlap_area.push((ov * ov) as f32);
        c.sliding.push(false);
    };
    for i in 0..n {
        let (xi, yi, ri) = discs[i];
        let (cx, cy) = key(xi, yi);
        let mut nb: Vec<u32> = Vec::new();
        for gy in cy.saturating_sub(1)..(cy + 2).min(ny) {
            for gx in cx.saturating_sub(1)..(cx + 2).min(nx) {
                nb.extend(grid[gy * nx + gx].iter().copied().filter(|&j| j as usize > i));
            }
        }
        nb.sort_unstable();
        for j in nb {
            let (xj, yj, rj) = discs[j as usize];
            let (dx, dy) = (xj - xi, yj - yi);
            let d = dx.hypot(dy);
            let ov = ri + rj - d;
            if ov > 0.0 && d > 0.0 {
                let (ux, uy) = (dx / d, dy / d);
                let s = ri - 0.5 * ov;
                push(c, i as u32, j, xi + s * ux, yi + s * uy, ux, uy, ov, &mut rng);
            }
        }
        // walls, in id order: bottom, right, top, left
        if yi - ri < b {
            push(c, i as u32, WALL_BOTTOM, xi, b, 0.0, -1.0, b - (yi - ri), &mut rng);
        }
        if xi + ri > r {
            push(c, i as u32, WALL_RIGHT, r, yi, 1.0, 0.0, xi + ri - r, &mut rng);
        }
        if yi + ri > t {
            push(c, i as u32, WALL_TOP, xi, t, 0.0, 1.0, yi + ri - t, &mut rng);
        }
        if xi - ri < l {
            push(c, i as u32, WALL_LEFT, l, yi, -1.0, 0.0, l - (xi - ri), &mut rng);
        }
    }
    let w = &mut f.walls;
    w.schema_version = quadron::SCHEMA_VERSION;
    [w.left, w.right, w.bottom, w.top] = bounds;
    f
}

/// About `grains` discs of radius ~`r` on a jittered triangular lattice in a box (see module
/// docs). `jitter` is the site displacement in units of r (0.01 gives z ≈ 4–5).
pub fn jittered_lattice(grains: usize, r: f64, jitter: f64, vacancy: f64, seed: u64) -> Frame {
    let mut rng = SplitMix(seed ^ 0x5EED);
    let cols = ((grains as f64 * 1.2).sqrt().round() as usize).max(2);
    let rows = grains.div_ceil(cols).max(2);
    let dx = 2.0 * r;
    let dy = 3f64.sqrt() * r;
    let mut discs = Vec::with_capacity(grains);
    for row in 0..rows {
        for col in 0..cols {
            if discs.len() >= grains {
                break;
            }
            if rng.f64() < vacancy {
                continue;
            }
            let x = r + col as f64 * dx + if row % 2 == 1 { r } else { 0.0 } + rng.range(-jitter, jitter) * r;
            let y = r + row as f64 * dy + rng.range(-jitter, jitter) * r;
            let rad = r * (1.0 + rng.range(0.0, jitter));
            discs.push((x, y, rad));
        }
    }
    let bounds = [0.0, (cols as f64 + 0.5) * dx, 0.0, (rows as f64 - 1.0) * dy + 2.0 * r];
    // walls touch the outer rows: shrink a hair so edge grains are in contact
    let e = 0.002 * r;
    from_discs(&discs, [bounds[0] + e, bounds[1] - e, bounds[2] + e, bounds[3] - e], seed)
}

/// Parse `x y R theta` lines (SI units) into discs.
pub fn parse_discs(text: &str) -> Result<Vec<(f64, f64, f64)>, String> {
    let mut v = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let nums: Vec<f64> = line
            .split_whitespace()
            .map(|s| s.parse::<f64>().map_err(|e| format!("line {}: {e}", ln + 1)))
            .collect::<Result<_, _>>()?;
        if nums.len() < 3 {
            return Err(format!("line {}: expected `x y R [theta]`", ln + 1));
        }
        v.push((nums[0], nums[1], nums[2]));
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_has_the_intended_size() {
        let f = jittered_lattice(2500, 1e-3, 0.01, 0.02, 1);
        let n = f.grain_count();
        let m = f.contact_count();
        assert!(n > 2300 && n <= 2500, "{n}");
        assert!(m > 4000 && m < 8000, "{m}");
        assert!(f.contacts.j.iter().any(|&j| j == WALL_BOTTOM) && f.contacts.j.iter().any(|&j| j == WALL_TOP));
        for k in 1..m {
            assert!((f.contacts.i[k - 1], f.contacts.j[k - 1]) < (f.contacts.i[k], f.contacts.j[k]));
        }
    }
}
