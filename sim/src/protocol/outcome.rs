//! How a run ends: its [`Summary`] or the [`ProtocolError`] that stopped it.

use quadron::model::Phase;

use crate::world::SimError;

/// Why a run stopped early.
#[derive(Debug, thiserror::Error)]
pub enum ProtocolError {
    #[error("the engine refused the initial state: {0}")]
    Setup(#[source] SimError),
    #[error("simulation failed during {phase} at step {step}, t = {time:.6} s: {source}")]
    Engine {
        phase: &'static str,
        step: u64,
        time: f64,
        #[source]
        source: SimError,
    },
    #[error("{phase} did not finish within its cap of {cap} steps (`{field}`); state at the cap: {state}")]
    StepCap { phase: &'static str, cap: u64, field: &'static str, state: String },
    #[error("interrupted during {phase} at step {step}, t = {time:.6} s; {frames} analysis frame(s) recorded")]
    Interrupted { phase: &'static str, step: u64, time: f64, frames: u64 },
    #[error("recording failed: {0}")]
    Record(#[from] quadron::Error),
}

/// What a completed run did.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// Steps spent in each phase, in order.
    pub phase_steps: Vec<(Phase, u64)>,
    /// Analysis frames written.
    pub frames: u64,
    /// Total steps and final simulation time \[s\].
    pub steps: u64,
    pub time: f64,
    /// Height at the start of shear h0 \[m\] and the final strain ε [-].
    pub h0: f64,
    pub strain: f64,
    /// Mean side-wall pressure (P_left + P_right)/2 over the shear's stats samples [N/m].
    pub mean_side_pressure: f64,
    /// Inertial number of the shear I = (v_y/h0)·d̄·√(ρ/P0) [-].
    pub inertial_number: f64,
}

