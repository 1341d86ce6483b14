//! Shared helpers of the end-to-end tests: a small synthetic recording with every channel.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use quadron::model::synthetic::synthetic_frame;
use quadron::model::Frame;
use quadron::record::{Compression, RecordWriter, WriteOptions};
use quadron::scene::{frame_scene, SceneStyle};
use quadron::{Phase, Run, Stats, Walls, SCHEMA_VERSION};

/// What [`write_sample`] wrote, to compare against.
pub struct Sample {
    pub run: Run,
    pub frames: Vec<Frame>,
    pub walls: Vec<Walls>,
    pub stats: Vec<Stats>,
    pub scenes: usize,
}

pub fn sample_run() -> Run {
    Run {
        schema_version: SCHEMA_VERSION,
        code_version: quadron::record::code_version(),
        writer: "quadron tests".into(),
        config_toml: "[material]\nyoungs_modulus = 1e9\n".into(),
        seed: 42,
        sides: 6,
        particle_count: 300,
        radius_small: 0.0025,
        radius_large: 0.005,
        fraction_small: 0.8,
        density: 2830.0,
        youngs_modulus: 1e9,
        friction: 0.5,
        pressure: 2e4,
        top_velocity: 0.01,
        dt: 2e-6,
        ..Default::default()
    }
}

/// Write `n_frames` synthetic frames of `grains` grains, with stats-rate walls/stats between
/// frames and a scene every other frame.
pub fn write_sample(path: &Path, compression: Compression, n_frames: u64, grains: usize) -> Sample {
    let run = sample_run();
    let mut w = RecordWriter::create(path, WriteOptions { compression, overwrite: true, ..Default::default() })
        .expect("create");
    w.write_run(&run).unwrap();
    let mut s = Sample { run, frames: vec![], walls: vec![], stats: vec![], scenes: 0 };
    for f in 0..n_frames {
        let frame = synthetic_frame(grains, grains * 12 / 5, f, 11);
        for k in 0..3 {
            let t = frame.time() - 0.003 + 0.001 * k as f64;
            let mut walls = frame.walls.clone();
            walls.frame = -1;
            walls.time = t.max(0.0);
            let stats = Stats {
                schema_version: SCHEMA_VERSION,
                time: t.max(0.0),
                phase: Phase::Shear as i32,
                step: 1000 * f + k,
                kinetic_energy: 1e-6 * (k + 1) as f64,
                contact_count: frame.contact_count() as u32,
                ..Default::default()
            };
            w.write_walls(&walls).unwrap();
            w.write_stats(&stats).unwrap();
            s.walls.push(walls);
            s.stats.push(stats);
        }
        w.write_frame(&frame).unwrap();
        s.walls.push(frame.walls.clone());
        if f % 2 == 0 {
            w.write_scene(frame.time(), &frame_scene(&frame, &SceneStyle::default())).unwrap();
            s.scenes += 1;
        }
        s.frames.push(frame);
    }
    w.finish().unwrap();
    s
}

pub fn tmp(name: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join(name);
    (dir, p)
}
