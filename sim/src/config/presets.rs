//! The three presets: `paper` (Table I), `quick` (≈600 grains, minutes) and `tiny` (≤ 100
//! grains, seconds, for tests). Every preset uses hexagons, μ = 0.5 and seed 1; `--sides`,
//! `--mu`, `--seed` and `--particles` change them.
//!
//! # `paper` — Table I
//! 2500 grains (80 % r = 2.5 mm, 20 % r = 5 mm) in a 0.40 m × 0.78 m initial domain, whose
//! placement lattice holds up to 2812 grains, so every count of the paper's 2200–2750 fits the
//! same domain; Y = 1e9 N/m, ρ = 2830 kg/m², P0 = 20 kPa taken as 2e4 N/m in 2D,
//! v_y = 10 mm/s, Δt = 2e-6 s, ε_max = 0.16, Δε = 1e-3 (160 shear frames).
//!
//! Note: Table I lists the ratio Y/P0 = 5·10⁵, but 1e9 N/m / 2e4 N/m = 5·10⁴. We take Y and
//! P0 as printed (both are recorded in `/run`); the ratio in the table does not follow from them.
//!
//! With the settled packing height h0 ≈ 0.19 m the shear rate is ε̇ = v_y/h0 ≈ 0.05 s⁻¹ and
//! the inertial number I = ε̇·d̄·√(ρ/P0) ≈ 0.05 s⁻¹ × 6 mm × 0.376 s/m ≈ 1.2e-4
//! (d̄ = 2·(0.8·2.5 + 0.2·5) mm = 6 mm; 2D: √(ρ/P0) in s/m): quasi-static. Δt = 2e-6 s is
//! just below the stability bound 0.1π√(m_min/Y) for pentagons (2.04e-6 s) and hexagons
//! (2.13e-6 s); triangles and squares need a smaller Δt (the config says so).
//!
//! # `quick` — the whole protocol in minutes
//! 600 grains in a 0.16 m × 0.44 m domain (h0 ≈ 0.116 m). To cut the step count it lowers Y
//! to 1e8 N/m with Δt = 4e-6 s and raises v_y to 50 mm/s, consistently: the stability bound
//! grows as Y^-1/2 (hexagons 6.7e-6 s, triangles 4.8e-6 s at Y = 1e8), and Y/P0 = 5e3 still
//! keeps mean overlaps at a few 1e-4 of a grain area. Shear: ε̇ ≈ 0.43 s⁻¹,
//! I ≈ 0.43 × 6 mm × 0.376 s/m ≈ 1.0e-3 — quasi-static, at its upper edge. Relaxation stops
//! at a 3e-3 pressure fluctuation. Its pile (≈ 27 grains wide, 19 high) does not lock at high
//! friction as the old `tiny` did (below): 20 of 20 `sim campaign --preset quick` runs at μ = 1
//! and 10 (N = 5, 6, 13, 64) finished in session 10.
//!
//! # `tiny` — tests
//! 80 grains in a 0.05 m × 0.30 m domain (h0 ≈ 0.054 m, about 8 grains wide and 9 high),
//! Y = 1e8 N/m and Δt = 4e-6 s as in `quick` (Y/P0 = 5e3), v_y = 20 mm/s (ε̇ ≈ 0.37 s⁻¹,
//! I ≈ 8.4e-4), relaxation to a 1e-2 fluctuation. Finishes in seconds (≈ 2 s, 210 000 steps);
//! it is a smoke-and-determinism workload, not a physics result.
//!
//! Until session 10 it was 80 grains in a 0.08 m × 0.13 m domain (h0 ≈ 0.032 m, about 13 grains
//! wide and 5 high) with Y = 5e7 N/m (Y/P0 = 2.5e3), Δt = 6e-6 s and v_y = 10 mm/s. At μ ≥ 1
//! that short, wide pile locked: the top wall's pressure rose to 7–11 × P0 (2.3e5 N/m at
//! ε = 4.6 % in one run) and an overlap grew with the strain past the 5 % stability limit. Of
//! 100 `sim campaign --preset tiny` runs (60 over N = 5, 6, 13, 64 and the five μ; 40 of
//! N = 5, 6 at μ = 1 and 10) 11 stopped so, all at N = 5, 6 and μ ≥ 1, one of the demo's
//! (`QUADRON_DEMO_PRESET=tiny`) among them. Each change alone left failures: Y = 1e8 with
//! Δt = 4e-6 s (2 of the 60), P0 = 5e3 (1 of the 60), the taller domain (1 of the 40). The
//! taller domain with Y = 1e8 and Δt = 4e-6 s (P0 kept; v_y doubled, which keeps a run near
//! 2 s) finished 90 of 90 runs of N = 5, 6, 13, 64 and 128 over the five μ. Triangles (N = 3)
//! at μ = 10 lock in `tiny` still, as they did before.
//!
//! # Protocol choices common to all presets (not given by the paper)
//! * γ = 0.3 and k_T = Y/6: the engine's defaults (`crate::contact::params`).
//! * Tangential contact dashpot β_T = 1 (`crate::contact::params::DEFAULT_TANGENTIAL_DAMPING_RATIO`;
//!   not in the paper, not configurable yet): −β_T·γ√(mY)(w/l)·v_T between grains and a pure
//!   rolling torque −β_T·γ√(mY)(w/l)|r|²ω at the walls, outside the Coulomb cap and so active
//!   at μ = 0. It vanishes at rest (static forces unchanged) and scales with γ (stronger in
//!   deposition). It removes the spin that the area law's non-conservative torque pumps into
//!   near-round grains at μ = 0: without it, 64-gons never finished deposition and triangles
//!   never finished relaxation in `tiny`.
//! * Deposition runs at γ = 1.0 (`deposit.damping`) and ends at a mean kinetic energy of
//!   1e-6 J per grain (a r.m.s. speed of ≈ 5 mm/s for the mean grain mass), not before the
//!   free-fall time of the domain. Frictionless grains keep creeping at that level for long;
//!   the compression afterwards re-agitates the packing far more than that.
//! * Relaxation: the paper relaxed to a pressure fluctuation of 1e-14 (machine precision).
//!   The practical defaults are 1e-3 (`paper`), 3e-3 (`quick`), 1e-2 (`tiny`) over a window
//!   of steps, plus every wall's mean within `pressure_tolerance` of P0.
//! * Servo: α = 0.05; v_max 50 mm/s (`paper`) and 20 mm/s (`quick`, `tiny`) while
//!   compressing, 0.1–0.5 m/s during shear (side walls must follow dilatancy bursts); integral
//!   time τ_i = 5 ms for the walls' pressure hold (`crate::protocol::servo`). When gravity is
//!   switched off the frictionless pile unjams: it densifies from φ ≈ 0.80 to ≈ 0.87 before
//!   it bears P0, so the walls first close through it at v_max at a pressure near 0, and the
//!   servo slows them once it has jammed. In the `paper` domain with 600 grains, v_max = 10 mm/s
//!   spent 320 000 steps on that approach, 50 mm/s 60 000, and the final packing fraction was
//!   the same (0.869 and 0.872).

use super::{
    DepositConfig, DomainConfig, GrainsConfig, IsotropicConfig, MaterialConfig, RecordingConfig,
    ServoConfig, ShearConfig, SimConfig, TimeConfig,
};

/// Normal damping constant γ used by all presets [-]: the engine's default (see
/// [`crate::contact::params::DEFAULT_DAMPING`] for its derivation; not given in the paper).
pub const DEFAULT_DAMPING: f64 = crate::contact::params::DEFAULT_DAMPING;
/// Tangential stiffness k_T as a fraction of Y used by all presets [-]: the engine's default
/// ([`crate::contact::params::DEFAULT_TANGENTIAL_STIFFNESS_RATIO`] = 1/6; not in the paper).
pub const DEFAULT_KT_OVER_Y: f64 = crate::contact::params::DEFAULT_TANGENTIAL_STIFFNESS_RATIO;

/// γ during deposition used by all presets [-] (ζ ≈ 0.15–0.4 by the engine's estimate
/// ζ = (γ/2)·√(w/l)): grains falling ~0.3 m hit the pile at ~2 m/s and, at the material's
/// γ = 0.3, bounce up to a pile height above it for a simulated second.
pub const DEPOSIT_DAMPING: f64 = 1.0;

/// Servo relaxation α used by all presets [-]: the engine's default 0.05. The packing behind
/// the wall is far softer than the wall's own contacts, so the real correction per step is
/// much smaller than α; α = 0.01 made the compression of `quick` 5× slower, α = 0.2 gained
/// little over 0.05.
pub const SERVO_RELAXATION: f64 = 0.05;

/// A named starting point for a config.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Preset {
    /// ≤ 100 grains, seconds: for tests.
    Tiny,
    /// ≈ 600 grains through the whole protocol in a few minutes.
    Quick,
    /// Table I of the paper: ≈ 2500 grains.
    Paper,
}

impl Preset {
    /// All presets.
    pub const ALL: [Preset; 3] = [Preset::Tiny, Preset::Quick, Preset::Paper];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Tiny => "tiny",
            Preset::Quick => "quick",
            Preset::Paper => "paper",
        }
    }

    /// The preset's complete config (seed 1, hexagons, μ = 0.5).
    pub fn config(self) -> SimConfig {
        match self {
            Preset::Paper => paper(),
            Preset::Quick => quick(),
            Preset::Tiny => tiny(),
        }
    }
}

fn material(youngs_modulus: f64) -> MaterialConfig {
    MaterialConfig {
        youngs_modulus,
        density: 2830.0,
        damping: DEFAULT_DAMPING,
        tangential_stiffness: DEFAULT_KT_OVER_Y * youngs_modulus,
        friction: 0.5,
    }
}

fn grains(count: u32) -> GrainsConfig {
    GrainsConfig { sides: 6, count, radius_small: 2.5e-3, radius_large: 5e-3, fraction_small: 0.8 }
}

fn paper() -> SimConfig {
    SimConfig {
        seed: 1,
        grains: grains(2500),
        material: material(1e9),
        domain: DomainConfig { half_width: 0.20, height: 0.78 },
        time: TimeConfig { dt: 2e-6 },
        deposit: DepositConfig {
            gravity: 9.81,
            damping: DEPOSIT_DAMPING,
            kinetic_energy_per_grain: 1e-6,
            max_steps: 3_000_000,
        },
        isotropic: IsotropicConfig {
            pressure: 2e4,
            pressure_tolerance: 0.01,
            fluctuation_tolerance: 1e-3,
            fluctuation_window: 10_000,
            compress_max_steps: 3_000_000,
            relax_max_steps: 2_000_000,
        },
        shear: ShearConfig { top_velocity: 0.01, strain_max: 0.16, max_steps: 6_000_000 },
        servo: ServoConfig { relaxation: SERVO_RELAXATION, compress_max_velocity: 0.05, shear_max_velocity: 0.1, integral_time: 0.005 },
        recording: RecordingConfig {
            frame_strain_step: 1e-3,
            stats_interval: 1e-3,
            // ~3 s of shear → 60 scenes (≈170 kB each at 2500 grains): the scene stays
            // below a third of the file (see BENCHMARKS.md).
            scene_interval: 5e-2,
        },
    }
}

fn quick() -> SimConfig {
    SimConfig {
        seed: 1,
        grains: grains(600),
        material: material(1e8),
        domain: DomainConfig { half_width: 0.08, height: 0.44 },
        time: TimeConfig { dt: 4e-6 },
        deposit: DepositConfig {
            gravity: 9.81,
            damping: DEPOSIT_DAMPING,
            kinetic_energy_per_grain: 1e-6,
            max_steps: 1_000_000,
        },
        isotropic: IsotropicConfig {
            pressure: 2e4,
            pressure_tolerance: 0.01,
            fluctuation_tolerance: 3e-3,
            fluctuation_window: 5_000,
            compress_max_steps: 1_000_000,
            relax_max_steps: 1_000_000,
        },
        shear: ShearConfig { top_velocity: 0.05, strain_max: 0.16, max_steps: 1_000_000 },
        servo: ServoConfig { relaxation: SERVO_RELAXATION, compress_max_velocity: 0.02, shear_max_velocity: 0.5, integral_time: 0.005 },
        recording: RecordingConfig {
            frame_strain_step: 1e-3,
            stats_interval: 1e-3,
            scene_interval: 4e-2,
        },
    }
}

fn tiny() -> SimConfig {
    SimConfig {
        seed: 1,
        grains: grains(80),
        material: material(1e8),
        domain: DomainConfig { half_width: 0.025, height: 0.3 },
        time: TimeConfig { dt: 4e-6 },
        deposit: DepositConfig {
            gravity: 9.81,
            damping: DEPOSIT_DAMPING,
            kinetic_energy_per_grain: 1e-6,
            max_steps: 300_000,
        },
        isotropic: IsotropicConfig {
            pressure: 2e4,
            pressure_tolerance: 0.02,
            fluctuation_tolerance: 1e-2,
            fluctuation_window: 1_000,
            compress_max_steps: 300_000,
            relax_max_steps: 300_000,
        },
        shear: ShearConfig { top_velocity: 0.02, strain_max: 0.16, max_steps: 300_000 },
        servo: ServoConfig { relaxation: SERVO_RELAXATION, compress_max_velocity: 0.02, shear_max_velocity: 0.3, integral_time: 0.005 },
        recording: RecordingConfig {
            frame_strain_step: 1e-3,
            stats_interval: 1e-3,
            scene_interval: 2e-2,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::validate;

    #[test]
    fn every_preset_is_valid() {
        for p in Preset::ALL {
            let cfg = p.config();
            validate(&cfg).unwrap_or_else(|e| panic!("preset {} invalid: {e}", p.name()));
        }
    }

    #[test]
    fn paper_preset_is_table_one() {
        let c = Preset::Paper.config();
        assert_eq!(c.material.youngs_modulus, 1e9);
        assert_eq!(c.material.density, 2830.0);
        assert_eq!(c.isotropic.pressure, 2e4);
        assert_eq!(c.shear.top_velocity, 0.01);
        assert_eq!(c.time.dt, 2e-6);
        assert_eq!((c.grains.radius_small, c.grains.radius_large), (2.5e-3, 5e-3));
        assert_eq!(c.grains.fraction_small, 0.8);
        assert!((2200..=2750).contains(&c.grains.count));
        // The box holds the paper's largest count too.
        assert!(crate::protocol::generate::Lattice::of(&c).capacity() >= 2750);
    }

    #[test]
    fn sizes_of_presets() {
        assert!(Preset::Tiny.config().grains.count <= 100);
        let q = Preset::Quick.config().grains.count;
        assert!((500..=700).contains(&q));
    }

    #[test]
    fn quick_is_quasi_static() {
        let q = Preset::Quick.config();
        // h0 ≈ 0.11 m after deposition and compression.
        assert!(q.inertial_number(0.11) <= 1.1e-3, "I = {}", q.inertial_number(0.11));
        let p = Preset::Paper.config();
        assert!(p.inertial_number(0.19) < 2e-4);
    }
}
