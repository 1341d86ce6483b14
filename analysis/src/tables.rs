//! Step 10 — columns → Polars DataFrames → Parquet, and `summary.json`.
//!
//! Per-row physical values (cells and grains) are Float32 — the recorded positions and forces are
//! f32 — while `time`, `strain` and all of frames.parquet are Float64. An undefined Float32 value
//! is **null** (NaN in the analysis: e.g. no ellipse for a k = 3 cell or a failed fit, no stress
//! for a rattler), so polars' and pyarrow's aggregates skip it; pandas reads it as NaN.
//! Pages uncompressed but for the run-constant columns (lz4) and frames.parquet (lz4), no column
//! statistics (both for write speed; see [`crate::table_pages`]);
//! the cells and grains rows of each frame are encoded into Parquet pages on the worker that
//! analysed it ([`crate::table_pages`]: encodings and codecs explained there). Three tables, one
//! row group per flushed batch, shared by all runs of one `cells analyze` call (each run flushes
//! whole batches under a lock; rows of different runs may interleave by batch; sort by
//! `run, frame` when order matters). Units SI; angles in degrees; stresses 2D
//! [N/m], compression positive. Run-constant columns: `run` (file stem), `sides` (N), `friction`
//! (μ), `seed`.
//!
//! **cells.parquet** — a row per interior cell per analysed frame: `frame`, `time` \[s\],
//! `strain` ε [-], `k` (order), `area` (Σ_p A_pc, quadron area \[m²\]), `cx`, `cy` (centroid ρ_c
//! \[m\]), `sxx`, `sxy`,
//! `syy` (σ_c, Eq. 3 [N/m]), `s1` ≥ `s2` (principal [N/m]), `p` = (σ1+σ2)/2 [N/m],
//! `h` = (σ1−σ2)/(σ1+σ2) [-], `ratio` = σ1/σ2 [-], `theta_s` (major principal axis \[deg\]),
//! `alpha` (ellipse aspect ratio ≥ 1, null for k = 3), `theta_c` (ellipse major axis \[deg\]),
//! `dtheta` = θc − θs in (−90°, 90°] \[deg\], `tau` [-],
//! `tau_over_p` [m/N], `flags` (bit set: 1 non-simple, 2 repeated grain, 4 ellipse fallback,
//! 8 no ellipse, 16 σ2 ≤ 0, 32 a grain's A_p lacks an outer-face quadron; see [`crate::cells`]).
//!
//! **frames.parquet** — a row per analysed frame: `frame`, `time`, `phase` (quadron.Phase),
//! `strain`, `wall_left|right|bottom|top` \[m\], `pressure_left|right|bottom|top` [N/m] (as
//! recorded in /walls), `grains`, `rattlers`, `rattler_fraction`, `contacts_gg`,
//! `contacts_wall` (kept contacts), `z` = (2 E_gg + E_wall)/N_kept, `z_gg` = 2 E_gg/N_kept,
//! `cells` (interior), `wall_cells`, `outer_faces`, `non_simple`, `n_k3` … `n_k11`, `n_k12plus`
//! (simple cells by order) and `p_k3` … `p_k12plus` (P(k) over simple cells), `mean_k` (over all
//! interior cells), `k_bulk` = 2z/(z−2), `k_predicted` (with boundary terms), `k_boundary` (L),
//! `components` (C of the grain graph), `euler_v`, `euler_e`, `euler_w`, `euler_c`, `euler_ok`,
//! `identity_residual` (relative residual of the boundary identity), `mean_sxx|sxy|syy`
//! (Σ_p A_p σ_p / area_total [N/m]), `boundary_sxx|sxy|syy` (Σ_wall P ⊗ F / box area [N/m]),
//! `area_total` (Σ_p A_p + wall parts of wall cells \[m²\]), `box_area` \[m²\].
//!
//! **grains.parquet** — a row per grain per analysed frame: `frame`, `time`, `strain`, `id`,
//! `rattler`, `contacts` (kept), `touches_outer`, `a_p` \[m²\], `sxx`, `sxy`, `syy` (σ_p [N/m],
//! null for rattlers).
//!
//! **summary.json** — per run: see [`crate::summary`].

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{LazyLock, Mutex};

use polars::prelude::*;

use polars_parquet::write::CompressedPage;

use crate::frame_analysis::{CellColumns, FrameResult, GrainColumns, K_BINS, K_MAX};
use crate::table_pages::{self, TableLayout, TablePages, Values};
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

/// Float32 cell columns, in table order (name, getter).
const CELL_F32: [(&str, fn(&CellColumns) -> &Vec<f64>); 17] = [
    ("area", |c| &c.area),
    ("cx", |c| &c.cx),
    ("cy", |c| &c.cy),
    ("sxx", |c| &c.sxx),
    ("sxy", |c| &c.sxy),
    ("syy", |c| &c.syy),
    ("s1", |c| &c.s1),
    ("s2", |c| &c.s2),
    ("p", |c| &c.p),
    ("h", |c| &c.h),
    ("ratio", |c| &c.ratio),
    ("theta_s", |c| &c.theta_s),
    ("alpha", |c| &c.alpha),
    ("theta_c", |c| &c.theta_c),
    ("dtheta", |c| &c.dtheta),
    ("tau", |c| &c.tau),
    ("tau_over_p", |c| &c.tau_over_p),
];

/// Float32 grain columns, in table order.
const GRAIN_F32: [(&str, fn(&GrainColumns) -> &Vec<f64>); 4] =
    [("a_p", |g| &g.a_p), ("sxx", |g| &g.sxx), ("sxy", |g| &g.sxy), ("syy", |g| &g.syy)];

/// The columns every cells and grains row starts with: run constants, then frame constants.
fn leading_fields() -> Vec<Field> {
    [
        ("run", DataType::String),
        ("sides", DataType::UInt32),
        ("friction", DataType::Float64),
        ("seed", DataType::UInt64),
        ("frame", DataType::UInt64),
        ("time", DataType::Float64),
        ("strain", DataType::Float64),
    ]
    .into_iter()
    .map(|(n, t)| Field::new(n.into(), t))
    .collect()
}

fn leading_values<'a>(meta: &'a RunMeta, r: &FrameResult) -> [Values<'a>; 7] {
    [
        Values::Str(&meta.run),
        Values::U32(meta.sides),
        Values::F64(meta.friction),
        Values::U64(meta.seed),
        Values::U64(r.row.frame),
        Values::F64(r.row.time),
        Values::F64(r.row.strain),
    ]
}

/// Layout of cells.parquet: `k` and `flags` (UInt32) are delta-encoded, the f32 columns Float32.
static CELLS: LazyLock<TableLayout> = LazyLock::new(|| {
    let mut f = leading_fields();
    f.push(Field::new("k".into(), DataType::UInt32));
    f.extend(CELL_F32.iter().map(|(n, _)| Field::new((*n).into(), DataType::Float32)));
    f.push(Field::new("flags".into(), DataType::UInt32));
    TableLayout::new(Schema::from_iter(f)).expect("the cells schema has a Parquet layout")
});

/// Layout of grains.parquet: `id` and `contacts` (UInt32) are delta-encoded.
static GRAINS: LazyLock<TableLayout> = LazyLock::new(|| {
    let mut f = leading_fields();
    f.push(Field::new("id".into(), DataType::UInt32));
    f.push(Field::new("rattler".into(), DataType::Boolean));
    f.push(Field::new("contacts".into(), DataType::UInt32));
    f.push(Field::new("touches_outer".into(), DataType::Boolean));
    f.extend(GRAIN_F32.iter().map(|(n, _)| Field::new((*n).into(), DataType::Float32)));
    TableLayout::new(Schema::from_iter(f)).expect("the grains schema has a Parquet layout")
});

/// One frame's rows of cells.parquet and grains.parquet as Parquet pages (see
/// [`crate::table_pages`]); built on the analysis worker that analysed the frame.
pub struct FramePages {
    pub cells: TablePages,
    pub grains: Option<TablePages>,
}

impl FramePages {
    /// Encode one frame's rows (`with_grains`: also grains.parquet).
    pub fn encode(meta: &RunMeta, r: &FrameResult, with_grains: bool) -> Result<FramePages> {
        let c = &r.cells;
        let mut cols = leading_values(meta, r).to_vec();
        cols.push(Values::Delta(&c.k));
        cols.extend(CELL_F32.iter().map(|(_, get)| Values::F32(get(c))));
        cols.push(Values::DeltaU16(&c.flags));
        let cells = CELLS.encode(c.len(), &cols).map_err(perr("cells"))?;
        let grains = if with_grains {
            let g = &r.grains;
            let mut cols = leading_values(meta, r).to_vec();
            cols.extend([Values::Delta(&g.id), Values::Bool(&g.rattler), Values::Delta(&g.contacts), Values::Bool(&g.touches_outer)]);
            cols.extend(GRAIN_F32.iter().map(|(_, get)| Values::F32(get(g))));
            Some(GRAINS.encode(g.id.len(), &cols).map_err(perr("grains"))?)
        } else {
            None
        };
        Ok(FramePages { cells, grains })
    }
}

/// Row groups in the making: pages of several frames, column by column.
#[derive(Default)]
struct PendingPages {
    schema: Option<SchemaRef>,
    rows: usize,
    columns: Vec<Vec<CompressedPage>>,
}

impl PendingPages {
    fn push(&mut self, p: TablePages) {
        if self.schema.is_none() {
            self.schema = Some(p.schema.clone());
        }
        if p.rows == 0 {
            return;
        }
        if self.columns.is_empty() {
            self.columns = p.columns;
        } else {
            for (dst, src) in self.columns.iter_mut().zip(p.columns) {
                dst.extend(src);
            }
        }
        self.rows += p.rows;
    }
}

/// Buffered rows of one run: frame rows, and the encoded pages of cells and grains, flushed as
/// one row group per table.
#[derive(Default)]
pub struct RunBuffers {
    pub meta: RunMeta,
    frames: Vec<crate::frame_analysis::FrameRow>,
    cells: PendingPages,
    grains: PendingPages,
    /// Write grains.parquet rows.
    pub with_grains: bool,
}

impl RunBuffers {
    /// New buffers for a run.
    pub fn new(meta: RunMeta, with_grains: bool) -> Self {
        RunBuffers { meta, with_grains, ..Default::default() }
    }

    /// Rows buffered (cells + grains + frames).
    pub fn rows(&self) -> usize {
        self.cells.rows + self.grains.rows + self.frames.len()
    }

    /// Append one frame's results and its encoded pages.
    pub fn push(&mut self, r: &FrameResult, pages: FramePages) {
        self.cells.push(pages.cells);
        if self.with_grains {
            if let Some(g) = pages.grains {
                self.grains.push(g);
            }
        }
        self.frames.push(r.row.clone());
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
///
/// The rows go to a hidden file beside the table (`.<table>.parquet.partial`), which
/// [`Sinks::commit`] moves into the place of `<table>.parquet` once every table of the call is
/// complete.
/// So a failed or killed analysis leaves the previous tables as they were, a reader never
/// sees a half-written table, and an existing table is not truncated while the workers wait
/// for it (truncating a large file blocks on the file system's journal: 4–20 ms here for the
/// 74 MB cells.parquet of the bench file, with a worker idle behind the writer's lock).
pub struct ParquetSink {
    path: PathBuf,
    partial: PathBuf,
    table: &'static str,
    writer: Mutex<Option<polars::io::parquet::write::BatchedWriter<BufWriter<File>>>>,
    /// True once a write failed: the partial file is then incomplete and is never committed.
    broken: AtomicBool,
    /// True once the file was created (it has the schema and maybe rows).
    created: AtomicBool,
}

impl ParquetSink {
    /// A sink for `dir/<table>.parquet`; nothing is created before the first batch.
    pub fn new(dir: &Path, table: &'static str) -> Self {
        ParquetSink {
            path: dir.join(format!("{table}.parquet")),
            partial: dir.join(format!(".{table}.parquet.partial")),
            table,
            writer: Mutex::new(None),
            broken: AtomicBool::new(false),
            created: AtomicBool::new(false),
        }
    }

    /// Path of the table.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Write buffered pages as one row group (none if they hold no row; the file is still
    /// created with the schema).
    fn write_pages(&self, p: &mut PendingPages) -> Result<()> {
        let r = self.try_write_pages(p);
        if r.is_err() {
            self.broken.store(true, Ordering::Relaxed);
        }
        r
    }

    fn try_write_pages(&self, p: &mut PendingPages) -> Result<()> {
        let Some(schema) = p.schema.clone() else { return Ok(()) };
        let mut guard = self.writer.lock().expect("parquet writer poisoned");
        if guard.is_none() {
            *guard = Some(self.create(&schema)?);
            self.created.store(true, Ordering::Relaxed);
        }
        if p.rows > 0 {
            guard.as_mut().unwrap().write_row_group(p.rows as u64, &p.columns).map_err(perr(self.table))?;
        }
        p.rows = 0;
        p.columns.clear();
        Ok(())
    }

    fn create(&self, schema: &Schema) -> Result<polars::io::parquet::write::BatchedWriter<BufWriter<File>>> {
        let file = File::create(&self.partial).map_err(|source| Error::Io { path: self.partial.clone(), source })?;
        // Buffered: the writer emits each page header field by field (a write() each).
        // The footer write flushes the buffer and reports its errors.
        ParquetWriter::new(BufWriter::with_capacity(1 << 20, file))
            .with_compression(ParquetCompression::Lz4Raw)
            .with_statistics(StatisticsOptions::empty())
            .set_parallel(false)
            .batched(schema)
            .map_err(perr(self.table))
    }

    /// Finish the partial file (footer). A sink that never saw a batch writes nothing.
    fn finish(&self) -> Result<()> {
        if let Some(w) = self.writer.lock().expect("parquet writer poisoned").take() {
            let r = w.finish().map(drop).map_err(perr(self.table));
            if r.is_err() {
                self.broken.store(true, Ordering::Relaxed);
            }
            r?;
        }
        if self.broken.load(Ordering::Relaxed) {
            return Err(Error::Incomplete { path: self.path.clone() });
        }
        Ok(())
    }

    /// Move the finished partial file into the table's place. The old table is removed first,
    /// so the rename never replaces a file: ext4 writes a file renamed over another one back to
    /// disk at once (its `auto_da_alloc` safeguard), ≈ 10 ms of CPU for the bench file's
    /// cells.parquet, with the other workers done and idle. Between the two calls the new
    /// table is complete under its partial name.
    fn commit(&self) -> Result<()> {
        if self.created.load(Ordering::Relaxed) {
            let io = |source| Error::Io { path: self.path.clone(), source };
            match std::fs::remove_file(&self.path) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io(e)),
                _ => {}
            }
            std::fs::rename(&self.partial, &self.path).map_err(io)?;
        }
        Ok(())
    }

    /// Remove the partial file (after a failure; the table in place is left as it was).
    fn discard(&self) {
        drop(self.writer.lock().map(|mut w| w.take()));
        if self.created.load(Ordering::Relaxed) {
            let _ = std::fs::remove_file(&self.partial);
        }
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
            self.cells.write_pages(&mut b.cells)?;
            if b.with_grains {
                self.grains.write_pages(&mut b.grains)?;
            }
            let mut frames = PendingPages::default();
            frames.push(table_pages::encode(&b.take_frames()?).map_err(perr("frames"))?);
            self.frames.write_pages(&mut frames)?;
        }
        Ok(())
    }

    /// Finish all three files, then move each into its table's place. If a file cannot be finished
    /// (a write to it failed), no table is replaced: the partial files are removed and the
    /// tables in place are left as they were.
    pub fn commit(&self) -> Result<()> {
        let all = [&self.cells, &self.frames, &self.grains];
        // the footers on two threads (the offset index of cells.parquet alone is ≈ 10 k page
        // locations, ≈ 2.5 ms, with every other worker done by then)
        let (cells, rest) = rayon::join(|| self.cells.finish(), || self.frames.finish().and_then(|()| self.grains.finish()));
        let done = cells.and(rest).and_then(|()| all.iter().try_for_each(|s| s.commit()));
        if done.is_err() {
            self.discard();
        }
        done
    }

    /// Remove the partial files (the analysis failed; the tables in place are left as they were).
    pub fn discard(&self) {
        for s in [&self.cells, &self.frames, &self.grains] {
            s.discard();
        }
    }
}

