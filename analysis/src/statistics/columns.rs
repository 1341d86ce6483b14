//! The one place that maps the column names of `cells.parquet` and `frames.parquet` (written by
//! [`crate::tables`]) to the plain vectors the statistics work on.
//!
//! Only the columns the statistics need are read (Parquet projection). Integer columns are
//! cast, so a writer that changes an integer width does not break the reader. Rows are kept in
//! file order; each row carries the index of its run in [`Runs`], which is shared by both
//! tables (keyed by the `run` id).

use std::collections::HashMap;
use std::fs::File;
use std::path::Path;

use polars::prelude::*;

use super::StatsError;
use crate::frame_analysis::K_BINS;
use crate::tables::k_label;

/// Column names (see [`crate::tables`] for units).
pub mod names {
    pub const RUN: &str = "run";
    pub const SIDES: &str = "sides";
    pub const FRICTION: &str = "friction";
    pub const SEED: &str = "seed";
    pub const FRAME: &str = "frame";
    pub const STRAIN: &str = "strain";
    pub const K: &str = "k";
    pub const H: &str = "h";
    pub const RATIO: &str = "ratio";
    pub const S2: &str = "s2";
    pub const P: &str = "p";
    pub const ALPHA: &str = "alpha";
    pub const THETA_C: &str = "theta_c";
    pub const DTHETA: &str = "dtheta";
    pub const TAU_OVER_P: &str = "tau_over_p";
    pub const FLAGS: &str = "flags";
    /// `n_k3` … `n_k11`, `n_k12plus` in frames.parquet.
    pub fn n_k(bin: usize) -> String {
        format!("n_k{}", super::k_label(bin))
    }
}

/// Cell flag bit: polygon not simple (excluded from all statistics, as in summary.json).
pub const NON_SIMPLE: u32 = crate::cells::NON_SIMPLE as u32;

/// The runs seen in the tables.
#[derive(Clone, Debug, Default)]
pub struct Runs {
    pub id: Vec<String>,
    pub sides: Vec<u32>,
    pub friction: Vec<f64>,
    pub seed: Vec<u64>,
    index: HashMap<String, u32>,
}

impl Runs {
    /// Number of runs.
    pub fn len(&self) -> usize {
        self.id.len()
    }
    /// No runs.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }
    fn intern(&mut self, id: &str, sides: u32, friction: f64, seed: u64) -> u32 {
        if let Some(&i) = self.index.get(id) {
            return i;
        }
        let i = self.id.len() as u32;
        self.index.insert(id.to_string(), i);
        self.id.push(id.to_string());
        self.sides.push(sides);
        self.friction.push(friction);
        self.seed.push(seed);
        i
    }
}

/// Columns of `cells.parquet` the statistics use (only these are decoded).
#[derive(Clone, Debug, Default)]
pub struct CellTable {
    pub run: Vec<u32>,
    pub strain: Vec<f64>,
    pub k: Vec<u32>,
    pub h: Vec<f64>,
    pub ratio: Vec<f64>,
    pub s2: Vec<f64>,
    pub alpha: Vec<f64>,
    pub theta_c: Vec<f64>,
    pub dtheta: Vec<f64>,
    pub tau_over_p: Vec<f64>,
    pub flags: Vec<u32>,
}

impl CellTable {
    /// Rows.
    pub fn len(&self) -> usize {
        self.k.len()
    }
    /// No rows.
    pub fn is_empty(&self) -> bool {
        self.k.is_empty()
    }
}

/// Columns of `frames.parquet` the statistics use: strain and simple-cell counts per k bin.
#[derive(Clone, Debug, Default)]
pub struct FrameTable {
    pub run: Vec<u32>,
    pub frame: Vec<u64>,
    pub strain: Vec<f64>,
    /// `counts[bin][row]`, bins k = 3 … 11, 12+.
    pub counts: Vec<Vec<u32>>,
}

impl FrameTable {
    /// Rows.
    pub fn len(&self) -> usize {
        self.strain.len()
    }
}

fn perr(path: &Path) -> impl Fn(PolarsError) -> StatsError + '_ {
    move |e| StatsError::Table { path: path.to_path_buf(), message: e.to_string() }
}

fn read(path: &Path, cols: &[String]) -> Result<DataFrame, StatsError> {
    let file = File::open(path).map_err(|e| StatsError::Io { path: path.to_path_buf(), source: e })?;
    ParquetReader::new(file).with_columns(Some(cols.to_vec())).finish().map_err(perr(path))
}

/// A numeric column as a Vec, nulls replaced by `null` (fast path: no nulls → one copy per
/// chunk).
fn numeric<T>(ca: &ChunkedArray<T>, null: T::Native) -> Vec<T::Native>
where
    T: PolarsNumericType,
{
    if ca.null_count() == 0 {
        let mut v = Vec::with_capacity(ca.len());
        for arr in ca.downcast_iter() {
            v.extend_from_slice(arr.values().as_slice());
        }
        v
    } else {
        ca.iter().map(|x| x.unwrap_or(null)).collect()
    }
}

fn cast(df: &DataFrame, name: &str, dt: DataType, path: &Path) -> Result<Column, StatsError> {
    let c = df.column(name).map_err(perr(path))?;
    if c.dtype() == &dt { Ok(c.clone()) } else { c.cast(&dt).map_err(perr(path)) }
}

fn f64s(df: &DataFrame, name: &str, path: &Path) -> Result<Vec<f64>, StatsError> {
    let c = cast(df, name, DataType::Float64, path)?;
    Ok(numeric(c.f64().map_err(perr(path))?, f64::NAN))
}

fn u64s(df: &DataFrame, name: &str, path: &Path) -> Result<Vec<u64>, StatsError> {
    let c = cast(df, name, DataType::UInt64, path)?;
    Ok(numeric(c.u64().map_err(perr(path))?, 0))
}

fn u32s(df: &DataFrame, name: &str, path: &Path) -> Result<Vec<u32>, StatsError> {
    let c = cast(df, name, DataType::UInt32, path)?;
    Ok(numeric(c.u32().map_err(perr(path))?, 0))
}

fn run_index(df: &DataFrame, path: &Path, runs: &mut Runs) -> Result<Vec<u32>, StatsError> {
    use names::*;
    let ids = df.column(RUN).map_err(perr(path))?.cast(&DataType::String).map_err(perr(path))?;
    let ids = ids.str().map_err(perr(path))?;
    let sides = u32s(df, SIDES, path)?;
    let fr = f64s(df, FRICTION, path)?;
    let seed = u64s(df, SEED, path)?;
    let mut out = Vec::with_capacity(df.height());
    let mut last: Option<(String, u32)> = None;
    for (i, id) in ids.iter().enumerate() {
        let id = id.unwrap_or("");
        let r = match &last {
            Some((l, r)) if l == id => *r,
            _ => {
                let r = runs.intern(id, sides[i], fr[i], seed[i]);
                last = Some((id.to_string(), r));
                r
            }
        };
        out.push(r);
    }
    Ok(out)
}

/// Read `frames.parquet`.
pub fn read_frames(path: &Path, runs: &mut Runs) -> Result<FrameTable, StatsError> {
    use names::*;
    let mut cols: Vec<String> = [RUN, SIDES, FRICTION, SEED, FRAME, STRAIN].iter().map(|s| s.to_string()).collect();
    cols.extend((0..K_BINS).map(n_k));
    let df = read(path, &cols)?;
    let run = run_index(&df, path, runs)?;
    let counts = (0..K_BINS).map(|b| u32s(&df, &n_k(b), path)).collect::<Result<Vec<_>, _>>()?;
    Ok(FrameTable { run, frame: u64s(&df, FRAME, path)?, strain: f64s(&df, STRAIN, path)?, counts })
}

/// Run indices from the `run` column alone, when every id is already known (from
/// frames.parquet); None otherwise.
fn known_run_index(df: &DataFrame, path: &Path, runs: &Runs) -> Result<Option<Vec<u32>>, StatsError> {
    let ids = cast(df, names::RUN, DataType::String, path)?;
    let ids = ids.str().map_err(perr(path))?;
    let mut out = Vec::with_capacity(df.height());
    let mut last: Option<(&str, u32)> = None;
    for id in ids.iter() {
        let id = id.unwrap_or("");
        let r = match last {
            Some((l, r)) if l == id => r,
            _ => match runs.index.get(id) {
                Some(&r) => {
                    last = Some((id, r));
                    r
                }
                None => return Ok(None),
            },
        };
        out.push(r);
    }
    Ok(Some(out))
}

/// Read `cells.parquet`. The run metadata (N, μ, seed) is taken from the runs already read
/// from frames.parquet; only if a run is missing there are those columns decoded too.
pub fn read_cells(path: &Path, runs: &mut Runs) -> Result<CellTable, StatsError> {
    use names::*;
    let cols: Vec<String> = [RUN, STRAIN, K, H, RATIO, S2, ALPHA, THETA_C, DTHETA, TAU_OVER_P, FLAGS].iter().map(|s| s.to_string()).collect();
    let df = read(path, &cols)?;
    let run = match known_run_index(&df, path, runs)? {
        Some(r) => r,
        None => run_index(&read(path, &[RUN, SIDES, FRICTION, SEED].map(String::from))?, path, runs)?,
    };
    Ok(CellTable {
        run,
        strain: f64s(&df, STRAIN, path)?,
        k: u32s(&df, K, path)?,
        h: f64s(&df, H, path)?,
        ratio: f64s(&df, RATIO, path)?,
        s2: f64s(&df, S2, path)?,
        alpha: f64s(&df, ALPHA, path)?,
        theta_c: f64s(&df, THETA_C, path)?,
        dtheta: f64s(&df, DTHETA, path)?,
        tau_over_p: f64s(&df, TAU_OVER_P, path)?,
        flags: u32s(&df, FLAGS, path)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::statistics::synthetic::{write, SyntheticSpec};

    #[test]
    fn cells_of_a_run_missing_from_frames_get_their_metadata() {
        let dir = tempfile::tempdir().unwrap();
        let spec = SyntheticSpec { sides: vec![5], friction: vec![0.1, 1.0], replicates: 1, frames: 3, cells: 5, ..SyntheticSpec::small() };
        write(&spec, dir.path()).unwrap();
        let fp = dir.path().join("frames.parquet");
        let df = ParquetReader::new(File::open(&fp).unwrap()).finish().unwrap();
        let mask = df.column(names::FRICTION).unwrap().f64().unwrap().equal(0.1);
        let mut kept = df.filter(&mask).unwrap();
        ParquetWriter::new(File::create(&fp).unwrap()).finish(&mut kept).unwrap();
        let mut runs = Runs::default();
        let f = read_frames(&fp, &mut runs).unwrap();
        assert_eq!((runs.len(), f.len()), (1, 3));
        let c = read_cells(&dir.path().join("cells.parquet"), &mut runs).unwrap();
        assert_eq!(runs.len(), 2);
        assert_eq!(runs.friction, vec![0.1, 1.0]);
        assert_eq!(c.len(), 2 * 3 * 5);
        assert_eq!(c.run.iter().filter(|&&r| r == 1).count(), 15);
    }
}
