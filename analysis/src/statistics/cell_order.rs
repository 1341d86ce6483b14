//! Cell-order statistics from `frames.parquet` (simple interior cells only, as counted there).
//!
//! - **P(k | N, μ)** in the steady state: per run, P_r(k) = Σ_f n_k(f) / Σ_f n(f) over the frames
//!   f with ε in the window (cells pooled over frames); the table gives the mean over the
//!   replicates of (N, μ) and their sample standard deviation (the replicate spread).
//! - **P(k | N)** = (1/M) Σ_μ P(k | N, μ), the unweighted average over the M frictions; `sd` is
//!   the RMS replicate spread √(⟨sd_μ²⟩_μ) and `se` = √(Σ_μ sd_μ²/R_μ)/M its standard error.
//! - **dP(k | N, μ)/dε**: frames of all replicates of (N, μ) are pooled in strain bins of width
//!   Δε (default 0.005; this boxcar average is the only smoothing), P_i(k) = Σ n_k / Σ n in bin
//!   i at the mean strain ε_i of its frames, then central differences
//!   (P_{i+1} − P_{i−1})/(ε_{i+1} − ε_{i−1}) (one-sided at the ends).

use super::columns::{FrameTable, Runs};
use super::groups::{Acc, Groups, BINS};
use crate::tables::k_label;

/// A row of P(k | N, μ).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PkRow {
    pub sides: u32,
    pub friction: f64,
    /// k label "3" … "11", "12plus".
    pub k: String,
    pub p: f64,
    pub sd: f64,
    pub replicates: u32,
}

/// A row of P(k | N).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PkNRow {
    pub sides: u32,
    pub k: String,
    pub p: f64,
    pub sd: f64,
    pub se: f64,
    pub frictions: u32,
}

/// A row of dP(k | N, μ)/dε.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DpRow {
    pub sides: u32,
    pub friction: f64,
    pub k: String,
    pub strain: f64,
    pub p: f64,
    pub dp_de: f64,
}

/// Steady-state P(k | N, μ), rows ordered by N, μ, k.
pub fn steady_pk(frames: &FrameTable, runs: &Runs, g: &Groups, window: (f64, f64)) -> Vec<PkRow> {
    let mut counts = vec![[0u64; BINS]; runs.len()];
    for i in 0..frames.len() {
        let e = frames.strain[i];
        if e >= window.0 && e <= window.1 {
            let r = frames.run[i] as usize;
            for b in 0..BINS {
                counts[r][b] += frames.counts[b][i] as u64;
            }
        }
    }
    let mut acc = vec![[Acc::default(); BINS]; g.len()];
    for (r, c) in counts.iter().enumerate() {
        let tot: u64 = c.iter().sum();
        if tot == 0 {
            continue;
        }
        let gi = g.of(r as u32);
        for b in 0..BINS {
            acc[gi][b].push(c[b] as f64 / tot as f64);
        }
    }
    let mut rows = Vec::new();
    for (gi, a) in acc.iter().enumerate() {
        if a[0].n == 0 {
            continue;
        }
        let (sides, friction) = g.values(gi);
        for b in 0..BINS {
            rows.push(PkRow { sides, friction, k: k_label(b), p: a[b].mean(), sd: a[b].sd(), replicates: a[b].n as u32 });
        }
    }
    rows
}

/// P(k | N) averaged over μ (rows of [`steady_pk`] grouped by N).
pub fn pk_by_sides(rows: &[PkRow]) -> Vec<PkNRow> {
    let mut out: Vec<PkNRow> = Vec::new();
    let mut sides: Vec<u32> = rows.iter().map(|r| r.sides).collect();
    sides.dedup();
    for s in sides {
        for b in 0..BINS {
            let k = k_label(b);
            let sel: Vec<&PkRow> = rows.iter().filter(|r| r.sides == s && r.k == k).collect();
            let m = sel.len() as f64;
            let p = sel.iter().map(|r| r.p).sum::<f64>() / m;
            let sds: Vec<(f64, u32)> = sel.iter().filter(|r| r.sd.is_finite()).map(|r| (r.sd, r.replicates)).collect();
            let (sd, se) = if sds.is_empty() {
                (f64::NAN, f64::NAN)
            } else {
                let ms = sds.iter().map(|(s, _)| s * s).sum::<f64>() / sds.len() as f64;
                let v = sds.iter().map(|(s, n)| s * s / *n as f64).sum::<f64>();
                (ms.sqrt(), v.sqrt() / m)
            };
            out.push(PkNRow { sides: s, k, p, sd, se, frictions: sel.len() as u32 });
        }
    }
    out
}

/// dP(k | N, μ)/dε with strain bins of width `bin`.
pub fn dp_de(frames: &FrameTable, g: &Groups, bin: f64) -> Vec<DpRow> {
    let emax = frames.strain.iter().copied().filter(|e| e.is_finite()).fold(0.0f64, f64::max);
    let emin = frames.strain.iter().copied().filter(|e| e.is_finite()).fold(0.0f64, f64::min);
    let nb = ((emax - emin) / bin).floor() as usize + 1;
    // Per group and bin: strain sum, frames, counts per k.
    let mut es = vec![vec![(0.0f64, 0u64); nb]; g.len()];
    let mut cs = vec![vec![[0u64; BINS]; nb]; g.len()];
    for i in 0..frames.len() {
        let e = frames.strain[i];
        if !e.is_finite() {
            continue;
        }
        let gi = g.of(frames.run[i]);
        let bi = (((e - emin) / bin).floor() as usize).min(nb - 1);
        es[gi][bi].0 += e;
        es[gi][bi].1 += 1;
        for b in 0..BINS {
            cs[gi][bi][b] += frames.counts[b][i] as u64;
        }
    }
    let mut rows = Vec::new();
    for gi in 0..g.len() {
        let (sides, friction) = g.values(gi);
        // Bins with at least one cell.
        let pts: Vec<(f64, [f64; BINS])> = (0..nb)
            .filter_map(|bi| {
                let tot: u64 = cs[gi][bi].iter().sum();
                (tot > 0).then(|| {
                    let mut p = [0.0; BINS];
                    for b in 0..BINS {
                        p[b] = cs[gi][bi][b] as f64 / tot as f64;
                    }
                    (es[gi][bi].0 / es[gi][bi].1 as f64, p)
                })
            })
            .collect();
        if pts.len() < 2 {
            continue;
        }
        for b in 0..BINS {
            for i in 0..pts.len() {
                let (lo, hi) = (i.saturating_sub(1), (i + 1).min(pts.len() - 1));
                let d = (pts[hi].1[b] - pts[lo].1[b]) / (pts[hi].0 - pts[lo].0);
                rows.push(DpRow { sides, friction, k: k_label(b), strain: pts[i].0, p: pts[i].1[b], dp_de: d });
            }
        }
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> (FrameTable, Runs) {
        // Two replicates of one (N, μ); P(3) rises linearly with strain: n_3 = 100 ε·1000/…
        let mut runs = Runs::default();
        let _ = runs_intern(&mut runs, "a");
        let _ = runs_intern(&mut runs, "b");
        let mut f = FrameTable { counts: vec![Vec::new(); BINS], ..Default::default() };
        for r in 0..2u32 {
            for i in 0..=160 {
                let e = i as f64 * 1e-3;
                f.run.push(r);
                f.frame.push(i);
                f.strain.push(e);
                // P(3) = 0.5 + e (exact in counts of 10000), P(4) = rest.
                let n3 = ((0.5 + e) * 10000.0).round() as u32 + r; // replicate offset
                for b in 0..BINS {
                    f.counts[b].push(match b {
                        0 => n3,
                        1 => 10000 - n3 + r,
                        _ => 0,
                    });
                }
            }
        }
        (f, runs)
    }

    fn runs_intern(r: &mut Runs, id: &str) -> u32 {
        // Runs::intern is private to columns; go through a tiny one-row table instead.
        r.id.push(id.into());
        r.sides.push(5);
        r.friction.push(0.5);
        r.seed.push(r.id.len() as u64);
        r.id.len() as u32 - 1
    }

    #[test]
    fn steady_pk_and_derivative() {
        let (f, runs) = table();
        let g = Groups::new(&runs);
        let rows = steady_pk(&f, &runs, &g, (0.08, 0.16));
        let p3 = rows.iter().find(|r| r.k == "3").unwrap();
        // Mean of 0.5 + ε over ε = 0.080 … 0.160 is 0.62.
        assert!((p3.p - 0.62).abs() < 1e-3, "{p3:?}");
        assert_eq!(p3.replicates, 2);
        let s: f64 = rows.iter().map(|r| r.p).sum();
        assert!((s - 1.0).abs() < 1e-12);
        let byn = pk_by_sides(&rows);
        assert_eq!(byn.iter().find(|r| r.k == "3").unwrap().p, p3.p);
        let d = dp_de(&f, &g, 0.005);
        for r in d.iter().filter(|r| r.k == "3") {
            assert!((r.dp_de - 1.0).abs() < 0.02, "{r:?}");
        }
        for r in d.iter().filter(|r| r.k == "5") {
            assert_eq!(r.dp_de, 0.0);
        }
    }
}
