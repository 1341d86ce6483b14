//! Progress reporting of a run: the protocol calls an [`Observer`] every few hundred steps;
//! [`ProgressBar`] draws it with indicatif on stderr (phase, strain, wall pressures, ETA).

use std::time::{Duration, Instant};

use quadron::model::Phase;

/// The state shown by a progress display.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    pub phase: Phase,
    /// Total integration steps so far.
    pub step: u64,
    /// Simulation time t \[s\].
    pub time: f64,
    /// Strain ε [-] (0 before shear) and its target ε_max.
    pub strain: f64,
    pub strain_max: f64,
    /// Wall pressures [N/m]: left, right, bottom, top.
    pub pressures: [f64; 4],
    /// Kinetic energy \[J\].
    pub kinetic_energy: f64,
    /// Analysis frames written so far.
    pub frames: u64,
}

/// Receives progress updates and phase ends.
pub trait Observer {
    fn update(&mut self, s: &Snapshot);
    /// A phase ended at `s`; `steps` is its step count.
    fn phase_done(&mut self, s: &Snapshot, steps: u64);
    /// The run ended (successfully or not).
    fn finish(&mut self) {}
}

/// Ignores everything.
pub struct Silent;

impl Observer for Silent {
    fn update(&mut self, _s: &Snapshot) {}
    fn phase_done(&mut self, _s: &Snapshot, _steps: u64) {}
}

pub fn phase_name(p: Phase) -> &'static str {
    match p {
        Phase::Deposit => "deposit",
        Phase::Compress => "compress",
        Phase::Relax => "relax",
        Phase::Shear => "shear",
        Phase::Done => "done",
        Phase::Unspecified => "?",
    }
}

/// An indicatif bar on stderr. Its position is the strain in ‰ of ε_max, so the ETA (shown
/// during shear only) is the shear's; before shear it shows the phase, the time and the
/// pressures.
pub struct ProgressBar {
    bar: indicatif::ProgressBar,
    /// Phase whose bar style is set.
    styled: Option<Phase>,
    /// When the current phase started (wall clock), for the phase's time in its end line.
    phase_start: Instant,
}

const PRE_SHEAR_TEMPLATE: &str = "{spinner} [{elapsed_precise}] {msg}";
const SHEAR_TEMPLATE: &str = "{spinner} [{elapsed_precise}] {bar:30} {msg} (ETA {eta})";

impl ProgressBar {
    /// A bar drawn on stderr if `draw` (stderr is a terminal), else hidden; phase ends are
    /// logged as lines either way.
    pub fn new(draw: bool) -> ProgressBar {
        let bar = if draw {
            let b = indicatif::ProgressBar::new(1000);
            b.enable_steady_tick(Duration::from_millis(200));
            b
        } else {
            indicatif::ProgressBar::hidden()
        };
        ProgressBar { bar, styled: None, phase_start: Instant::now() }
    }
}

impl Observer for ProgressBar {
    fn update(&mut self, s: &Snapshot) {
        if self.bar.is_hidden() {
            return;
        }
        if self.styled != Some(s.phase) {
            let t = if s.phase == Phase::Shear { SHEAR_TEMPLATE } else { PRE_SHEAR_TEMPLATE };
            self.bar.set_style(indicatif::ProgressStyle::with_template(t).expect("valid template"));
            if s.phase == Phase::Shear {
                self.bar.reset_eta();
            }
            self.styled = Some(s.phase);
        }
        let pos = if s.strain_max > 0.0 { (1000.0 * s.strain / s.strain_max).clamp(0.0, 1000.0) } else { 0.0 };
        self.bar.set_position(pos as u64);
        let [l, r, b, t] = s.pressures;
        self.bar.set_message(format!(
            "{:<8} t={:.4}s ε={:.4} P[l r b t]=[{:.3e} {:.3e} {:.3e} {:.3e}] N/m Ek={:.2e}J frames={}",
            phase_name(s.phase), s.time, s.strain, l, r, b, t, s.kinetic_energy, s.frames
        ));
    }

    fn phase_done(&mut self, s: &Snapshot, steps: u64) {
        let [l, r, b, t] = s.pressures;
        let wall = self.phase_start.elapsed().as_secs_f64();
        self.phase_start = Instant::now();
        self.bar.suspend(|| {
            eprintln!(
                "sim: {} done after {steps} steps in {wall:.1} s wall at t = {:.5} s (ε = {:.4}, P[l r b t] = [{:.4e} {:.4e} {:.4e} {:.4e}] N/m, Ek = {:.3e} J)",
                phase_name(s.phase), s.time, s.strain, l, r, b, t, s.kinetic_energy
            )
        });
    }

    fn finish(&mut self) {
        self.bar.finish_and_clear();
    }
}
