//! Errors of the engine: invalid input (rejected before anything runs) and instabilities
//! (detected during a step, naming the grains and the time).

use std::fmt;

/// What went wrong when a step was declared unstable.
#[derive(Clone, Debug, PartialEq)]
pub enum Instability {
    /// A position, velocity or force became NaN or infinite.
    NonFinite,
    /// An overlap area exceeded `limit` times the area of the smaller grain.
    Overlap { fraction: f64, limit: f64 },
    /// A grain moved more than `limit` times its circum-radius in one step (energy blow-up).
    Runaway { fraction: f64, limit: f64 },
}

impl fmt::Display for Instability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Instability::NonFinite => write!(f, "non-finite position, velocity or force"),
            Instability::Overlap { fraction, limit } => write!(
                f,
                "overlap area {:.3} % of the smaller grain's area exceeds the limit {:.3} %",
                fraction * 100.0,
                limit * 100.0
            ),
            Instability::Runaway { fraction, limit } => write!(
                f,
                "energy blow-up: a grain moved {fraction:.3e} of its radius in one step (limit {limit:.3e})"
            ),
        }
    }
}

/// Errors of [`super::World`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    /// dt above the stability bound 0.1·π·√(m_min/Y).
    #[error(
        "time step dt = {dt:.4e} s exceeds the stability bound 0.1·π·√(m_min/Y) = {bound:.4e} s"
    )]
    InvalidTimeStep { dt: f64, bound: f64 },
    /// A scalar parameter out of its allowed range.
    #[error("invalid parameter {name} = {value}: must be {allowed}")]
    InvalidParameter {
        name: &'static str,
        value: f64,
        allowed: &'static str,
    },
    /// A grain with invalid geometry or position.
    #[error("invalid grain {index}: {reason}")]
    InvalidGrain { index: usize, reason: String },
    /// The walls do not enclose a box (left < right, bottom < top).
    #[error("invalid walls: {0}")]
    InvalidWalls(String),
    /// The step threads could not be started.
    #[error("cannot start {threads} step threads: {message}")]
    ThreadPool { threads: usize, message: String },
    /// The simulation went unstable at `time` (after step `step`).
    #[error("unstable at t = {time:.6e} s (step {step}): {reason}; grains {grains:?}")]
    Unstable {
        time: f64,
        step: u64,
        grains: Vec<u32>,
        reason: Instability,
    },
}
