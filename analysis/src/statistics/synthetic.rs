//! A synthetic analysed campaign with known structure, written as `cells.parquet` and
//! `frames.parquet` with the column names of [`super::columns::names`] (tests, benchmark).
//!
//! Per run (N, μ, replicate): `frames` frames at ε = i·ε_max/(frames−1); `cells` cells per
//! frame. The cell order follows P(k; ε) = P_ss(k) + (P_0(k) − P_ss(k)) e^{−ε/0.02}, with
//! P_ss ∝ w^{k−3}, w = 0.35 + 0.05 μ^{1/4} + 1/N, and P_0 ∝ 0.3^{k−3} (so dP/dε → 0 in the
//! steady state). h = h̄_k(μ) · X with X ~ Weibull(m, unit mean) and h̄_k(μ) = 0.12 + 0.02 k +
//! 0.01 ln(1+μ) (X capped so h < 0.98); p = P0 = 2e4 N/m, σ1,2 = p(1 ± h). For k ≥ 4:
//! α = 1 + 0.1 k · E (E ~ Exp(1)), θc = 90° + 25° · Z, θs = 90° + 15° · Z' (Z, Z' ~ N(0,1)),
//! Δθ wrapped to (−90°, 90°], τ = h sin 2Δθ / 2; k = 3 has NaN ellipse columns. 1 % of the
//! cells are flagged non-simple. A SplitMix64 generator seeded by `seed` makes it
//! reproducible.

use std::f64::consts::PI;
use std::fs::File;
use std::path::Path;

use polars::prelude::*;

use super::columns::names::*;
use super::columns::NON_SIMPLE;
use crate::frame_analysis::{K_BINS, K_MAX};

/// Shape of the synthetic campaign.
#[derive(Clone, Debug)]
pub struct SyntheticSpec {
    pub sides: Vec<u32>,
    pub friction: Vec<f64>,
    pub replicates: u32,
    pub frames: usize,
    pub cells: usize,
    pub strain_max: f64,
    /// Weibull shape m of h/h̄_k.
    pub m: f64,
    pub seed: u64,
}

impl SyntheticSpec {
    /// The paper's grid (4 × 5 × 5 = 100 runs) with a quick-preset-sized packing (≈450 interior
    /// cells per frame, 161 frames to ε = 0.16).
    pub fn paper_grid() -> Self {
        SyntheticSpec { sides: vec![5, 6, 13, 64], friction: vec![0.01, 0.1, 0.5, 1.0, 10.0], replicates: 5, frames: 161, cells: 450, strain_max: 0.16, m: 3.1, seed: 1 }
    }
    /// A small campaign for tests: 2 N × 2 μ × 2 replicates.
    pub fn small() -> Self {
        SyntheticSpec { sides: vec![5, 64], friction: vec![0.1, 1.0], replicates: 2, frames: 41, cells: 120, strain_max: 0.16, m: 3.1, seed: 7 }
    }
    /// Number of runs.
    pub fn runs(&self) -> usize {
        self.sides.len() * self.friction.len() * self.replicates as usize
    }
}

/// SplitMix64 (the generator of [`crate::bench::SplitMix`]) with the samplers the synthetic
/// campaign needs.
pub struct Rng(crate::bench::SplitMix);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(crate::bench::SplitMix(seed))
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }
    /// Uniform in (0, 1).
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        (-2.0 * self.uniform().ln()).sqrt() * (2.0 * PI * self.uniform()).cos()
    }
}

/// Steady-state P(k) of the synthetic model (bins k = 3 … 11, 12+).
pub fn p_steady(sides: u32, mu: f64) -> [f64; K_BINS] {
    geometric(0.35 + 0.05 * mu.powf(0.25) + 1.0 / sides as f64)
}

fn geometric(w: f64) -> [f64; K_BINS] {
    let mut p = [0.0; K_BINS];
    for (b, v) in p.iter_mut().enumerate() {
        *v = w.powi(b as i32);
    }
    let s: f64 = p.iter().sum();
    p.map(|v| v / s)
}

/// Mean h of order k at friction μ in the synthetic model.
pub fn mean_h(k: u32, mu: f64) -> f64 {
    0.12 + 0.02 * k as f64 + 0.01 * (1.0 + mu).ln()
}

fn wrap90(d: f64) -> f64 {
    let mut x = (d + 90.0).rem_euclid(180.0) - 90.0;
    if x <= -90.0 {
        x += 180.0;
    }
    x
}

/// Write `dir/cells.parquet` and `dir/frames.parquet`; returns the number of cell rows.
pub fn write(spec: &SyntheticSpec, dir: &Path) -> PolarsResult<usize> {
    std::fs::create_dir_all(dir)?;
    let mut cw: Option<polars::io::parquet::write::BatchedWriter<File>> = None;
    let mut fw: Option<polars::io::parquet::write::BatchedWriter<File>> = None;
    let mut rows = 0;
    let lam = 1.0 / statrs::function::gamma::gamma(1.0 + 1.0 / spec.m);
    let p0 = geometric(0.3);
    let mut rng = Rng::new(spec.seed);
    for &n in &spec.sides {
        for &mu in &spec.friction {
            for rep in 0..spec.replicates {
                let id = format!("N{n}_mu{mu}_r{rep}");
                let seed = rng.next_u64() % 1_000_000;
                let pss = p_steady(n, mu);
                let mut c: [Vec<f64>; 10] = Default::default(); // strain h ratio s2 p alpha theta_c dtheta tau_over_p (+spare)
                let (mut ck, mut cf, mut cfl) = (Vec::new(), Vec::new(), Vec::new());
                let (mut fs, mut ff) = (Vec::new(), Vec::new());
                let mut fk: Vec<Vec<u32>> = vec![Vec::new(); K_BINS];
                for fi in 0..spec.frames {
                    let e = spec.strain_max * fi as f64 / (spec.frames.max(2) - 1) as f64;
                    let relax = (-e / 0.02).exp();
                    let mut cdf = [0.0; K_BINS];
                    let mut acc = 0.0;
                    for b in 0..K_BINS {
                        acc += pss[b] + (p0[b] - pss[b]) * relax;
                        cdf[b] = acc;
                    }
                    let mut counts = [0u32; K_BINS];
                    for _ in 0..spec.cells {
                        let u = rng.uniform() * acc;
                        let b = cdf.iter().position(|&x| u < x).unwrap_or(K_BINS - 1);
                        let k = if b == K_BINS - 1 { K_MAX as u32 + (rng.uniform() * 3.0) as u32 } else { b as u32 + 3 };
                        let flag = if rng.uniform() < 0.01 { NON_SIMPLE } else { 0 };
                        if flag == 0 {
                            counts[b] += 1;
                        }
                        let x = (lam * (-rng.uniform().ln()).powf(1.0 / spec.m)).min(0.98 / mean_h(k, mu));
                        let h = mean_h(k, mu) * x;
                        let p = 2e4;
                        let (alpha, tc, dt) = if k >= 4 {
                            let tc = wrap90(90.0 + 25.0 * rng.normal());
                            let ts = wrap90(90.0 + 15.0 * rng.normal());
                            (1.0 + 0.1 * k as f64 * -rng.uniform().ln(), tc, wrap90(tc - ts))
                        } else {
                            (f64::NAN, f64::NAN, f64::NAN)
                        };
                        let tau = h * (2.0 * dt.to_radians()).sin() / 2.0;
                        for (v, x) in c.iter_mut().zip([e, h, (1.0 + h) / (1.0 - h), p * (1.0 - h), p, alpha, tc, dt, tau / p, 0.0]) {
                            v.push(x);
                        }
                        ck.push(k);
                        cf.push(fi as u64);
                        cfl.push(flag);
                    }
                    fs.push(e);
                    ff.push(fi as u64);
                    for b in 0..K_BINS {
                        fk[b].push(counts[b]);
                    }
                }
                let h = ck.len();
                rows += h;
                let meta = |h: usize| {
                    vec![
                        Column::new_scalar(RUN.into(), Scalar::from(PlSmallStr::from(id.as_str())), h),
                        Column::new_scalar(SIDES.into(), Scalar::from(n), h),
                        Column::new_scalar(FRICTION.into(), Scalar::from(mu), h),
                        Column::new_scalar(SEED.into(), Scalar::from(seed), h),
                    ]
                };
                let mut cols = meta(h);
                let [s, hh, ra, s2, p, al, tc, dt, tp, _] = c;
                cols.push(Column::new(FRAME.into(), cf));
                cols.push(Column::new(STRAIN.into(), s));
                cols.push(Column::new(K.into(), ck));
                for (name, v) in [(H, hh), (RATIO, ra), (S2, s2), (P, p), (ALPHA, al), (THETA_C, tc), (DTHETA, dt), (TAU_OVER_P, tp)] {
                    cols.push(Column::new(name.into(), v));
                }
                cols.push(Column::new(FLAGS.into(), cfl));
                let cdf = DataFrame::new(h, cols)?;
                let mut fcols = meta(fs.len());
                fcols.push(Column::new(FRAME.into(), ff));
                fcols.push(Column::new(STRAIN.into(), fs.clone()));
                for (b, v) in fk.into_iter().enumerate() {
                    fcols.push(Column::new(n_k(b).into(), v));
                }
                let fdf = DataFrame::new(fs.len(), fcols)?;
                for (w, df, name) in [(&mut cw, &cdf, "cells"), (&mut fw, &fdf, "frames")] {
                    if w.is_none() {
                        let f = File::create(dir.join(format!("{name}.parquet")))?;
                        // The compression `cells analyze` writes (crate::tables::ParquetSink).
                        *w = Some(ParquetWriter::new(f).with_compression(ParquetCompression::Lz4Raw).batched(df.schema())?);
                    }
                    w.as_mut().unwrap().write_batch(df)?;
                }
            }
        }
    }
    for w in [cw, fw].into_iter().flatten() {
        w.finish()?;
    }
    Ok(rows)
}
