//! The paper's biaxial protocol (Section II.A) around the engine: grain generation, the phase
//! state machine, the recording cadence and the assembly of the recorded messages.
//!
//! One run = one [`SimConfig`] + its seed:
//! 1. **deposit** — grains placed without overlap in the initial domain ([`generate`]), μ = 0,
//!    gravity on, walls fixed, until E_k/N_g < `deposit.kinetic_energy_per_grain` (not before
//!    the free-fall time √(2·height/g));
//! 2. **compress** — gravity off, γ back to `material.damping`; the lid is lowered to just
//!    above the pile; left, right and top walls `Servo{T}` (speed ≤ `servo.compress_max_velocity`)
//!    with the targets T integrated so that the walls hold P0 while the pile creeps ([`servo`];
//!    the side walls share one target) until every wall pressure is within
//!    `isotropic.pressure_tolerance`·P0 of P0;
//! 3. **relax** — same walls and targets, until over a window of
//!    `isotropic.fluctuation_window` steps every wall pressure fluctuates by at most
//!    `isotropic.fluctuation_tolerance`·P0;
//! 4. **shear** — μ on, top wall `Velocity(−v_y)`, side walls `Servo{T}` until
//!    ε = (h0 − h)/h0 ≥ ε_max, with the servo targets T integrated so the measured side-wall
//!    pressure stays at P0 ([`servo`]);
//! 5. **done** — a last `/walls` + `/stats` sample with phase DONE.
//!
//! Recording: analysis frames (`/particles`, `/contacts`, `/walls` with one frame index) at
//! t = 0, at the end of deposit, compress and relax (the latter is the shear's ε = 0 state)
//! and at every Δε = `recording.frame_strain_step` of shear (160 frames to 16 %);
//! `/walls` (frame = −1) and `/stats` every `recording.stats_interval` of simulation time;
//! `/scene` every `recording.scene_interval`. Log times are simulation times.

pub mod generate;
pub mod messages;
pub mod outcome;
pub mod phases;
pub mod progress;
pub mod runner;
pub mod servo;
pub mod sink;

pub use progress::{Observer, ProgressBar, Silent, Snapshot};
pub use outcome::{ProtocolError, Summary};
pub use runner::run_protocol;
pub use sink::{McapSink, MemorySink, RecordSink};

use crate::config::SimConfig;
use crate::world::{BoxWalls, MaterialParams, WorldConfig};

/// The engine configuration of the start of a run: deposition settings (μ = 0, gravity on,
/// γ = `deposit.damping`) in the initial domain.
pub fn world_config(cfg: &SimConfig, threads: usize) -> WorldConfig {
    let m = &cfg.material;
    WorldConfig {
        params: MaterialParams {
            youngs_modulus: m.youngs_modulus,
            density: m.density,
            damping: cfg.deposit.damping,
            tangential_stiffness: m.tangential_stiffness,
            friction: 0.0,
        },
        dt: cfg.time.dt,
        gravity: cfg.deposit.gravity,
        walls: BoxWalls {
            left: -cfg.domain.half_width,
            right: cfg.domain.half_width,
            bottom: 0.0,
            top: cfg.domain.height,
        },
        threads: threads.max(1),
    }
}
