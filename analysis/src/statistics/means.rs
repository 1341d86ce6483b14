//! Cell means against strain and in the steady state, and the orientation distributions.
//!
//! Cells used: simple interior cells (flag bit 1 clear) of order 3 ≤ k ≤ k_max (default 8, the
//! paper's limit). σ1/σ2 only where σ2 > 0; α, θc and Δθ only where the ellipse exists (k ≥ 4).
//! θc is an axial angle \[deg\]: its mean is the doubled-angle mean ½ atan2⟨sin 2θ⟩⟨cos 2θ⟩
//! with the order R = |⟨e^{2iθ}⟩| (see [`super::groups::AxialAcc`]).
//!
//! - [`vs_strain`]: means of σ1/σ2, α, θc per (N, μ, k) in strain bins of width Δε, pooled over
//!   cells of all replicates (row `strain` = mean strain of the cells in the bin).
//! - [`steady`]: per run, the steady-state means; the row gives their mean over replicates and
//!   the replicate standard deviation.
//! - [`angle_pdfs`]: the PDF of Δθ per k and of θc per N in the steady state (bins on
//!   [−90°, 90°], PDF in 1/deg).
//! - [`heatmap`]: the 2D histogram of (Δθ, τ/p) in the steady state, as relative frequencies
//!   (Σ = 1 over the cells inside the range); the τ/p range is symmetric, ± the 99.5 % quantile
//!   of |τ/p|.

use super::binned::Histogram;
use super::columns::{CellTable, Runs, NON_SIMPLE};
use super::groups::{Acc, AxialAcc, Groups};

/// Means of one (N, μ, k) strain bin.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StrainRow {
    pub sides: u32,
    pub friction: f64,
    pub k: u32,
    pub strain: f64,
    pub ratio: f64,
    pub alpha: f64,
    pub theta_c: f64,
    pub cells: u64,
}

/// Steady-state means of one (N, μ, k).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SteadyRow {
    pub sides: u32,
    pub friction: f64,
    pub k: u32,
    pub ratio: f64,
    pub ratio_sd: f64,
    pub alpha: f64,
    pub alpha_sd: f64,
    pub h: f64,
    pub h_sd: f64,
    /// Axial mean θc \[deg\] and order R over all cells of the group.
    pub theta_c: f64,
    pub theta_c_order: f64,
    pub cells: u64,
    pub replicates: u32,
}

/// One PDF curve on angle bins.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct AnglePdf {
    /// "dtheta" (per k) or "theta_c" (per N).
    pub quantity: String,
    /// k for Δθ, N for θc.
    pub group: u32,
    pub hist: Histogram,
}

/// 2D histogram of (Δθ \[deg\], τ/p [m/N]).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Heatmap {
    pub x_range: [f64; 2],
    pub y_range: [f64; 2],
    pub nx: usize,
    pub ny: usize,
    /// Relative frequency, row-major over y then x: freq[iy * nx + ix].
    pub freq: Vec<f64>,
    pub cells: u64,
}

/// Whether a cell is used (simple, 3 ≤ k ≤ k_max).
pub fn usable(c: &CellTable, i: usize, k_max: u32) -> bool {
    c.flags[i] & NON_SIMPLE == 0 && c.k[i] >= 3 && c.k[i] <= k_max
}

fn ratio_of(c: &CellTable, i: usize) -> f64 {
    if c.s2[i] > 0.0 { c.ratio[i] } else { f64::NAN }
}

/// Means against strain.
pub fn vs_strain(c: &CellTable, g: &Groups, k_max: u32, bin: f64) -> Vec<StrainRow> {
    let emax = c.strain.iter().copied().filter(|e| e.is_finite()).fold(0.0f64, f64::max);
    let nb = (emax / bin).floor() as usize + 1;
    let nk = (k_max - 2) as usize;
    let idx = |gi: usize, k: u32, b: usize| (gi * nk + (k - 3) as usize) * nb + b;
    let n = g.len() * nk * nb;
    let (mut e, mut r, mut a, mut t) = (vec![Acc::default(); n], vec![Acc::default(); n], vec![Acc::default(); n], vec![AxialAcc::default(); n]);
    for i in 0..c.len() {
        if !usable(c, i, k_max) || !(c.strain[i] >= 0.0) {
            continue;
        }
        let j = idx(g.of(c.run[i]), c.k[i], ((c.strain[i] / bin) as usize).min(nb - 1));
        e[j].push(c.strain[i]);
        r[j].push(ratio_of(c, i));
        a[j].push(c.alpha[i]);
        t[j].push(c.theta_c[i]);
    }
    let mut rows = Vec::new();
    for gi in 0..g.len() {
        let (sides, friction) = g.values(gi);
        for k in 3..=k_max {
            for b in 0..nb {
                let j = idx(gi, k, b);
                if e[j].n == 0 {
                    continue;
                }
                rows.push(StrainRow { sides, friction, k, strain: e[j].mean(), ratio: r[j].mean(), alpha: a[j].mean(), theta_c: t[j].mean(), cells: e[j].n });
            }
        }
    }
    rows
}

/// Steady-state means per (N, μ, k), replicate spread from per-run means.
pub fn steady(c: &CellTable, runs: &Runs, g: &Groups, k_max: u32, window: (f64, f64)) -> Vec<SteadyRow> {
    let nk = (k_max - 2) as usize;
    let n = runs.len() * nk;
    let (mut r, mut a, mut h) = (vec![Acc::default(); n], vec![Acc::default(); n], vec![Acc::default(); n]);
    let mut t = vec![AxialAcc::default(); g.len() * nk];
    for i in 0..c.len() {
        let e = c.strain[i];
        if !usable(c, i, k_max) || !(e >= window.0 && e <= window.1) {
            continue;
        }
        let kk = (c.k[i] - 3) as usize;
        let j = c.run[i] as usize * nk + kk;
        r[j].push(ratio_of(c, i));
        a[j].push(c.alpha[i]);
        h[j].push(c.h[i]);
        t[g.of(c.run[i]) * nk + kk].push(c.theta_c[i]);
    }
    let mut rows = Vec::new();
    for gi in 0..g.len() {
        let (sides, friction) = g.values(gi);
        for kk in 0..nk {
            let (mut rr, mut aa, mut hh) = (Acc::default(), Acc::default(), Acc::default());
            let mut cells = 0;
            for run in (0..runs.len()).filter(|&x| g.of(x as u32) == gi) {
                let j = run * nk + kk;
                if h[j].n == 0 {
                    continue;
                }
                cells += h[j].n;
                rr.push(r[j].mean());
                aa.push(a[j].mean());
                hh.push(h[j].mean());
            }
            if cells == 0 {
                continue;
            }
            let tt = t[gi * nk + kk];
            rows.push(SteadyRow {
                sides,
                friction,
                k: kk as u32 + 3,
                ratio: rr.mean(),
                ratio_sd: rr.sd(),
                alpha: aa.mean(),
                alpha_sd: aa.sd(),
                h: hh.mean(),
                h_sd: hh.sd(),
                theta_c: tt.mean(),
                theta_c_order: tt.order(),
                cells,
                replicates: hh.n as u32,
            });
        }
    }
    rows
}

/// PDFs of Δθ per k (4 … k_max) and of θc per N, steady state, `bins` bins on [−90°, 90°].
pub fn angle_pdfs(c: &CellTable, g: &Groups, k_max: u32, window: (f64, f64), bins: usize) -> Vec<AnglePdf> {
    let mut dt: Vec<Histogram> = (4..=k_max).map(|_| Histogram::new(-90.0, 90.0, bins)).collect();
    let mut tc: Vec<Histogram> = g.sides.iter().map(|_| Histogram::new(-90.0, 90.0, bins)).collect();
    for i in 0..c.len() {
        let e = c.strain[i];
        if !usable(c, i, k_max) || c.k[i] < 4 || !(e >= window.0 && e <= window.1) {
            continue;
        }
        dt[(c.k[i] - 4) as usize].extend([c.dtheta[i]]);
        tc[g.of_run[c.run[i] as usize].0].extend([c.theta_c[i]]);
    }
    let mut out: Vec<AnglePdf> =
        dt.into_iter().enumerate().filter(|(_, h)| h.total > 0).map(|(i, hist)| AnglePdf { quantity: "dtheta".into(), group: i as u32 + 4, hist }).collect();
    out.extend(tc.into_iter().enumerate().filter(|(_, h)| h.total > 0).map(|(i, hist)| AnglePdf { quantity: "theta_c".into(), group: g.sides[i], hist }));
    out
}

/// 2D histogram of (Δθ, τ/p) over steady-state cells with 4 ≤ k ≤ k_max.
pub fn heatmap(c: &CellTable, k_max: u32, window: (f64, f64), nx: usize, ny: usize) -> Option<Heatmap> {
    let sel: Vec<usize> = (0..c.len())
        .filter(|&i| {
            let e = c.strain[i];
            usable(c, i, k_max) && c.k[i] >= 4 && e >= window.0 && e <= window.1 && c.dtheta[i].is_finite() && c.tau_over_p[i].is_finite()
        })
        .collect();
    if sel.is_empty() {
        return None;
    }
    let mut abs: Vec<f64> = sel.iter().map(|&i| c.tau_over_p[i].abs()).collect();
    let q = ((abs.len() as f64 * 0.995) as usize).min(abs.len() - 1);
    let (_, &mut ymax, _) = abs.select_nth_unstable_by(q, f64::total_cmp);
    let ymax = if ymax > 0.0 { ymax } else { 1.0 };
    let mut counts = vec![0u64; nx * ny];
    let mut inside = 0u64;
    for &i in &sel {
        let x = (c.dtheta[i] + 90.0) / 180.0 * nx as f64;
        let y = (c.tau_over_p[i] + ymax) / (2.0 * ymax) * ny as f64;
        if x >= 0.0 && y >= 0.0 && x <= nx as f64 && y <= ny as f64 {
            let (ix, iy) = ((x as usize).min(nx - 1), (y as usize).min(ny - 1));
            counts[iy * nx + ix] += 1;
            inside += 1;
        }
    }
    Some(Heatmap {
        x_range: [-90.0, 90.0],
        y_range: [-ymax, ymax],
        nx,
        ny,
        freq: counts.iter().map(|&n| n as f64 / inside as f64).collect(),
        cells: inside,
    })
}
