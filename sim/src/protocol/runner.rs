//! The protocol state machine: deposit → compress → relax → shear → done, with the recording
//! cadence (analysis frames, stats-rate `/walls` + `/stats`, display-rate `/scene`).
//!
//! Every phase has a step cap from the config; reaching it is [`ProtocolError::StepCap`].
//! A raised stop flag (Ctrl-C) ends stepping with [`ProtocolError::Interrupted`]; an engine
//! error (e.g. instability) ends it with [`ProtocolError::Engine`]. In every case what was
//! handed to the sink so far stays there, and the caller finishes the file.

use std::sync::atomic::{AtomicBool, Ordering};

use quadron::model::{Frame, Phase, Wall};

use super::messages::{fill_frame, run_message, stats_message, walls_message, StrainRef};
use super::phases::{all_within, deposit_done, deposit_min_time, pressures, RelaxWindow};
use super::progress::{phase_name, Observer, Snapshot};
use super::servo::{PressureHold, ISOTROPIC, SIDES};
use super::outcome::{ProtocolError, Summary};
use super::sink::RecordSink;
use super::{generate::generate_grains, world_config};
use crate::config::SimConfig;
use crate::world::{ServoParams, WallControl, World};

/// Steps between progress updates.
const PROGRESS_EVERY: u64 = 200;
/// Steps between kinetic-energy checks of the deposition criterion.
const DEPOSIT_CHECK_EVERY: u64 = 10;

/// Gap left between the pile's highest circumcircle and the lid when it is lowered after
/// deposition, in units of r_s (the servo closes it at its maximum speed).
const LID_GAP: f64 = 0.1;

/// Highest point of any grain's circumcircle max(y + r) [m].
fn pile_top(world: &World) -> f64 {
    let g = world.grains();
    g.pos.iter().zip(&g.radius).map(|(p, r)| p[1] + r).fold(f64::NEG_INFINITY, f64::max)
}

fn fmt_pressures(p: &[f64; 4]) -> String {
    format!("[{:.4e} {:.4e} {:.4e} {:.4e}]", p[0], p[1], p[2], p[3])
}

struct Protocol<'a> {
    cfg: &'a SimConfig,
    world: World,
    sink: &'a mut (dyn RecordSink + Send),
    observer: &'a mut (dyn Observer + Send),
    stop: &'a AtomicBool,
    strain: StrainRef,
    frames: u64,
    buf: Frame,
    stats_every: u64,
    scene_every: u64,
    side_pressure_sum: f64,
    side_pressure_n: u64,
    phase_steps: Vec<(Phase, u64)>,
}

/// Run the whole protocol of `cfg` (validated) with `threads` worker threads.
pub fn run_protocol(
    cfg: &SimConfig,
    threads: usize,
    sink: &mut (dyn RecordSink + Send),
    observer: &mut (dyn Observer + Send),
    stop: &AtomicBool,
) -> Result<Summary, ProtocolError> {
    let grains = generate_grains(cfg);
    let world = World::new(world_config(cfg, threads), &grains).map_err(ProtocolError::Setup)?;
    let mut p = Protocol {
        cfg,
        world,
        sink,
        observer,
        stop,
        strain: StrainRef::default(),
        frames: 0,
        buf: Frame::default(),
        stats_every: cfg.stats_every(),
        scene_every: cfg.scene_every(),
        side_pressure_sum: 0.0,
        side_pressure_n: 0,
        phase_steps: Vec::new(),
    };
    let result = p.run();
    p.observer.finish();
    result
}

impl Protocol<'_> {
    fn run(&mut self) -> Result<Summary, ProtocolError> {
        let cfg = self.cfg;
        self.sink.run(&run_message(cfg))?;
        self.record_frame(Phase::Deposit)?;
        self.cadence(Phase::Deposit, true)?;

        // 1. Deposit: gravity on, μ = 0, walls fixed.
        for w in Wall::ALL {
            self.world.set_wall_control(w, WallControl::Fixed);
        }
        self.world.set_friction(0.0);
        self.world.set_gravity(cfg.deposit.gravity);
        let t_min = deposit_min_time(cfg);
        self.phase(Phase::Deposit, cfg.deposit.max_steps, "deposit.max_steps", |p, n| {
            n.is_multiple_of(DEPOSIT_CHECK_EVERY) && deposit_done(&p.world, cfg, t_min)
        })?;

        // 2. Compress: gravity off; the lid is brought down onto the pile (just above its
        // highest circumcircle), then left, right and top walls servo to P0.
        let p0 = cfg.isotropic.pressure;
        self.world.set_gravity(0.0);
        self.world.set_damping(cfg.material.damping);
        self.world.set_servo_params(ServoParams {
            relaxation: cfg.servo.relaxation,
            max_velocity: cfg.servo.compress_max_velocity,
        });
        let lid = pile_top(&self.world) + LID_GAP * cfg.grains.radius_small;
        if lid < self.world.wall_position(Wall::Top) {
            self.world.set_wall_position(Wall::Top, lid);
        }
        // the servos' targets integrate the pressure error (see `servo`), so that the walls
        // hold P0 while the pile creeps
        let mut hold = PressureHold::new(&mut self.world, ISOTROPIC, p0, cfg.servo.integral_time);
        let tol = cfg.isotropic.pressure_tolerance;
        self.phase(Phase::Compress, cfg.isotropic.compress_max_steps, "isotropic.compress_max_steps", |p, _| {
            hold.update(&mut p.world);
            all_within(&pressures(&p.world), p0, tol)
        })?;

        // 3. Relax: same boundary conditions until the pressure fluctuation has decayed.
        let mut window = RelaxWindow::new(cfg.isotropic.fluctuation_window, p0);
        let ftol = cfg.isotropic.fluctuation_tolerance;
        self.phase(Phase::Relax, cfg.isotropic.relax_max_steps, "isotropic.relax_max_steps", |p, _| {
            hold.update(&mut p.world);
            window.push(pressures(&p.world)).is_some_and(|r| r.settled(ftol, tol))
        })?;

        // 4. Shear: μ on, top wall down at v_y, side walls servo at P0.
        let h0 = StrainRef::height(&self.world);
        self.strain = StrainRef { h0: Some(h0) };
        self.world.set_friction(cfg.material.friction);
        self.world.set_servo_params(ServoParams {
            relaxation: cfg.servo.relaxation,
            max_velocity: cfg.servo.shear_max_velocity,
        });
        self.world.set_wall_control(Wall::Top, WallControl::Velocity(-cfg.shear.top_velocity));
        let mut hold = PressureHold::new(&mut self.world, SIDES, p0, cfg.servo.integral_time);
        let de = cfg.recording.frame_strain_step;
        let emax = cfg.shear.strain_max;
        let mut next_k: u64 = 1;
        let shear_steps = self.steps(Phase::Shear, cfg.shear.max_steps, "shear.max_steps", |p, _| {
            hold.update(&mut p.world);
            let eps = p.strain.strain(&p.world);
            // Same tolerance as the frame thresholds, so the last frame (k·Δε = ε_max) ends it.
            let done = eps >= emax - 1e-12;
            let mut wrote = false;
            if eps >= next_k as f64 * de - 1e-12 || done {
                p.record_frame(Phase::Shear)?;
                wrote = true;
                while next_k as f64 * de - 1e-12 <= eps {
                    next_k += 1;
                }
            }
            Ok((done, wrote))
        })?;
        self.end_phase(Phase::Shear, shear_steps);

        // 5. Done: a last /walls + /stats sample marks the end.
        let eps = self.strain.strain(&self.world);
        self.sink.walls(&walls_message(&self.world, Phase::Done, -1, eps))?;
        self.sink.stats(&stats_message(&self.world, Phase::Done, eps))?;
        let mean_side_pressure = if self.side_pressure_n > 0 {
            self.side_pressure_sum / self.side_pressure_n as f64
        } else {
            f64::NAN
        };
        Ok(Summary {
            phase_steps: self.phase_steps.clone(),
            frames: self.frames,
            steps: self.world.step_count(),
            time: self.world.time(),
            h0,
            strain: eps,
            mean_side_pressure,
            inertial_number: cfg.inertial_number(h0),
        })
    }

    /// Step a pre-shear phase until `done(self, steps_in_phase)`, then record its end frame.
    fn phase(
        &mut self,
        phase: Phase,
        cap: u64,
        field: &'static str,
        mut done: impl FnMut(&mut Self, u64) -> bool,
    ) -> Result<(), ProtocolError> {
        let n = self.steps(phase, cap, field, |p, n| Ok((done(p, n), false)))?;
        self.record_frame(phase)?;
        self.end_phase(phase, n);
        Ok(())
    }

    /// The step loop of one phase. `check` returns (phase over, analysis frame written).
    fn steps(
        &mut self,
        phase: Phase,
        cap: u64,
        field: &'static str,
        mut check: impl FnMut(&mut Self, u64) -> Result<(bool, bool), ProtocolError>,
    ) -> Result<u64, ProtocolError> {
        let mut n = 0;
        loop {
            if n >= cap {
                let s = self.snapshot(phase);
                return Err(ProtocolError::StepCap {
                    phase: phase_name(phase),
                    cap,
                    field,
                    state: format!(
                        "t = {:.6} s, ε = {:.5}, P[l r b t] = {} N/m, Ek = {:.3e} J",
                        s.time, s.strain, fmt_pressures(&s.pressures), s.kinetic_energy
                    ),
                });
            }
            if self.stop.load(Ordering::Relaxed) {
                return Err(ProtocolError::Interrupted {
                    phase: phase_name(phase),
                    step: self.world.step_count(),
                    time: self.world.time(),
                    frames: self.frames,
                });
            }
            self.world.step().map_err(|source| ProtocolError::Engine {
                phase: phase_name(phase),
                step: self.world.step_count(),
                time: self.world.time(),
                source,
            })?;
            n += 1;
            let (over, wrote) = check(self, n)?;
            self.cadence(phase, wrote)?;
            if over {
                return Ok(n);
            }
        }
    }

    fn end_phase(&mut self, phase: Phase, steps: u64) {
        self.phase_steps.push((phase, steps));
        let s = self.snapshot(phase);
        self.observer.phase_done(&s, steps);
    }

    /// Stats-rate, display-rate and progress output after a step.
    fn cadence(&mut self, phase: Phase, frame_written: bool) -> Result<(), ProtocolError> {
        let n = self.world.step_count();
        if n.is_multiple_of(self.stats_every) {
            let eps = self.strain.strain(&self.world);
            if !frame_written {
                self.sink.walls(&walls_message(&self.world, phase, -1, eps))?;
            }
            self.sink.stats(&stats_message(&self.world, phase, eps))?;
            if phase == Phase::Shear {
                let p = pressures(&self.world);
                self.side_pressure_sum += 0.5 * (p[0] + p[1]);
                self.side_pressure_n += 1;
            }
        }
        if n.is_multiple_of(self.scene_every) {
            if !frame_written {
                let eps = self.strain.strain(&self.world);
                fill_frame(&self.world, self.frames, phase, eps, &mut self.buf);
            }
            self.sink.scene(&self.buf)?;
        }
        if n.is_multiple_of(PROGRESS_EVERY) {
            let s = self.snapshot(phase);
            self.observer.update(&s);
        }
        Ok(())
    }

    /// Write an analysis frame of the current state (it stays in `buf` for a scene).
    fn record_frame(&mut self, phase: Phase) -> Result<(), ProtocolError> {
        let eps = self.strain.strain(&self.world);
        fill_frame(&self.world, self.frames, phase, eps, &mut self.buf);
        self.sink.frame(&self.buf)?;
        self.frames += 1;
        Ok(())
    }

    fn snapshot(&self, phase: Phase) -> Snapshot {
        Snapshot {
            phase,
            step: self.world.step_count(),
            time: self.world.time(),
            strain: self.strain.strain(&self.world),
            strain_max: self.cfg.shear.strain_max,
            pressures: pressures(&self.world),
            kinetic_energy: self.world.kinetic_energy(),
            frames: self.frames,
        }
    }
}
