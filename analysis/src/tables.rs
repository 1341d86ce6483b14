//! Step 10 — columns → Polars DataFrames → Parquet, and `summary.json`.
//!
//! Three tables, one row group per flushed batch, shared by all runs of one `cells analyze`
//! call (each run flushes whole batches under a lock; rows of different runs may interleave by
//! batch; sort by `run, frame` when order matters). Units SI; angles in degrees; stresses 2D
//! [N/m], compression positive. Run-constant columns: `run` (file stem), `sides` (N), `friction`
//! (μ), `seed`.
//!
//! **cells.parquet** — a row per interior cell per analysed frame: `frame`, `time` [s],
//! `strain` ε [-], `cell` (index in the frame), `k` (order), `area` (Σ_p A_pc, quadron area
//! [m²]), `polygon_area` (contact polygon [m²]), `cx`, `cy` (centroid ρ_c [m]), `sxx`, `sxy`,
//! `syy` (σ_c, Eq. 3 [N/m]), `s1` ≥ `s2` (principal [N/m]), `p` = (σ1+σ2)/2 [N/m],
//! `h` = (σ1−σ2)/(σ1+σ2) [-], `ratio` = σ1/σ2 [-], `theta_s` (major principal axis [deg]),
//! `alpha` (ellipse aspect ratio ≥ 1, NaN for k = 3), `theta_c` (ellipse major axis [deg]),
//! `ellipse_a`, `ellipse_b` (semi-axes [m]), `dtheta` = θc − θs in (−90°, 90°] [deg], `tau` [-],
//! `tau_over_p` [m/N], `flags` (bit set: 1 non-simple, 2 repeated grain, 4 ellipse fallback,
//! 8 no ellipse, 16 σ2 ≤ 0, 32 a grain's A_p lacks an outer-face quadron; see [`crate::cells`]).
//!
//! **frames.parquet** — a row per analysed frame: `frame`, `time`, `phase` (quadron.Phase),
//! `strain`, `wall_left|right|bottom|top` [m], `pressure_left|right|bottom|top` [N/m] (as
//! recorded in /walls), `grains`, `rattlers`, `rattler_fraction`, `contacts_gg`,
//! `contacts_wall` (kept contacts), `z` = (2 E_gg + E_wall)/N_kept, `z_gg` = 2 E_gg/N_kept,
//! `cells` (interior), `wall_cells`, `outer_faces`, `non_simple`, `n_k3` … `n_k11`, `n_k12plus`
//! (simple cells by order) and `p_k3` … `p_k12plus` (P(k) over simple cells), `mean_k` (over all
//! interior cells), `k_bulk` = 2z/(z−2), `k_predicted` (with boundary terms), `k_boundary` (L),
//! `components` (C of the grain graph), `euler_v`, `euler_e`, `euler_w`, `euler_c`, `euler_ok`,
//! `identity_residual` (relative residual of the boundary identity), `mean_sxx|sxy|syy`
//! (Σ_p A_p σ_p / area_total [N/m]), `boundary_sxx|sxy|syy` (Σ_wall P ⊗ F / box area [N/m]),
//! `area_total` (Σ_p A_p + wall parts of wall cells [m²]), `box_area` [m²].
//!
//! **grains.parquet** — a row per grain per analysed frame: `frame`, `time`, `strain`, `id`,
//! `rattler`, `contacts` (kept), `touches_outer`, `a_p` [m²], `sxx`, `sxy`, `syy` (σ_p [N/m],
//! NaN for rattlers).
//!
//! **summary.json** — per run: steady-state window, frames in it, P(k), mean h, σ1/σ2 and α per
//! k, overall mean h, damage report if the file was truncated ([`RunSummary`]).

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use polars::prelude::*;

use crate::cells::NON_SIMPLE;
use crate::frame_analysis::{CellColumns, FrameResult, GrainColumns, K_BINS, K_MAX};
use crate::{Error, Result};

/// Run-constant metadata written with every row.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct RunMeta {
    /// Run id (file stem).
    pub run: String,
    /// Input file.
    pub path: PathBuf,
    /// Polygon sides N.
    pub sides: u32,
    /// Friction μ.
    pub friction: f64,
    /// Seed.
    pub seed: u64,
    /// Confining pressure P0 [N/m].
    pub pressure: f64,
}

/// Names of the P(k) bins: "3" … "11", "12+".
pub fn k_label(bin: usize) -> String {
    if bin + 3 >= K_MAX { format!("{K_MAX}plus") } else { format!("{}", bin + 3) }
}

fn perr(table: &'static str) -> impl Fn(PolarsError) -> Error {
    move |source| Error::Polars { table, source }
}

fn meta_cols(meta: &RunMeta, h: usize) -> Vec<Column> {
    vec![
        Column::new_scalar("run".into(), Scalar::from(PlSmallStr::from(meta.run.as_str())), h),
        Column::new_scalar("sides".into(), Scalar::from(meta.sides), h),
        Column::new_scalar("friction".into(), Scalar::from(meta.friction), h),
        Column::new_scalar("seed".into(), Scalar::from(meta.seed), h),
    ]
}

/// Buffered rows of one run, flushed as DataFrames.
#[derive(Default)]
pub struct RunBuffers {
    pub meta: RunMeta,
    frames: Vec<crate::frame_analysis::FrameRow>,
    cell_frame: Vec<u64>,
    cell_time: Vec<f64>,
    cell_strain: Vec<f64>,
    cell_index: Vec<u32>,
    cells: CellColumns,
    grain_frame: Vec<u64>,
    grain_time: Vec<f64>,
    grain_strain: Vec<f64>,
    grains: GrainColumns,
    /// Write grains.parquet rows.
    pub with_grains: bool,
}

macro_rules! extend {
    ($dst:expr, $src:expr, $($f:ident),+) => { $( $dst.$f.extend_from_slice(&$src.$f); )+ };
}

impl RunBuffers {
    /// New buffers for a run.
    pub fn new(meta: RunMeta, with_grains: bool) -> Self {
        RunBuffers { meta, with_grains, ..Default::default() }
    }

    /// Rows buffered (cells + grains + frames).
    pub fn rows(&self) -> usize {
        self.cells.len() + self.grains.id.len() + self.frames.len()
    }

    /// Append one frame's results.
    pub fn push(&mut self, r: &FrameResult) {
        let row = &r.row;
        let nc = r.cells.len();
        self.cell_frame.extend(std::iter::repeat_n(row.frame, nc));
        self.cell_time.extend(std::iter::repeat_n(row.time, nc));
        self.cell_strain.extend(std::iter::repeat_n(row.strain, nc));
        self.cell_index.extend(0..nc as u32);
        extend!(self.cells, r.cells, k, area, polygon_area, cx, cy, sxx, sxy, syy, s1, s2, p, h, ratio, theta_s, alpha, theta_c, ell_a, ell_b, dtheta, tau, tau_over_p, flags);
        if self.with_grains {
            let ng = r.grains.id.len();
            self.grain_frame.extend(std::iter::repeat_n(row.frame, ng));
            self.grain_time.extend(std::iter::repeat_n(row.time, ng));
            self.grain_strain.extend(std::iter::repeat_n(row.strain, ng));
            extend!(self.grains, r.grains, id, rattler, contacts, touches_outer, a_p, sxx, sxy, syy);
        }
        self.frames.push(row.clone());
    }

    /// The buffered cells as a DataFrame (and clear them).
    pub fn take_cells(&mut self) -> Result<DataFrame> {
        let h = self.cells.len();
        let c = std::mem::take(&mut self.cells);
        let mut cols = meta_cols(&self.meta, h);
        cols.push(Column::new("frame".into(), std::mem::take(&mut self.cell_frame)));
        cols.push(Column::new("time".into(), std::mem::take(&mut self.cell_time)));
        cols.push(Column::new("strain".into(), std::mem::take(&mut self.cell_strain)));
        cols.push(Column::new("cell".into(), std::mem::take(&mut self.cell_index)));
        cols.push(Column::new("k".into(), c.k));
        for (name, v) in [
            ("area", c.area),
            ("polygon_area", c.polygon_area),
            ("cx", c.cx),
            ("cy", c.cy),
            ("sxx", c.sxx),
            ("sxy", c.sxy),
            ("syy", c.syy),
            ("s1", c.s1),
            ("s2", c.s2),
            ("p", c.p),
            ("h", c.h),
            ("ratio", c.ratio),
            ("theta_s", c.theta_s),
            ("alpha", c.alpha),
            ("theta_c", c.theta_c),
            ("ellipse_a", c.ell_a),
            ("ellipse_b", c.ell_b),
            ("dtheta", c.dtheta),
            ("tau", c.tau),
            ("tau_over_p", c.tau_over_p),
        ] {
            cols.push(Column::new(name.into(), v));
        }
        cols.push(Column::new("flags".into(), c.flags.iter().map(|&f| f as u32).collect::<Vec<u32>>()));
        DataFrame::new(h, cols).map_err(perr("cells"))
    }

    /// The buffered grains as a DataFrame (and clear them).
    pub fn take_grains(&mut self) -> Result<DataFrame> {
        let g = std::mem::take(&mut self.grains);
        let h = g.id.len();
        let mut cols = meta_cols(&self.meta, h);
        cols.push(Column::new("frame".into(), std::mem::take(&mut self.grain_frame)));
        cols.push(Column::new("time".into(), std::mem::take(&mut self.grain_time)));
        cols.push(Column::new("strain".into(), std::mem::take(&mut self.grain_strain)));
        cols.push(Column::new("id".into(), g.id));
        cols.push(Column::new("rattler".into(), g.rattler));
        cols.push(Column::new("contacts".into(), g.contacts));
        cols.push(Column::new("touches_outer".into(), g.touches_outer));
        cols.push(Column::new("a_p".into(), g.a_p));
        cols.push(Column::new("sxx".into(), g.sxx));
        cols.push(Column::new("sxy".into(), g.sxy));
        cols.push(Column::new("syy".into(), g.syy));
        DataFrame::new(h, cols).map_err(perr("grains"))
    }

    /// The buffered frame rows as a DataFrame (and clear them).
    pub fn take_frames(&mut self) -> Result<DataFrame> {
        let f = std::mem::take(&mut self.frames);
        let h = f.len();
        let mut cols = meta_cols(&self.meta, h);
        macro_rules! col {
            ($name:expr, $e:expr) => {
                cols.push(Column::new($name.into(), f.iter().map($e).collect::<Vec<_>>()))
            };
        }
        col!("frame", |r| r.frame);
        col!("time", |r| r.time);
        col!("phase", |r| r.phase);
        col!("strain", |r| r.strain);
        for (a, name) in ["left", "right", "bottom", "top"].iter().enumerate() {
            col!(format!("wall_{name}"), |r| r.walls[a]);
        }
        for (a, name) in ["left", "right", "bottom", "top"].iter().enumerate() {
            col!(format!("pressure_{name}"), |r| r.pressures[a]);
        }
        col!("grains", |r| r.grains);
        col!("rattlers", |r| r.rattlers);
        col!("rattler_fraction", |r| r.rattler_fraction);
        col!("contacts_gg", |r| r.contacts_gg);
        col!("contacts_wall", |r| r.contacts_wall);
        col!("z", |r| r.z);
        col!("z_gg", |r| r.z_gg);
        col!("cells", |r| r.cells);
        col!("wall_cells", |r| r.wall_cells);
        col!("outer_faces", |r| r.outer_faces);
        col!("non_simple", |r| r.non_simple);
        for b in 0..K_BINS {
            col!(format!("n_k{}", k_label(b)), |r| r.k_counts[b]);
        }
        for b in 0..K_BINS {
            col!(format!("p_k{}", k_label(b)), |r| {
                let s: u32 = r.k_counts.iter().sum();
                if s == 0 { f64::NAN } else { r.k_counts[b] as f64 / s as f64 }
            });
        }
        col!("mean_k", |r| r.mean_k);
        col!("k_bulk", |r| r.k_bulk);
        col!("k_predicted", |r| r.k_predicted);
        col!("k_boundary", |r| r.k_relation.boundary as u32);
        col!("components", |r| r.k_relation.components as u32);
        col!("euler_v", |r| r.euler.vertices as u32);
        col!("euler_e", |r| r.euler.edges as u32);
        col!("euler_w", |r| r.euler.walks as u32);
        col!("euler_c", |r| r.euler.components as u32);
        col!("euler_ok", |r| r.euler_ok);
        col!("identity_residual", |r| r.identity_residual);
        for (a, name) in ["sxx", "sxy", "syy"].iter().enumerate() {
            col!(format!("mean_{name}"), |r| r.mean_stress[a]);
        }
        for (a, name) in ["sxx", "sxy", "syy"].iter().enumerate() {
            col!(format!("boundary_{name}"), |r| r.boundary_stress[a]);
        }
        col!("area_total", |r| r.area_total);
        col!("box_area", |r| r.box_area);
        DataFrame::new(h, cols).map_err(perr("frames"))
    }
}

/// One Parquet file written batch by batch.
pub struct ParquetSink {
    path: PathBuf,
    table: &'static str,
    writer: Mutex<Option<polars::io::parquet::write::BatchedWriter<File>>>,
}

impl ParquetSink {
    /// Create (truncate) `dir/<table>.parquet`; the schema is taken from the first batch.
    pub fn new(dir: &Path, table: &'static str) -> Self {
        ParquetSink { path: dir.join(format!("{table}.parquet")), table, writer: Mutex::new(None) }
    }

    /// Path of the file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Write one batch (a row group).
    pub fn write(&self, df: &DataFrame) -> Result<()> {
        let mut guard = self.writer.lock().expect("parquet writer poisoned");
        if guard.is_none() {
            let file = File::create(&self.path).map_err(|source| Error::Io { path: self.path.clone(), source })?;
            let w = ParquetWriter::new(file)
                .with_compression(ParquetCompression::Lz4Raw)
                .set_parallel(false)
                .batched(df.schema())
                .map_err(perr(self.table))?;
            *guard = Some(w);
        }
        if df.height() > 0 {
            guard.as_mut().unwrap().write_batch(df).map_err(perr(self.table))?;
        }
        Ok(())
    }

    /// Finish the file (footer). A sink that never saw a batch writes nothing.
    pub fn finish(&self) -> Result<()> {
        if let Some(w) = self.writer.lock().expect("parquet writer poisoned").take() {
            w.finish().map_err(perr(self.table))?;
        }
        Ok(())
    }
}

/// The three tables of an analysis.
pub struct Sinks {
    pub cells: ParquetSink,
    pub frames: ParquetSink,
    pub grains: ParquetSink,
}

impl Sinks {
    /// Sinks in `dir`.
    pub fn new(dir: &Path) -> Self {
        Sinks { cells: ParquetSink::new(dir, "cells"), frames: ParquetSink::new(dir, "frames"), grains: ParquetSink::new(dir, "grains") }
    }

    /// Flush a run's buffers.
    pub fn flush(&self, b: &mut RunBuffers) -> Result<()> {
        if !b.frames.is_empty() {
            self.cells.write(&b.take_cells()?)?;
            if b.with_grains {
                self.grains.write(&b.take_grains()?)?;
            }
            self.frames.write(&b.take_frames()?)?;
        }
        Ok(())
    }

    /// Finish all files.
    pub fn finish(&self) -> Result<()> {
        self.cells.finish()?;
        self.frames.finish()?;
        self.grains.finish()
    }
}

/// Per-k means in the steady-state window.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct PerK {
    /// Cell order label ("3" … "11", "12plus").
    pub k: String,
    /// Simple cells of this order in the window.
    pub cells: u64,
    /// P(k) over simple cells in the window.
    pub p: f64,
    /// Mean h, mean σ1/σ2 (cells with σ2 > 0), mean α (k ≥ 4, fitted cells).
    pub mean_h: Option<f64>,
    pub mean_ratio: Option<f64>,
    pub mean_alpha: Option<f64>,
}

/// `summary.json` entry of one run.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct RunSummary {
    pub meta: RunMeta,
    /// Steady-state strain window [ε0, ε1] used.
    pub window: [f64; 2],
    /// Frames analysed, and those in the window.
    pub frames: u64,
    pub frames_in_window: u64,
    /// Interior cells in the window (simple ones counted in `per_k`).
    pub cells_in_window: u64,
    pub per_k: Vec<PerK>,
    /// Mean h over all simple cells in the window.
    pub mean_h: Option<f64>,
    /// Frames without any interior cell, frames failing Euler's relation.
    pub frames_without_cells: u64,
    pub frames_failing_euler: u64,
    /// What was lost if the file is truncated or corrupt.
    pub damage: Option<String>,
    /// Analysis options.
    pub options: crate::frame_analysis::Options,
}

/// Accumulates a [`RunSummary`] frame by frame (bounded memory).
#[derive(Clone, Debug, Default)]
pub struct SummaryAcc {
    pub s: RunSummary,
    n: [u64; K_BINS],
    h: [(f64, u64); K_BINS],
    ratio: [(f64, u64); K_BINS],
    alpha: [(f64, u64); K_BINS],
}

impl SummaryAcc {
    /// New accumulator.
    pub fn new(meta: RunMeta, window: [f64; 2], options: crate::frame_analysis::Options) -> Self {
        SummaryAcc { s: RunSummary { meta, window, options, ..Default::default() }, ..Default::default() }
    }

    /// Add one frame.
    pub fn push(&mut self, r: &FrameResult) {
        self.s.frames += 1;
        if r.cells.is_empty() {
            self.s.frames_without_cells += 1;
        }
        if !r.row.euler_ok {
            self.s.frames_failing_euler += 1;
        }
        let e = r.row.strain;
        if !(e >= self.s.window[0] && e <= self.s.window[1]) {
            return;
        }
        self.s.frames_in_window += 1;
        let c = &r.cells;
        self.s.cells_in_window += c.len() as u64;
        for i in 0..c.len() {
            if c.flags[i] & NON_SIMPLE != 0 {
                continue;
            }
            let b = (c.k[i] as usize).clamp(3, K_MAX) - 3;
            self.n[b] += 1;
            if c.h[i].is_finite() {
                self.h[b].0 += c.h[i];
                self.h[b].1 += 1;
            }
            if c.s2[i] > 0.0 && c.ratio[i].is_finite() {
                self.ratio[b].0 += c.ratio[i];
                self.ratio[b].1 += 1;
            }
            if c.alpha[i].is_finite() {
                self.alpha[b].0 += c.alpha[i];
                self.alpha[b].1 += 1;
            }
        }
    }

    /// Finish the summary.
    pub fn finish(mut self, damage: Option<String>) -> RunSummary {
        let total: u64 = self.n.iter().sum();
        let mean = |(s, n): (f64, u64)| if n > 0 { Some(s / n as f64) } else { None };
        self.s.per_k = (0..K_BINS)
            .map(|b| PerK {
                k: k_label(b),
                cells: self.n[b],
                p: if total > 0 { self.n[b] as f64 / total as f64 } else { f64::NAN },
                mean_h: mean(self.h[b]),
                mean_ratio: mean(self.ratio[b]),
                mean_alpha: mean(self.alpha[b]),
            })
            .collect();
        let (hs, hn) = self.h.iter().fold((0.0, 0u64), |a, x| (a.0 + x.0, a.1 + x.1));
        self.s.mean_h = mean((hs, hn));
        self.s.damage = damage;
        self.s
    }
}
