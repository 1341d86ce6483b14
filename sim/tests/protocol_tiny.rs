//! The whole protocol on the `tiny` preset, recorded to MCAP and read back with the reader:
//! every phase completes, ε reaches ε_max, the side walls hold P0 within 2 % on average during
//! shear, nothing is NaN; and the early-stop paths (step cap, Ctrl-C, instability) leave a
//! finished, readable file.

use std::sync::atomic::AtomicBool;

use quadron::load::RecordReader;
use quadron::model::Phase;
use quadron_sim::config::{validate, Preset, SimConfig};
use quadron_sim::protocol::{run_protocol, McapSink, ProtocolError, Silent, Summary};
use quadron_sim::world::SimError;

fn record(cfg: &SimConfig, path: &std::path::Path, stop: bool) -> Result<Summary, ProtocolError> {
    validate(cfg).unwrap();
    let mut sink = McapSink::create(path, false).unwrap();
    let stop = AtomicBool::new(stop);
    let r = run_protocol(cfg, 1, &mut sink, &mut Silent, &stop);
    sink.finish().unwrap();
    r
}

fn finite(v: &[f32]) -> bool {
    v.iter().all(|x| x.is_finite())
}

#[test]
fn tiny_run_completes_and_reads_back() {
    let cfg = Preset::Tiny.config();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tiny.mcap");
    let t0 = std::time::Instant::now();
    let s = record(&cfg, &path, false).expect("tiny run");
    eprintln!("tiny run: {:.1} s wall, {s:?}", t0.elapsed().as_secs_f64());

    let phases: Vec<Phase> = s.phase_steps.iter().map(|(p, _)| *p).collect();
    assert_eq!(phases, [Phase::Deposit, Phase::Compress, Phase::Relax, Phase::Shear]);
    assert!(s.phase_steps.iter().all(|(_, n)| *n > 0));
    assert!(s.strain >= cfg.shear.strain_max - 1e-9, "ε = {}", s.strain);
    let p0 = cfg.isotropic.pressure;
    assert!((s.mean_side_pressure - p0).abs() < 0.02 * p0, "mean side pressure {}", s.mean_side_pressure);
    assert!(s.inertial_number < 2e-3, "I = {}", s.inertial_number);

    let reader = RecordReader::open(&path).expect("reader opens the file");
    let run = reader.run();
    assert_eq!(run.schema_version, quadron::SCHEMA_VERSION);
    assert_eq!(run.writer, "sim");
    assert!(!run.code_version.is_empty());
    assert_eq!(run.seed, cfg.seed);
    assert_eq!(run.particle_count, cfg.grains.count);
    assert_eq!(SimConfig::from_toml(&run.config_toml).unwrap(), cfg, "recorded config is the effective one");
    assert_eq!(run.phases.len(), 5);

    let frames: Vec<_> = reader.frames().unwrap().map(|f| f.unwrap()).collect();
    assert_eq!(frames.len() as u64, s.frames);
    let n_shear = (cfg.shear.strain_max / cfg.recording.frame_strain_step).round() as usize;
    assert_eq!(frames.len(), 4 + n_shear, "4 pre-shear frames + one per Δε");
    let mut last_t = -1.0;
    for (k, f) in frames.iter().enumerate() {
        assert_eq!(f.index(), k as u64);
        assert_eq!(f.walls.frame, k as i64);
        assert_eq!(f.grain_count(), cfg.grains.count as usize);
        assert!(f.time() >= last_t);
        last_t = f.time();
        let p = &f.particles;
        for col in [&p.x, &p.y, &p.angle, &p.vx, &p.vy, &p.omega] {
            assert!(finite(col), "NaN in frame {k}");
        }
        let c = &f.contacts;
        for col in [&c.x, &c.y, &c.nx, &c.ny, &c.normal_force, &c.tangential_force, &c.overlap_area] {
            assert!(finite(col), "NaN in contacts of frame {k}");
        }
    }
    let shear: Vec<_> = frames.iter().filter(|f| f.particles.phase == Phase::Shear as i32).collect();
    assert_eq!(shear.len(), n_shear);
    for (k, f) in shear.iter().enumerate() {
        let target = (k + 1) as f64 * cfg.recording.frame_strain_step;
        assert!((f.walls.strain - target).abs() < 2e-4, "frame at ε = {} for {target}", f.walls.strain);
    }
    assert!(shear.last().unwrap().walls.strain >= cfg.shear.strain_max - 1e-9);
    assert!(shear.iter().all(|f| f.contact_count() > 0));

    // Stats-rate walls during shear: the side walls hold P0 on average.
    let walls: Vec<_> = reader.walls().map(|w| w.unwrap()).collect();
    let side: Vec<f64> = walls
        .iter()
        .filter(|w| w.phase == Phase::Shear as i32)
        .map(|w| 0.5 * (w.pressure_left + w.pressure_right))
        .collect();
    assert!(side.len() > 10);
    let mean = side.iter().sum::<f64>() / side.len() as f64;
    assert!((mean - p0).abs() < 0.02 * p0, "recorded mean side pressure {mean}");
    assert!(walls.iter().all(|w| w.pressure_left.is_finite() && w.top.is_finite()));
    let stats: Vec<_> = reader.stats().map(|s| s.unwrap()).collect();
    assert!(stats.len() > 10 && stats.iter().all(|s| s.kinetic_energy.is_finite()));
    assert_eq!(stats.last().unwrap().phase, Phase::Done as i32);
}

#[test]
fn step_cap_is_an_error_and_the_file_is_kept() {
    let mut cfg = Preset::Tiny.config();
    cfg.deposit.max_steps = 50;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cap.mcap");
    match record(&cfg, &path, false) {
        Err(ProtocolError::StepCap { field, cap, .. }) => assert_eq!((field, cap), ("deposit.max_steps", 50)),
        other => panic!("expected a step-cap error, got {other:?}"),
    }
    let reader = RecordReader::open(&path).unwrap();
    assert_eq!(reader.frames().unwrap().count(), 1, "the t = 0 frame");
}

#[test]
fn interrupt_finishes_the_file() {
    let cfg = Preset::Tiny.config();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("int.mcap");
    let err = record(&cfg, &path, true).unwrap_err();
    assert!(matches!(err, ProtocolError::Interrupted { step: 0, .. }), "{err}");
    let reader = RecordReader::open(&path).unwrap();
    assert_eq!(reader.run().seed, cfg.seed);
    assert_eq!(reader.frames().unwrap().count(), 1);
}

#[test]
fn instability_is_diagnosed_and_the_file_keeps_what_was_recorded() {
    // soft grains (Y = 1e6 N/m) under g = 1000 m/s²: the pile's weight, ρ·g·h ≈ 1e5 N/m at
    // the floor, presses the overlaps past the 5 % limit while it deposits. (g = 1000 alone
    // blew up the `tiny` preset of before session 10, Y = 5e7 at Δt = 6e-6 s, but not today's.)
    let mut cfg = Preset::Tiny.config();
    cfg.deposit.gravity = 1000.0;
    cfg.material.youngs_modulus = 1e6;
    cfg.material.tangential_stiffness = 1e6 / 6.0;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("unstable.mcap");
    let err = record(&cfg, &path, false).unwrap_err();
    match &err {
        ProtocolError::Engine { phase, source: SimError::Unstable { grains, .. }, .. } => {
            assert_eq!(*phase, "deposit");
            assert!(!grains.is_empty(), "names the grains");
        }
        other => panic!("expected an instability, got {other}"),
    }
    let text = err.to_string();
    assert!(text.contains("unstable") && text.contains("grains"), "{text}");
    let reader = RecordReader::open(&path).unwrap();
    assert!(reader.frames().unwrap().count() >= 1);
    assert!(reader.stats().count() >= 1);
}
