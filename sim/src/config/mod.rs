//! The run configuration of `sim record`: every Table I parameter of the paper plus the
//! protocol and recording parameters, as one TOML document.
//!
//! A run is defined by its effective config and its seed. The effective config is built in
//! layers — a [`Preset`] (default `paper`), then an optional TOML file merged over it, then the
//! command-line [`Overrides`] — and is [validated](validate) before anything runs. Unknown
//! keys are rejected at every level (`deny_unknown_fields`). The effective config, serialised
//! back to TOML ([`SimConfig::to_toml`]), is what `/run.config_toml` records.
//!
//! Units are SI and 2D: lengths in m, 2D density ρ in kg/m², 2D Young's modulus Y and
//! pressure P0 in N/m, times in s.

mod load;
mod presets;
mod validate;

pub use load::{resolve, ConfigError, Overrides};
pub use presets::Preset;
pub use validate::{polygon_area, validate, FieldError, InvalidConfig};

use serde::{Deserialize, Serialize};

/// The complete effective configuration of one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimConfig {
    /// Seed of the run's ChaCha8 random number generator (placement, sizes, orientations).
    pub seed: u64,
    pub grains: GrainsConfig,
    pub material: MaterialConfig,
    pub domain: DomainConfig,
    pub time: TimeConfig,
    pub deposit: DepositConfig,
    pub isotropic: IsotropicConfig,
    pub shear: ShearConfig,
    pub servo: ServoConfig,
    pub recording: RecordingConfig,
}

/// The grains: regular N-gons of two sizes (Table I: 80 % r = 2.5 mm, 20 % r = 5 mm).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GrainsConfig {
    /// Number of sides N of every grain (N ≥ 3; the paper: 5, 6, 13, 64).
    pub sides: u32,
    /// Number of grains (the paper: ~2200–2750).
    pub count: u32,
    /// Circum-radius of the small grains r_s \[m\] (2.5e-3).
    pub radius_small: f64,
    /// Circum-radius of the large grains r_l \[m\] (5e-3).
    pub radius_large: f64,
    /// Number fraction of small grains [-] (0.8).
    pub fraction_small: f64,
}

/// Contact law and material (paper Appendix; Table I).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialConfig {
    /// 2D Young's modulus Y [N/m] in F_el = Y·A/l (Table I: 1e9).
    pub youngs_modulus: f64,
    /// 2D density ρ [kg/m²] (Table I: 2830).
    pub density: f64,
    /// Normal damping constant γ [-] in F_diss = γ·√(m·Y)·Ȧ/l.
    pub damping: f64,
    /// Cundall–Strack tangential stiffness k_T [N/m].
    pub tangential_stiffness: f64,
    /// Inter-particle friction coefficient μ during shear [-] (Table I: 0.01 … 10).
    /// Deposition and isotropic compression always run with μ = 0.
    pub friction: f64,
}

/// The initial domain, the same for every N: floor at y = 0, side walls at x = ±half_width,
/// top wall at y = height. Grains are placed on a jittered lattice filling it from the floor up.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainConfig {
    /// Half width of the initial box \[m\].
    pub half_width: f64,
    /// Height of the initial box \[m\] (the top wall starts here).
    pub height: f64,
}

/// Time integration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeConfig {
    /// Time step Δt \[s\] (Table I: 2e-6); must not exceed the engine's stability bound
    /// `stable_dt_bound(m_min, Y)`.
    pub dt: f64,
}

/// Phase 1: deposition under gravity with μ = 0.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DepositConfig {
    /// Gravitational acceleration g [m/s²] (pointing −y), on during deposition only.
    pub gravity: f64,
    /// Normal damping constant γ during deposition only [-]. Deposition just generates a
    /// dense packing, so it may be damped harder than the material (`material.damping`,
    /// which applies from compression on) to stop grains bouncing off the growing pile;
    /// the paper does not give a value.
    pub damping: f64,
    /// Deposition ends once the mean kinetic energy per grain E_k/N_g \[J\] is below this, but
    /// not before the free-fall time √(2·height/g) of the domain has passed.
    pub kinetic_energy_per_grain: f64,
    /// Step cap of the deposition phase; hitting it is an error.
    pub max_steps: u64,
}

/// Phases 2 (compress) and 3 (relax): isotropic compression to P0, gravity and μ off.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IsotropicConfig {
    /// Confining pressure P0 [N/m] (Table I: 20 kPa, taken as 2e4 N/m in 2D).
    pub pressure: f64,
    /// Compression ends when every wall pressure P_w satisfies |P_w − P0| ≤ tol·P0 [-].
    pub pressure_tolerance: f64,
    /// Relaxation ends when, over the last `fluctuation_window` steps, every wall pressure
    /// stays within tol·P0 of its window mean ((max − min)/P0 ≤ tol) and every mean is within
    /// `pressure_tolerance` of P0. The paper relaxed to 1e-14 (machine precision); the
    /// practical default is 1e-3 (`paper`), which its runs reached after 3.0–3.9·10⁵ steps
    /// (0.6–0.8 s; `quick` reaches its 3e-3 after about 7·10⁴).
    pub fluctuation_tolerance: f64,
    /// Length of the relaxation window \[steps\].
    pub fluctuation_window: u64,
    /// Step cap of the compression phase; hitting it is an error.
    pub compress_max_steps: u64,
    /// Step cap of the relaxation phase; hitting it is an error.
    pub relax_max_steps: u64,
}

/// Phase 4: biaxial shear at constant top-wall speed, side walls servo-held at P0.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShearConfig {
    /// Top-wall speed v_y [m/s], downwards (Table I: 10 mm/s).
    pub top_velocity: f64,
    /// Final strain ε_max [-], ε = (h0 − h)/h0 with h0 the height at shear start (0.16).
    pub strain_max: f64,
    /// Step cap of the shear phase; hitting it before ε_max is an error.
    pub max_steps: u64,
}

/// The wall servo (Cundall 1988) holding P0 on the left, right and (before shear) top walls:
/// outward wall speed v = α·(P − P0)·L/(k_wall·Δt), clamped to |v| ≤ v_max, with L the wall
/// length and k_wall the current stiffness of its grain contacts (see
/// `quadron_sim::world::ServoParams`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServoConfig {
    /// Relaxation factor α per step [-] (0 < α ≤ 1): the fraction of the pressure error the
    /// wall corrects per step if the grains stood still.
    pub relaxation: f64,
    /// v_max during compression and relaxation [m/s]: small, so the walls close on the pile
    /// without ramming it.
    pub compress_max_velocity: f64,
    /// v_max during shear [m/s]: must exceed the side walls' outward speed
    /// ≈ v_y·w/(2h) plus dilatancy.
    pub shear_max_velocity: f64,
    /// Integral time τ_i of the walls' pressure hold \[s\] (left, right and top walls during
    /// compression and relaxation, the side walls during shear): the servo target T follows
    /// dT/dt = −(P − P0)/τ_i, removing the proportional servo's lag behind moving walls
    /// (see `quadron_sim::protocol::servo`).
    pub integral_time: f64,
}

/// Recording cadence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordingConfig {
    /// Strain between analysis frames during shear Δε [-] (1e-3: 160 frames to ε = 0.16).
    pub frame_strain_step: f64,
    /// Simulation time between `/walls` + `/stats` samples \[s\].
    pub stats_interval: f64,
    /// Simulation time between `/scene` updates \[s\] (display rate).
    pub scene_interval: f64,
}

impl SimConfig {
    /// The effective config as TOML text (what `/run.config_toml` holds).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("SimConfig serialises to TOML")
    }

    /// Parse a complete config (every key present) from TOML text, without validation.
    pub fn from_toml(text: &str) -> Result<SimConfig, toml::de::Error> {
        toml::from_str(text)
    }

    /// Mass of the lightest grain m_min = ρ·A(N, min(r_s, r_l)) \[kg\].
    pub fn min_mass(&self) -> f64 {
        let r = self.grains.radius_small.min(self.grains.radius_large);
        self.material.density * polygon_area(self.grains.sides, r)
    }

    /// Number of large grains: round((1 − fraction_small)·count), so the mix is exact.
    pub fn large_count(&self) -> u32 {
        ((1.0 - self.grains.fraction_small) * self.grains.count as f64).round() as u32
    }

    /// Mean grain diameter d̄ = 2·(f·r_s + (1 − f)·r_l) \[m\].
    pub fn mean_diameter(&self) -> f64 {
        let g = &self.grains;
        2.0 * (g.fraction_small * g.radius_small + (1.0 - g.fraction_small) * g.radius_large)
    }

    /// Inertial number of the shear I = ε̇·d̄·√(ρ/P0) for a packing of height `h0` \[m\]
    /// (ε̇ = v_y/h0; 2D: ρ in kg/m², P0 in N/m, so √(ρ/P0) is in s/m). Quasi-static for
    /// I ≲ 1e-3.
    pub fn inertial_number(&self, h0: f64) -> f64 {
        let rate = self.shear.top_velocity / h0;
        rate * self.mean_diameter() * (self.material.density / self.isotropic.pressure).sqrt()
    }

    /// Steps between `/walls` + `/stats` samples (≥ 1).
    pub fn stats_every(&self) -> u64 {
        steps_for(self.recording.stats_interval, self.time.dt)
    }

    /// Steps between `/scene` updates (≥ 1).
    pub fn scene_every(&self) -> u64 {
        steps_for(self.recording.scene_interval, self.time.dt)
    }
}

fn steps_for(interval: f64, dt: f64) -> u64 {
    ((interval / dt).round() as u64).max(1)
}
