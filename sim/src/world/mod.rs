//! The DEM world: grains, walls, contacts and the time step.
//!
//! * [`config`]: inputs ([`WorldConfig`], [`GrainInit`], [`WallControl`], …) and the dt bound.
//! * [`grains`]: structure-of-arrays storage of the grains.
//! * [`neighbors`]: Verlet list with skin, from a cell list, carrying the contact history.
//! * [`pairs`]: narrow phase + contact law of a grain pair.
//! * [`walls`]: walls, servo, grain–wall contacts.
//! * [`step`]: velocity-Verlet integration and the parallel, deterministic force loop.
//! * [`output`]: energy, statistics and the `/particles` and `/contacts` columns.

pub mod checks;
pub mod config;
pub mod error;
pub mod grains;
pub mod neighbors;
pub mod output;
pub mod pairs;
pub mod relax;
pub mod spans;
pub mod step;
pub mod team;
pub mod walls;

pub use config::{
    stable_dt_bound, BoxWalls, GrainInit, MaterialParams, ServoParams, StabilityLimits,
    WallControl, WorldConfig,
};
pub use error::{Instability, SimError};
pub use output::ContactStats;
pub use quadron::model::Wall;

use grains::Grains;
use neighbors::NeighborList;
use walls::{WallSlot, WallState};

/// Verlet skin as a fraction of the smallest circum-radius (default 0.2): larger skins mean
/// rarer rebuilds but more candidate pairs.
pub const DEFAULT_SKIN_FRACTION: f64 = 0.2;

/// Partial results of a block of grains in the parallel loops (its kick and drift; its pairs
/// as i, its wall contacts and its second kick): maxima and flags, which do not depend on how
/// the work is cut (see [`spans`]).
#[derive(Clone, Copy, Debug, Default)]
struct BlockPartial {
    max_disp2: f64,
    /// Some grain of the span moved more than [`StabilityLimits::max_step_fraction`] of its
    /// radius in the step (the fraction itself is found by [`World::check`] only then).
    runaway: bool,
    bad: bool,
    max_overlap: f64,
    /// The block's time in the last step's force loop [ns] (≥ 1), for
    /// cutting the next step's loop into spans of equal time (see `spans::block_cuts`); it
    /// changes no result.
    cost: u32,
}

/// `World::wall_held` with every wall's bit set.
const ALL_WALLS_HELD: u8 = 0b1111;

/// A 2D polygon DEM world (see the module docs).
pub struct World {
    params: MaterialParams,
    dt: f64,
    gravity: f64,
    time: f64,
    steps: u64,
    grains: Grains,
    nl: NeighborList,
    walls: WallState,
    wall_slots: Vec<[WallSlot; 4]>,
    /// Per grain, bit w set unless slot w of `wall_slots` is known to be empty (area and
    /// history 0): the force loop reads a grain's wall slots only where a bit is set, so that the
    /// ~190 bytes of slots of each of the many grains far from every wall are not loaded at
    /// every step. Set for all walls wherever slots are written outside the force loop.
    wall_held: Vec<u8>,
    servo: ServoParams,
    limits: StabilityLimits,
    threads: usize,
    /// The step threads (threads > 1).
    team: Option<team::Team>,
    /// Per block of [`step::GRAIN_CHUNK`] grains: the last step's partials of the force loop
    /// and, with step threads, of the kick–drift loop (on one thread that loop keeps its
    /// partial in the first, for all grains).
    grain_partials: Vec<BlockPartial>,
    /// With step threads, thread t's range of grain blocks in this step's loops:
    /// `cuts[t]..cuts[t + 1]` ([`spans::sticky_cuts`]).
    cuts: Vec<usize>,
    /// Per block of grains as in `grain_partials`: the grains in contact with a wall,
    /// ascending (for [`walls::wall_sums`]).
    wall_touching: Vec<Vec<u32>>,
    /// Per grain, the pair forces Σ F, Σ τ summed by the force loop (in [`step`]'s order).
    pair_sums: Vec<[f64; 3]>,
    /// The velocities v(t + Δt) the force loop writes, while the pairs still read the
    /// half-step velocities in `grains` (swapped in after the loop).
    vel_next: Vec<[f64; 3]>,
    /// Per step thread t, copies of the pairs (i, j) with i before t's grains and j among them,
    /// which t evaluates besides their owner (see [`step`]); thread 0 has none.
    ghosts: Vec<Vec<neighbors::PairSlot>>,
    /// Per step thread, the list positions of its ghosts, and the list (its rebuild count) and
    /// the cuts they were collected for.
    ghost_ids: Vec<Vec<u32>>,
    ghost_ids_for: Option<(u64, Vec<usize>)>,
    /// This step's kick–drift loop has copied the ghosts (for the list of that time).
    ghosts_copied: bool,
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("grains", &self.grains.len())
            .field("time", &self.time)
            .field("steps", &self.steps)
            .field("threads", &self.threads)
            .finish()
    }
}

impl World {
    /// Build a world: validates the configuration and the grains, rejects Δt above
    /// [`stable_dt_bound`] of the lightest grain, builds the neighbour list and evaluates the
    /// initial forces (with Ȧ = 0, so pre-existing overlaps are not damped on the first step).
    pub fn new(cfg: WorldConfig, grains: &[GrainInit]) -> Result<World, SimError> {
        cfg.validate()?;
        if grains.is_empty() {
            return Err(SimError::InvalidGrain {
                index: 0,
                reason: "no grains".into(),
            });
        }
        for (k, g) in grains.iter().enumerate() {
            g.validate(k)?;
        }
        let g = Grains::new(grains, &cfg.params);
        let min_mass = g.mass.iter().cloned().fold(f64::INFINITY, f64::min);
        let bound = stable_dt_bound(min_mass, cfg.params.youngs_modulus);
        if cfg.dt > bound {
            return Err(SimError::InvalidTimeStep { dt: cfg.dt, bound });
        }
        let threads = if cfg.threads == 0 {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        } else {
            cfg.threads
        };
        let team = if threads > 1 {
            Some(team::Team::new(threads).map_err(|e| SimError::ThreadPool {
                threads,
                message: e.to_string(),
            })?)
        } else {
            None
        };
        let skin = DEFAULT_SKIN_FRACTION * g.min_radius();
        let n = g.len();
        let grain_blocks = n.div_ceil(step::GRAIN_CHUNK);
        let mut w = World {
            params: cfg.params,
            dt: cfg.dt,
            gravity: cfg.gravity,
            time: 0.0,
            steps: 0,
            grains: g,
            nl: NeighborList::new(skin),
            walls: WallState::new(&cfg.walls),
            wall_slots: vec![
                [WallSlot {
                    a_prev: -1.0,
                    ..Default::default()
                }; 4];
                n
            ],
            wall_held: vec![ALL_WALLS_HELD; n],
            servo: ServoParams::default(),
            limits: StabilityLimits::default(),
            threads,
            team,
            grain_partials: vec![BlockPartial::default(); grain_blocks],
            cuts: spans::block_cuts(&vec![BlockPartial::default(); grain_blocks], threads),
            wall_touching: vec![Vec::new(); grain_blocks],
            pair_sums: vec![[0.0; 3]; n],
            vel_next: vec![[0.0; 3]; n],
            ghosts: vec![Vec::new(); threads],
            ghost_ids: vec![Vec::new(); threads],
            ghost_ids_for: None,
            ghosts_copied: false,
        };
        w.rebuild_neighbors();
        for p in &mut w.nl.pairs {
            p.a_prev = -1.0;
        }
        w.compute_forces(0.0);
        Ok(w)
    }

    /// Simulation time t \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Number of steps taken.
    pub fn step_count(&self) -> u64 {
        self.steps
    }

    /// Time step Δt \[s\].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Worker threads in use.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Material parameters in use.
    pub fn params(&self) -> &MaterialParams {
        &self.params
    }

    /// Gravity g [m/s²] along −y (0 = off).
    pub fn set_gravity(&mut self, g: f64) {
        self.gravity = g;
    }

    /// Gravity g [m/s²] along −y.
    pub fn gravity(&self) -> f64 {
        self.gravity
    }

    /// Inter-particle friction μ (walls stay frictionless). Takes effect at the next step.
    pub fn set_friction(&mut self, mu: f64) {
        self.params.friction = mu;
    }

    /// Damping constant γ.
    pub fn set_damping(&mut self, gamma: f64) {
        self.params.damping = gamma;
    }

    /// Control of a movable wall; the bottom wall is always fixed (the call is ignored for it).
    pub fn set_wall_control(&mut self, wall: Wall, c: WallControl) {
        if wall != Wall::Bottom {
            self.walls.control[walls::index(wall)] = c;
        }
    }

    /// Current control of a wall.
    pub fn wall_control(&self, wall: Wall) -> WallControl {
        self.walls.control[walls::index(wall)]
    }

    /// Servo gain and speed limit (see [`ServoParams`]).
    pub fn set_servo_params(&mut self, s: ServoParams) {
        self.servo = s;
    }

    pub fn servo_params(&self) -> ServoParams {
        self.servo
    }

    /// Instability thresholds (see [`StabilityLimits`]).
    pub fn set_stability_limits(&mut self, l: StabilityLimits) {
        self.limits = l;
    }

    /// Wall position \[m\] (y of bottom/top, x of left/right).
    pub fn wall_position(&self, w: Wall) -> f64 {
        self.walls.pos[walls::index(w)]
    }

    /// Move a wall to a position \[m\] (e.g. to bring the lid down onto a deposited pile).
    pub fn set_wall_position(&mut self, w: Wall, pos: f64) {
        self.walls.pos[walls::index(w)] = pos;
    }

    /// Wall velocity [m/s] in the last step (x for side walls, y for top/bottom).
    pub fn wall_velocity(&self, w: Wall) -> f64 {
        self.walls.vel[walls::index(w)]
    }

    /// Magnitude of the total normal force the grains exert on the wall \[N\].
    pub fn wall_force(&self, w: Wall) -> f64 {
        self.walls.force[walls::index(w)]
    }

    /// Wall pressure = force / current wall length [N/m].
    pub fn wall_pressure(&self, w: Wall) -> f64 {
        self.walls.pressure(walls::index(w))
    }

    /// Number of grains.
    pub fn grain_count(&self) -> usize {
        self.grains.len()
    }

    /// Mass of the lightest grain \[kg\].
    pub fn min_mass(&self) -> f64 {
        self.grains
            .mass
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min)
    }

    /// Total mass \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.grains.mass.iter().sum()
    }

    /// Kinetic energy, translational + rotational \[J\].
    pub fn kinetic_energy(&self) -> f64 {
        self.grains.kinetic_energy()
    }

    /// Number of neighbour-list rebuilds so far.
    pub fn neighbor_rebuilds(&self) -> u64 {
        self.nl.rebuilds
    }

    /// Read access to the grain columns.
    pub fn grains(&self) -> &Grains {
        &self.grains
    }

    /// Set a grain's velocity (v_x, v_y, ω) (for tests and initial conditions).
    pub fn set_velocity(&mut self, grain: usize, v: [f64; 3]) {
        self.grains.vel[grain] = v;
    }

    fn rebuild_neighbors(&mut self) {
        // refresh the incrementally rotated orientation frames from θ
        for (p, &t) in self.grains.pos.iter_mut().zip(&self.grains.theta) {
            let (s, c) = t.sin_cos();
            p[2] = c;
            p[3] = s;
        }
        self.nl.rebuild(&self.grains);
    }
}
