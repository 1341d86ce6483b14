//! `summary.json` per run: the steady-state window, P(k), and per-k means of h, σ1/σ2 and α,
//! accumulated frame by frame in bounded memory ([`SummaryAcc`]). Only simple interior cells
//! (no [`NON_SIMPLE`] flag) enter the statistics.

use crate::cells::NON_SIMPLE;
use crate::frame_analysis::{FrameResult, K_BINS, K_MAX};
use crate::tables::{k_label, RunMeta};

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
        let nc = c.len();
        self.s.cells_in_window += nc as u64;
        // the columns resliced to the cell count: no bounds check per column and cell
        let (flags, k, h, s2, ratio, alpha) = (&c.flags[..nc], &c.k[..nc], &c.h[..nc], &c.s2[..nc], &c.ratio[..nc], &c.alpha[..nc]);
        for i in 0..nc {
            if flags[i] & NON_SIMPLE != 0 {
                continue;
            }
            let b = (k[i] as usize).clamp(3, K_MAX) - 3;
            self.n[b] += 1;
            if h[i].is_finite() {
                self.h[b].0 += h[i];
                self.h[b].1 += 1;
            }
            if s2[i] > 0.0 && ratio[i].is_finite() {
                self.ratio[b].0 += ratio[i];
                self.ratio[b].1 += 1;
            }
            if alpha[i].is_finite() {
                self.alpha[b].0 += alpha[i];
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
