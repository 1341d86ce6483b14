//! The column outputs of one analysed frame ([`FrameResult`]: a [`FrameRow`], [`CellColumns`],
//! [`GrainColumns`]), the analysis [`Options`] and the per-stage timer [`StageTimes`]. Filled by
//! [`crate::frame_analysis::analyze_frame`], turned into tables by [`crate::tables`]; units and
//! meanings of the columns are documented there.

use crate::cells::{EulerCounts, KRelation};
use crate::quadrons::{CellCentroid, GrainPoint};
use crate::rattlers::RattlerOptions;
use crate::stress::CellWeight;

/// Largest separately counted cell order; orders ≥ this go to the "12+" bin.
pub const K_MAX: usize = 12;
/// Number of P(k) bins: k = 3, …, 11, and 12+.
pub const K_BINS: usize = K_MAX - 2;

/// Analysis options (all documented defaults follow the paper).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Options {
    /// Rattler threshold (min contacts, default 2).
    pub rattlers: RattlerOptions,
    pub grain_point: GrainPoint,
    pub centroid: CellCentroid,
    pub weight: CellWeight,
}

/// CPU time per stage \[ns\] (thread CPU clock, see [`crate::cpu_clock`]), accumulated over frames.
#[derive(Clone, Copy, Debug, Default)]
pub struct StageTimes {
    /// Whether the stages are timed at all (all times stay 0 otherwise). Only `cells bench`
    /// asks: every read of a thread's CPU clock is a system call, about 20 a frame (perf put
    /// ~1 % of a one-worker run on 2500-grain frames in them).
    pub timed: bool,
    pub decode: u64,
    pub rattlers: u64,
    pub network: u64,
    pub cells: u64,
    pub quadrons: u64,
    pub stress: u64,
    pub ellipse: u64,
    pub tables: u64,
}

impl StageTimes {
    /// Add another accumulator.
    pub fn add(&mut self, o: &StageTimes) {
        self.timed |= o.timed;
        self.decode += o.decode;
        self.rattlers += o.rattlers;
        self.network += o.network;
        self.cells += o.cells;
        self.quadrons += o.quadrons;
        self.stress += o.stress;
        self.ellipse += o.ellipse;
        self.tables += o.tables;
    }
    /// (name, ns) pairs in pipeline order.
    pub fn stages(&self) -> [(&'static str, u64); 8] {
        [
            ("decode", self.decode),
            ("rattlers", self.rattlers),
            ("network", self.network),
            ("cells", self.cells),
            ("quadrons", self.quadrons),
            ("stress", self.stress),
            ("ellipse", self.ellipse),
            ("tables", self.tables),
        ]
    }
}

/// One row of `frames.parquet` (see [`crate::tables`] for the column docs).
#[derive(Clone, Debug, Default)]
pub struct FrameRow {
    pub frame: u64,
    pub time: f64,
    pub phase: i32,
    pub strain: f64,
    pub walls: [f64; 4],
    pub pressures: [f64; 4],
    pub grains: u32,
    pub rattlers: u32,
    pub rattler_fraction: f64,
    pub contacts_gg: u32,
    pub contacts_wall: u32,
    pub z: f64,
    pub z_gg: f64,
    pub cells: u32,
    pub wall_cells: u32,
    pub outer_faces: u32,
    pub non_simple: u32,
    pub k_counts: [u32; K_BINS],
    pub mean_k: f64,
    pub k_bulk: f64,
    pub k_predicted: f64,
    pub euler: EulerCounts,
    pub euler_ok: bool,
    pub k_relation: KRelation,
    pub identity_residual: f64,
    pub mean_stress: [f64; 3],
    pub boundary_stress: [f64; 3],
    pub area_total: f64,
    pub box_area: f64,
}

/// Per-cell columns (interior cells).
#[derive(Clone, Debug, Default)]
pub struct CellColumns {
    pub k: Vec<u32>,
    pub area: Vec<f64>,
    pub cx: Vec<f64>,
    pub cy: Vec<f64>,
    pub sxx: Vec<f64>,
    pub sxy: Vec<f64>,
    pub syy: Vec<f64>,
    pub s1: Vec<f64>,
    pub s2: Vec<f64>,
    pub p: Vec<f64>,
    pub h: Vec<f64>,
    pub ratio: Vec<f64>,
    pub theta_s: Vec<f64>,
    pub alpha: Vec<f64>,
    pub theta_c: Vec<f64>,
    pub ell_a: Vec<f64>,
    pub ell_b: Vec<f64>,
    pub dtheta: Vec<f64>,
    pub tau: Vec<f64>,
    pub tau_over_p: Vec<f64>,
    pub flags: Vec<u16>,
    /// Polygon vertices of each cell (for the scene): `vx[voff[c]..voff[c+1]]`.
    pub voff: Vec<u32>,
    pub vx: Vec<f32>,
    pub vy: Vec<f32>,
    /// The spare pool the columns go back to ([`CellColumns::recycle`]): that of the worker
    /// that filled them.
    home: usize,
}

/// Spare pools, one per pool worker (index modulo [`POOLS`]).
const POOLS: usize = 16;

/// Cell columns of analysed frames whose tables are written, for the next frames to fill
/// (see [`CellColumns::for_frame`]). Each worker takes from its own pool and the columns go
/// back to the pool of the worker that filled them, whichever worker wrote the tables: their
/// ~700 kB a frame stay in that core's caches. With one pool for all, every other frame wrote
/// columns last written on the other core; while the host was busy that made the two cell
/// loops 60 % and 25 % slower (stress and ellipse stages, 33 and 35 ns/contact against 21
/// and 28: BENCHMARKS.md, session 16); with a pool per worker they stay at 21–22 and 28–30.
static SPARE_CELLS: [std::sync::Mutex<Vec<CellColumns>>; POOLS] = [const { std::sync::Mutex::new(Vec::new()) }; POOLS];

/// At most this many spare column sets are kept per pool (a few frames per worker are in
/// flight).
const SPARE_LIMIT: usize = 8;

impl CellColumns {
    /// Columns of `n` cells with `vertices` polygon vertices in all, for the analysis to write
    /// cell by cell, by index (no capacity check per value): a spare set from an earlier frame
    /// ([`CellColumns::recycle`]) resized, else a zero-filled one. The entries' values are
    /// whatever they were — every one is written by the analysis — so a spare set of about the
    /// right size costs neither an allocation nor a pass that zeroes ~24 columns (≈ 2 % of
    /// `cells analyze` when each frame zero-filled fresh columns).
    pub fn for_frame(n: usize, vertices: usize) -> Self {
        let home = rayon::current_thread_index().unwrap_or(0) % POOLS;
        let spare = SPARE_CELLS[home].lock().ok().and_then(|mut s| s.pop());
        let mut c = spare.unwrap_or_default();
        c.home = home;
        fn size<T: Clone + Default>(col: &mut Vec<T>, n: usize) {
            col.resize(n, T::default());
        }
        // every field named: a column added to the struct must be sized here to compile
        let CellColumns {
            k, area, cx, cy, sxx, sxy, syy, s1, s2, p, h, ratio, theta_s, alpha, theta_c, ell_a, ell_b, dtheta, tau,
            tau_over_p, flags, voff, vx, vy, home: _,
        } = &mut c;
        for col in [area, cx, cy, sxx, sxy, syy, s1, s2, p, h, ratio, theta_s, alpha, theta_c, ell_a, ell_b, dtheta, tau, tau_over_p] {
            size(col, n);
        }
        size(k, n);
        size(flags, n);
        size(voff, n + 1);
        size(vx, vertices);
        size(vy, vertices);
        c
    }

    /// Hand the columns of a frame whose rows are written back for a later frame
    /// ([`CellColumns::for_frame`]).
    pub fn recycle(self) {
        if let Ok(mut s) = SPARE_CELLS[self.home].lock() {
            if s.len() < SPARE_LIMIT {
                s.push(self);
            }
        }
    }
    /// Number of cells.
    pub fn len(&self) -> usize {
        self.k.len()
    }
    /// True if there is no cell.
    pub fn is_empty(&self) -> bool {
        self.k.is_empty()
    }
}

/// Per-grain columns.
#[derive(Clone, Debug, Default)]
pub struct GrainColumns {
    pub id: Vec<u32>,
    pub rattler: Vec<bool>,
    pub contacts: Vec<u32>,
    pub touches_outer: Vec<bool>,
    pub a_p: Vec<f64>,
    pub sxx: Vec<f64>,
    pub sxy: Vec<f64>,
    pub syy: Vec<f64>,
}

/// Everything one frame yields.
#[derive(Clone, Debug, Default)]
pub struct FrameResult {
    pub row: FrameRow,
    pub cells: CellColumns,
    pub grains: GrainColumns,
    /// Human-readable problems of this frame (e.g. no cells).
    pub warnings: Vec<String>,
}
