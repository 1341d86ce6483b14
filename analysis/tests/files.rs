//! `cells analyze` on MCAP files written with the root crate's writer: outputs, and bad input.

mod common;

use std::path::{Path, PathBuf};

use polars::prelude::*;
use quadron::model::Frame;
use quadron::record::{RecordWriter, WriteOptions};
use quadron_analysis::bench::jittered_lattice;
use quadron_analysis::commands::analyze::{analyze_files, RunConfig};
use quadron_analysis::frame_analysis::Options;

fn cfg() -> RunConfig {
    RunConfig { options: Options::default(), every: 1, window: [0.08, 0.16], with_grains: true, batch_per_worker: 2, scene: None, time_stages: false }
}

fn run_msg() -> quadron::Run {
    quadron::Run { schema_version: quadron::SCHEMA_VERSION, writer: "test".into(), sides: 64, friction: 0.5, seed: 42, ..Default::default() }
}

fn frames(n: usize) -> Vec<Frame> {
    (0..n)
        .map(|k| {
            let mut f = jittered_lattice(300, 1e-3, 0.015, 0.03, k as u64 + 1);
            let t = 0.01 * k as f64;
            f.particles.frame = k as u64;
            f.contacts.frame = k as u64;
            f.walls.frame = k as i64;
            f.particles.time = t;
            f.contacts.time = t;
            f.walls.time = t;
            f.walls.strain = 0.02 * k as f64;
            f
        })
        .collect()
}

fn write(path: &Path, run: &quadron::Run, frames: &[Frame]) {
    let mut w = RecordWriter::create(path, WriteOptions { overwrite: true, ..Default::default() }).unwrap();
    w.write_run(run).unwrap();
    for f in frames {
        w.write_frame(f).unwrap();
    }
    w.finish().unwrap();
}

fn read(path: PathBuf) -> DataFrame {
    let file = std::fs::File::open(&path).unwrap();
    ParquetReader::new(file).finish().unwrap()
}

#[test]
fn analyze_writes_all_tables_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.mcap"), dir.path().join("b.mcap"));
    let fr = frames(10);
    write(&a, &run_msg(), &fr);
    write(&b, &run_msg(), &fr[..4]);
    let out = dir.path().join("out");
    let (summary, outcomes) = analyze_files(&[a.clone(), b.clone()], &out, &cfg(), false).unwrap();
    assert_eq!(summary.runs.len(), 2);
    assert!(summary.failed.is_empty());
    let frames_df = read(out.join("frames.parquet"));
    assert_eq!(frames_df.height(), 14);
    assert!(frames_df.column("euler_ok").unwrap().bool().unwrap().all());
    let cells = read(out.join("cells.parquet"));
    let total_cells: u64 = frames_df.column("cells").unwrap().u32().unwrap().iter().map(|x| x.unwrap() as u64).sum();
    assert_eq!(cells.height() as u64, total_cells);
    for col in ["run", "sides", "friction", "seed", "frame", "time", "strain", "k", "area", "sxx", "sxy", "syy", "s1", "s2", "p", "h", "alpha", "theta_c", "theta_s", "dtheta", "tau", "flags"] {
        assert!(cells.column(col).is_ok(), "cells.parquet lacks {col}");
    }
    // undefined values are nulls, not NaN: every k = 3 cell has no ellipse, and polars'
    // aggregates skip the nulls
    let col = |name: &str| cells.column(name).unwrap().as_materialized_series().clone();
    let (k, alpha, dtheta) = (col("k"), col("alpha"), col("dtheta"));
    let (k, alpha, dtheta) = (k.u32().unwrap(), alpha.f32().unwrap(), dtheta.f32().unwrap());
    assert!(k.iter().any(|k| k == Some(3)) && k.iter().any(|k| k > Some(3)), "both kinds of cell in the fixture");
    for ((k, a), d) in k.iter().zip(alpha.iter()).zip(dtheta.iter()) {
        assert!(a.is_none_or(|a| a >= 1.0) && d.is_none_or(|d| !d.is_nan()), "α = {a:?}, Δθ = {d:?}");
        if k == Some(3) {
            assert!(a.is_none() && d.is_none(), "a k = 3 cell has α = {a:?}, Δθ = {d:?}");
        }
    }
    assert!(alpha.null_count() > 0 && alpha.mean().is_some_and(|m| m >= 1.0), "mean α over the fitted cells");
    let grains = read(out.join("grains.parquet"));
    assert_eq!(grains.height(), fr.iter().map(|f| f.grain_count()).sum::<usize>() + fr[..4].iter().map(|f| f.grain_count()).sum::<usize>());
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let run_a = s["runs"].as_array().unwrap().iter().find(|r| r["meta"]["run"] == "a").unwrap();
    // strains 0, 0.02, …, 0.18: 0.08 … 0.16 → 5 frames
    assert_eq!(run_a["frames_in_window"], 5);
    assert_eq!(run_a["frames"], 10);
    assert!(outcomes.iter().all(|o| o.is_some()));
    // --every 3 analyses frames 0, 3, 6, 9
    let out2 = dir.path().join("out2");
    let (s2, _) = analyze_files(&[a], &out2, &RunConfig { every: 3, ..cfg() }, false).unwrap();
    assert_eq!(s2.runs[0].frames, 4);
}

#[test]
fn file_without_contacts_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("nocontacts.mcap");
    let mut w = RecordWriter::create(&p, WriteOptions::default()).unwrap();
    w.write_run(&run_msg()).unwrap();
    w.write_walls(&quadron::Walls { schema_version: quadron::SCHEMA_VERSION, frame: -1, ..Default::default() }).unwrap();
    w.finish().unwrap();
    let (s, _) = analyze_files(&[p], &dir.path().join("o"), &cfg(), false).unwrap();
    assert_eq!(s.failed.len(), 1);
    let e = &s.failed[0].error;
    assert!(e.contains("/contacts"), "{e}");
}

#[test]
fn unknown_schema_version_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("v99.mcap");
    let mut run = run_msg();
    run.schema_version = 99;
    write(&p, &run, &frames(2));
    let (s, _) = analyze_files(&[p], &dir.path().join("o"), &cfg(), false).unwrap();
    assert_eq!(s.failed.len(), 1);
    let e = &s.failed[0].error;
    assert!(e.contains("schema version 99"), "{e}");
}

#[test]
fn not_mcap_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("junk.mcap");
    std::fs::write(&p, b"this is not an mcap file at all").unwrap();
    let (s, _) = analyze_files(&[p], &dir.path().join("o"), &cfg(), false).unwrap();
    assert!(s.failed[0].error.contains("not an MCAP file"), "{}", s.failed[0].error);
}

#[test]
fn truncated_file_gives_results_for_what_was_readable() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("cut.mcap");
    write(&p, &run_msg(), &frames(10));
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&p, &bytes[..bytes.len() * 6 / 10]).unwrap();
    let out = dir.path().join("o");
    let (s, _) = analyze_files(&[p], &out, &cfg(), false).unwrap();
    assert!(s.failed.is_empty(), "{:?}", s.failed);
    let r = &s.runs[0];
    assert!(r.frames >= 3 && r.frames < 10, "{}", r.frames);
    let d = r.damage.as_deref().unwrap();
    assert!(d.contains("truncated"), "{d}");
    assert_eq!(read(out.join("frames.parquet")).height() as u64, r.frames);
}

#[test]
fn frame_without_cells_is_counted_and_warned() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("empty.mcap");
    let mut f = common::frame(&[[0.0, 0.0], [5.0, 0.0]], 1.0, 6, vec![], Some([-10.0, 10.0, -10.0, 10.0]));
    f.walls.frame = 0;
    write(&p, &run_msg(), &[f]);
    let (s, o) = analyze_files(&[p], &dir.path().join("o"), &cfg(), false).unwrap();
    assert_eq!(s.runs[0].frames_without_cells, 1);
    let o = o[0].as_ref().unwrap();
    assert!(o.warnings.iter().any(|w| w.contains("no interior cells")), "{:?}", o.warnings);
}

/// A recording long enough that the table buffers are flushed mid-run (~700 rows a frame,
/// cells + grains: after ~375 of its 420 frames) in `dir`, and the output folder to use.
fn long_recording(dir: &Path) -> (PathBuf, PathBuf) {
    let p = dir.join("long.mcap");
    write(&p, &run_msg(), &frames(420));
    (p, dir.join("o"))
}

/// A table that cannot be written mid-run (here cells.parquet on /dev/full, which fails every
/// write with ENOSPC) stops the run with that error, whichever worker was writing, and neither
/// hangs the other workers nor takes the other tables down with it unreported.
#[cfg(target_os = "linux")]
#[test]
fn a_table_write_failure_mid_run_stops_the_run_with_its_error() {
    let dir = tempfile::tempdir().unwrap();
    let (p, out) = long_recording(dir.path());
    std::fs::create_dir_all(&out).unwrap();
    // the rows go to a partial file first (`ParquetSink`), moved into place at the end
    std::os::unix::fs::symlink("/dev/full", out.join(".cells.parquet.partial")).unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let r = pool.install(|| analyze_files(&[p], &out, &cfg(), false).map(|(s, _)| s));
        let _ = tx.send(r.map_err(|e| format!("{e:#}")));
    });
    let r = rx.recv_timeout(std::time::Duration::from_secs(120)).expect("the analysis hung after a write failure");
    let e = match r {
        Ok(s) => {
            assert!(s.runs.is_empty(), "the run must not be reported as analysed");
            s.failed[0].error.clone()
        }
        Err(e) => e,
    };
    assert!(e.contains("cells"), "{e}");
}

/// An analysis that fails leaves the tables of the previous one as they were (the rows go to
/// partial files, renamed into place only when all tables are complete), and no partial file
/// is left behind, whether the analysis failed or succeeded.
#[cfg(target_os = "linux")]
#[test]
fn a_failed_analysis_leaves_the_previous_tables_as_they_were() {
    let dir = tempfile::tempdir().unwrap();
    let (p, out) = long_recording(dir.path());
    analyze_files(&[p.clone()], &out, &cfg(), false).unwrap();
    let tables = ["cells.parquet", "frames.parquet", "grains.parquet", "summary.json"];
    let before: Vec<Vec<u8>> = tables.iter().map(|t| std::fs::read(out.join(t)).unwrap()).collect();
    let hidden = |out: &Path| -> Vec<String> {
        std::fs::read_dir(out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).filter(|n| n.starts_with('.')).collect()
    };
    assert!(hidden(&out).is_empty(), "{:?}", hidden(&out));
    // the second analysis cannot write cells.parquet's rows
    std::os::unix::fs::symlink("/dev/full", out.join(".cells.parquet.partial")).unwrap();
    let failed = match analyze_files(&[p.clone()], &out, &cfg(), false) {
        Ok((s, _)) => !s.failed.is_empty(),
        Err(e) => format!("{e:#}").contains("cells"),
    };
    assert!(failed, "the write failure must be reported");
    for (t, b) in tables.iter().zip(&before) {
        assert!(std::fs::read(out.join(t)).unwrap() == *b, "{t} changed after a failed analysis");
    }
    assert!(hidden(&out).is_empty(), "{:?}", hidden(&out));
    // a third one, with nothing in its way, replaces them (the same input: the same bytes)
    analyze_files(&[p], &out, &cfg(), false).unwrap();
    for (t, b) in tables.iter().zip(&before) {
        assert!(std::fs::read(out.join(t)).unwrap() == *b, "{t}");
    }
    assert!(hidden(&out).is_empty(), "{:?}", hidden(&out));
}
