//! Assembling the recorded messages from the engine state: `/run`, analysis frames
//! (`/particles` + `/contacts` + `/walls` with one frame index), stats-rate `/walls` and
//! `/stats`. Every message carries `schema_version` = [`quadron::SCHEMA_VERSION`].

use quadron::model::{Frame, Phase, PhaseSpec, Run, Stats, Wall, Walls};

use crate::config::SimConfig;
use crate::world::World;

/// The strain reference of the shear: ε = (h0 − h)/h0 with h = top − bottom, 0 before shear.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StrainRef {
    /// Height h0 at the start of shear \[m\]; `None` before shear.
    pub h0: Option<f64>,
}

impl StrainRef {
    /// Current height h = top − bottom \[m\].
    pub fn height(world: &World) -> f64 {
        world.wall_position(Wall::Top) - world.wall_position(Wall::Bottom)
    }

    /// Current strain ε [-] (0 before shear).
    pub fn strain(&self, world: &World) -> f64 {
        match self.h0 {
            Some(h0) => (h0 - StrainRef::height(world)) / h0,
            None => 0.0,
        }
    }
}

/// The end criteria of the phases, as recorded in `/run.phases`.
pub fn phase_specs(cfg: &SimConfig) -> Vec<PhaseSpec> {
    let i = &cfg.isotropic;
    let spec = |phase: Phase, ends_when: String| PhaseSpec { phase: phase as i32, ends_when };
    vec![
        spec(
            Phase::Deposit,
            format!(
                "t >= sqrt(2 height / g) and kinetic energy per grain < {:e} J (mu = 0, g = {} m/s^2, gamma = {})",
                cfg.deposit.kinetic_energy_per_grain, cfg.deposit.gravity, cfg.deposit.damping
            ),
        ),
        spec(
            Phase::Compress,
            format!("|P_w - P0| <= {} P0 on every wall (P0 = {:e} N/m, g = 0, mu = 0)", i.pressure_tolerance, i.pressure),
        ),
        spec(
            Phase::Relax,
            format!(
                "over {} steps every wall pressure has (max - min)/P0 <= {:e} and |mean - P0| <= {} P0",
                i.fluctuation_window, i.fluctuation_tolerance, i.pressure_tolerance
            ),
        ),
        spec(
            Phase::Shear,
            format!(
                "strain (h0 - h)/h0 >= {} (top wall at -{} m/s, side walls servo at P0, mu = {})",
                cfg.shear.strain_max, cfg.shear.top_velocity, cfg.material.friction
            ),
        ),
        spec(Phase::Done, "run finished".to_string()),
    ]
}

/// The `/run` message of `cfg` (logged at t = 0).
pub fn run_message(cfg: &SimConfig) -> Run {
    let g = &cfg.grains;
    let m = &cfg.material;
    Run {
        schema_version: quadron::SCHEMA_VERSION,
        code_version: quadron::record::code_version(),
        writer: "sim".to_string(),
        config_toml: cfg.to_toml(),
        seed: cfg.seed,
        sides: g.sides,
        particle_count: g.count,
        radius_small: g.radius_small,
        radius_large: g.radius_large,
        fraction_small: g.fraction_small,
        density: m.density,
        youngs_modulus: m.youngs_modulus,
        friction: m.friction,
        pressure: cfg.isotropic.pressure,
        top_velocity: cfg.shear.top_velocity,
        dt: cfg.time.dt,
        gravity: cfg.deposit.gravity,
        damping: m.damping,
        tangential_stiffness: m.tangential_stiffness,
        strain_max: cfg.shear.strain_max,
        frame_strain_step: cfg.recording.frame_strain_step,
        box_half_width: cfg.domain.half_width,
        box_height: cfg.domain.height,
        phases: phase_specs(cfg),
    }
}

/// The wall state; `frame` is the frame index or −1 for a stats-rate sample.
pub fn walls_message(world: &World, phase: Phase, frame: i64, strain: f64) -> Walls {
    let pos = |w| world.wall_position(w);
    let vel = |w| world.wall_velocity(w);
    let force = |w| world.wall_force(w);
    let p = |w| world.wall_pressure(w);
    Walls {
        schema_version: quadron::SCHEMA_VERSION,
        frame,
        time: world.time(),
        phase: phase as i32,
        left: pos(Wall::Left),
        right: pos(Wall::Right),
        bottom: pos(Wall::Bottom),
        top: pos(Wall::Top),
        left_velocity: vel(Wall::Left),
        right_velocity: vel(Wall::Right),
        bottom_velocity: vel(Wall::Bottom),
        top_velocity: vel(Wall::Top),
        force_left: force(Wall::Left),
        force_right: force(Wall::Right),
        force_bottom: force(Wall::Bottom),
        force_top: force(Wall::Top),
        pressure_left: p(Wall::Left),
        pressure_right: p(Wall::Right),
        pressure_bottom: p(Wall::Bottom),
        pressure_top: p(Wall::Top),
        strain,
    }
}

/// The `/stats` sample.
pub fn stats_message(world: &World, phase: Phase, strain: f64) -> Stats {
    let c = world.contact_stats();
    Stats {
        schema_version: quadron::SCHEMA_VERSION,
        time: world.time(),
        phase: phase as i32,
        step: world.step_count(),
        kinetic_energy: world.kinetic_energy(),
        mean_overlap: c.mean_overlap,
        max_overlap: c.max_overlap,
        contact_count: c.contacts,
        wall_contact_count: c.wall_contacts,
        coordination: c.coordination,
        strain,
    }
}

/// An analysis frame with index `index`: particles, contacts and walls of the same instant.
/// `frame` is reused to keep the column allocations.
pub fn fill_frame(world: &World, index: u64, phase: Phase, strain: f64, frame: &mut Frame) {
    let t = world.time();
    world.fill_particles(&mut frame.particles);
    let p = &mut frame.particles;
    p.schema_version = quadron::SCHEMA_VERSION;
    p.frame = index;
    p.time = t;
    p.phase = phase as i32;
    world.fill_contacts(&mut frame.contacts);
    let c = &mut frame.contacts;
    c.schema_version = quadron::SCHEMA_VERSION;
    c.frame = index;
    c.time = t;
    frame.walls = walls_message(world, phase, index as i64, strain);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Preset;
    use crate::protocol::{generate::generate_grains, world_config};

    #[test]
    fn run_message_carries_the_effective_config() {
        let cfg = Preset::Tiny.config();
        let run = run_message(&cfg);
        assert_eq!(run.schema_version, quadron::SCHEMA_VERSION);
        assert_eq!(run.writer, "sim");
        assert_eq!(SimConfig::from_toml(&run.config_toml).unwrap(), cfg);
        assert_eq!((run.seed, run.sides, run.particle_count), (cfg.seed, 6, cfg.grains.count));
        assert_eq!((run.dt, run.pressure, run.youngs_modulus), (cfg.time.dt, 2e4, cfg.material.youngs_modulus));
        let phases: Vec<i32> = run.phases.iter().map(|p| p.phase).collect();
        let want = [Phase::Deposit, Phase::Compress, Phase::Relax, Phase::Shear, Phase::Done];
        assert_eq!(phases, want.map(|p| p as i32));
        assert!(run.phases.iter().all(|p| !p.ends_when.is_empty()));
    }

    #[test]
    fn frame_members_share_index_time_and_version() {
        let cfg = Preset::Tiny.config();
        let world = World::new(world_config(&cfg, 1), &generate_grains(&cfg)).unwrap();
        let mut f = Frame::default();
        fill_frame(&world, 7, Phase::Deposit, 0.0, &mut f);
        assert_eq!((f.particles.frame, f.contacts.frame, f.walls.frame), (7, 7, 7));
        assert_eq!(f.particles.schema_version, quadron::SCHEMA_VERSION);
        assert_eq!(f.contacts.schema_version, quadron::SCHEMA_VERSION);
        assert_eq!(f.walls.schema_version, quadron::SCHEMA_VERSION);
        assert_eq!(f.particles.phase, Phase::Deposit as i32);
        assert_eq!(f.grain_count(), cfg.grains.count as usize);
        let d = &cfg.domain;
        assert_eq!((f.walls.left, f.walls.right, f.walls.top), (-d.half_width, d.half_width, d.height), "the initial domain");
        let w = walls_message(&world, Phase::Relax, -1, 0.0);
        assert_eq!(w.frame, -1);
        let s = stats_message(&world, Phase::Relax, 0.0);
        assert_eq!((s.step, s.phase), (0, Phase::Relax as i32));
    }

    #[test]
    fn strain_is_relative_to_the_shear_start_height() {
        let cfg = Preset::Tiny.config();
        let world = World::new(world_config(&cfg, 1), &generate_grains(&cfg)).unwrap();
        assert_eq!(StrainRef::default().strain(&world), 0.0);
        let h = StrainRef::height(&world);
        let s = StrainRef { h0: Some(h * 1.25) };
        assert!((s.strain(&world) - 0.2).abs() < 1e-12);
    }
}
