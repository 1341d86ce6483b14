//! `cells analyze run.mcap [more.mcap …] --out DIR [--every K] [--window A:B] [--json]`.
//!
//! Runs are analysed in parallel (rayon); within a run, a decoder thread streams frames to the
//! pool's workers, each analysing and encoding one frame at a time, and a table thread writes
//! them in order, so memory stays bounded by a few frames per worker whatever the file size
//! (decoding, analysis and table writing overlap: see [`analyze_file`]). Tables are flushed every ~256k rows.
//! A truncated or corrupt file yields the frames that were readable plus a damage report (stderr
//! and `summary.json`); a file that cannot be analysed at all (not MCAP, unknown schema version,
//! no `/contacts`) is reported and the exit code is 1, while the other runs are still written.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use quadron::load::RecordReader;
use quadron::model::Frame;
use quadron::record::{RecordWriter, WriteOptions};
use rayon::prelude::*;

use crate::cli::AnalyzeArgs;
use crate::cpu_clock::CpuClock;
use crate::frame_analysis::{analyze_frame, FrameResult, Options, StageTimes};
use crate::summary::{RunSummary, SummaryAcc};
use crate::tables::{FramePages, RunBuffers, RunMeta, Sinks};

/// Rows buffered per run before a flush.
const FLUSH_ROWS: usize = 256 * 1024;

/// Per-run settings.
#[derive(Clone, Debug)]
pub struct RunConfig {
    pub options: Options,
    pub every: u64,
    pub window: [f64; 2],
    pub with_grains: bool,
    /// Frames alive per worker (decoded, in analysis, or waiting to be written; the name is
    /// from when frames went to the pool in batches).
    pub batch_per_worker: usize,
    /// `--scene` base path and the number of runs sharing it.
    pub scene: Option<(PathBuf, usize)>,
}

/// What one run produced.
#[derive(Debug)]
pub struct RunOutcome {
    pub summary: RunSummary,
    pub times: StageTimes,
    pub contacts: u64,
    pub frames: u64,
    pub warnings: Vec<String>,
}

/// Run id of a file: its stem.
pub fn run_id(path: &Path) -> String {
    path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| path.display().to_string())
}

/// What the decoder thread hands back at the end.
struct Decoded {
    damage: Vec<String>,
    stop: Option<anyhow::Error>,
    decode_ns: u64,
}

/// What the table thread hands back at the end.
struct Written {
    acc: SummaryAcc,
    warnings: Vec<String>,
    analysed: u64,
    contacts: u64,
    times: StageTimes,
}

/// One analysed frame on its way to the table thread: decode order, the result and its encoded
/// table pages, stage times, frame index, contacts.
type Analysed = (u64, crate::Result<(FrameResult, FramePages)>, StageTimes, u64, usize);

/// Analyse one recording into the shared sinks. `on_frame` is called per analysed frame.
///
/// Three stages run concurrently, without a barrier between frames: a decoder thread streams
/// frames from the reader into a bounded channel; `workers` loops on the rayon pool each take the
/// next decoded frame, analyse it and encode its table pages (see [`FramePages`]); a table thread
/// puts the results back in decode order, appends them to the run's buffers, flushes them to
/// Parquet and writes the scene. Memory: the decoder takes a token per frame and the table thread
/// returns it once the frame is written, so at most `batch_per_worker × workers` frames (decoded,
/// in analysis or waiting to be written in order) are alive at any time, whatever the file size.
pub fn analyze_file(path: &Path, cfg: &RunConfig, sinks: &Sinks, on_frame: &(dyn Fn() + Sync)) -> anyhow::Result<RunOutcome> {
    let reader = RecordReader::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    let run = reader.run();
    let meta = RunMeta {
        run: run_id(path),
        path: path.to_path_buf(),
        sides: run.sides,
        friction: run.friction,
        seed: run.seed,
        pressure: run.pressure,
    };
    let scene = match &cfg.scene {
        Some((base, n_runs)) => {
            let sp = crate::scene::scene_path(base, &meta.run, *n_runs);
            let mut w = RecordWriter::create(&sp, WriteOptions { overwrite: true, ..Default::default() })
                .with_context(|| format!("cannot create the scene file {}", sp.display()))?;
            let mut r = run.clone();
            r.writer = format!("cells analyze --scene (run written by {})", run.writer);
            w.write_run(&r)?;
            Some(w)
        }
        None => None,
    };
    let mut frames = reader.frames().with_context(|| format!("{}: cannot read frames", path.display()))?;
    let workers = rayon::current_num_threads().max(1);
    let in_flight = (workers * cfg.batch_per_worker).max(2);
    let every = cfg.every;
    let (decoded, written) = std::thread::scope(|s| -> anyhow::Result<(Decoded, Written)> {
        let (ftx, frx) = std::sync::mpsc::sync_channel::<(u64, Frame)>(in_flight);
        // Tokens bound the frames alive between the decoder and the written tables.
        let (tok_tx, tok_rx) = std::sync::mpsc::sync_channel::<()>(in_flight);
        for _ in 0..in_flight {
            tok_tx.send(()).expect("token channel open");
        }
        let decoder = s.spawn(move || {
            let mut seen = 0u64;
            let mut sent = 0u64;
            let mut stop = None;
            let mut t = CpuClock::start();
            let mut decode_ns = 0u64;
            loop {
                let next = frames.next();
                decode_ns += t.lap();
                match next {
                    None => break,
                    Some(Ok(f)) => {
                        let keep = seen % every == 0;
                        seen += 1;
                        if keep {
                            // waiting for a token or a free slot is not decoding
                            if tok_rx.recv().is_err() || ftx.send((sent, f)).is_err() {
                                break;
                            }
                            sent += 1;
                        }
                    }
                    Some(Err(e)) => {
                        stop = Some(anyhow::Error::new(e));
                        break;
                    }
                }
                t.lap();
            }
            drop(ftx);
            let mut damage: Vec<String> = frames.damage().iter().map(|d| d.to_string()).collect();
            if frames.incomplete_frames() > 0 {
                damage.push(format!("{} incomplete frame(s) skipped", frames.incomplete_frames()));
            }
            Decoded { damage, stop, decode_ns }
        });
        let (rtx, rrx) = std::sync::mpsc::sync_channel::<Analysed>(in_flight);
        let meta_w = meta.clone();
        let writer = s.spawn(move || -> anyhow::Result<Written> {
            let mut buffers = RunBuffers::new(meta_w.clone(), cfg.with_grains);
            let mut w = Written { acc: SummaryAcc::new(meta_w, cfg.window, cfg.options), warnings: Vec::new(), analysed: 0, contacts: 0, times: StageTimes::default() };
            let mut scene = scene;
            // results arrive in completion order; tables and scene are written in decode order
            let mut waiting = std::collections::BTreeMap::new();
            let mut next = 0u64;
            let mut clock = CpuClock::start();
            for item in rrx {
                waiting.insert(item.0, item);
                while let Some((_, r, t, index, nc)) = waiting.remove(&next) {
                    next += 1;
                    clock.lap();
                    w.times.add(&t);
                    match r {
                        Ok((r, pages)) => {
                            w.analysed += 1;
                            w.contacts += nc as u64;
                            w.warnings.extend(r.warnings.iter().map(|m| format!("{}: {m}", path.display())));
                            w.acc.push(&r);
                            buffers.push(&r, pages);
                            if let Some(sc) = scene.as_mut() {
                                sc.write_scene(r.row.time, &crate::scene::cell_scene(&r))?;
                            }
                        }
                        Err(e) => w.warnings.push(format!("{}: frame {index} skipped: {e}", path.display())),
                    }
                    if buffers.rows() >= FLUSH_ROWS {
                        sinks.flush(&mut buffers)?;
                    }
                    w.times.tables += clock.lap();
                    let _ = tok_tx.send(()); // the decoder may have finished
                }
            }
            clock.lap();
            sinks.flush(&mut buffers)?;
            if let Some(sc) = scene {
                sc.finish().context("cannot finish the scene file")?;
            }
            w.times.tables += clock.lap();
            Ok(w)
        });
        let frx = std::sync::Mutex::new(frx);
        rayon::scope(|sc| {
            for _ in 0..workers {
                let rtx = rtx.clone();
                let (frx, meta) = (&frx, &meta);
                sc.spawn(move |_| loop {
                    let next = frx.lock().expect("frame channel poisoned").recv();
                    let Ok((seq, f)) = next else { break };
                    let mut t = StageTimes::default();
                    let r = analyze_frame(&f, &cfg.options, &mut t).and_then(|r| {
                        let mut t0 = CpuClock::start();
                        let pages = FramePages::encode(meta, &r, cfg.with_grains)?;
                        t.tables += t0.lap();
                        Ok((r, pages))
                    });
                    on_frame();
                    if rtx.send((seq, r, t, f.index(), f.contact_count())).is_err() {
                        break; // the table thread failed: its error is reported below
                    }
                });
            }
        });
        drop(rtx);
        drop(frx);
        let decoded = decoder.join().expect("decoder thread panicked");
        let written = writer.join().expect("table thread panicked")?;
        Ok((decoded, written))
    })?;
    let Written { acc, mut warnings, analysed, contacts, mut times } = written;
    times.decode += decoded.decode_ns;
    let mut damage = decoded.damage;
    if let Some(e) = decoded.stop {
        if analysed == 0 && damage.is_empty() {
            return Err(e.context(format!("{}: no frame could be analysed", path.display())));
        }
        damage.push(format!("reading stopped: {e:#}"));
    }
    if analysed == 0 && damage.is_empty() {
        anyhow::bail!("{}: the file holds no analysis frames", path.display());
    }
    let damage = if damage.is_empty() { None } else { Some(damage.join("; ")) };
    if let Some(d) = &damage {
        warnings.push(format!("{}: damaged file, results cover what was readable: {d}", path.display()));
    }
    let summary = acc.finish(damage);
    if summary.frames_in_window == 0 {
        warnings.push(format!(
            "{}: no analysed frame has a strain in the window {}:{} (summary.json per-k values are empty)",
            path.display(), cfg.window[0], cfg.window[1]
        ));
    }
    Ok(RunOutcome { summary, times, contacts, frames: analysed, warnings })
}

/// `summary.json`.
#[derive(Debug, serde::Serialize)]
pub struct Summary {
    pub runs: Vec<RunSummary>,
    pub failed: Vec<FailedRun>,
}

/// A run that produced nothing.
#[derive(Debug, serde::Serialize)]
pub struct FailedRun {
    pub path: PathBuf,
    pub error: String,
}

/// Analyse all files into `out`; returns the summary and the outcomes.
pub fn analyze_files(files: &[PathBuf], out: &Path, cfg: &RunConfig, progress: bool) -> anyhow::Result<(Summary, Vec<Option<RunOutcome>>)> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let sinks = Sinks::new(out);
    let bar = if progress {
        let b = ProgressBar::new_spinner();
        b.set_style(ProgressStyle::with_template("{spinner} {pos} frames analysed ({per_sec}) {elapsed}").unwrap());
        Some(b)
    } else {
        None
    };
    let tick = || {
        if let Some(b) = &bar {
            b.inc(1)
        }
    };
    let outcomes: Vec<anyhow::Result<RunOutcome>> = files.par_iter().map(|p| analyze_file(p, cfg, &sinks, &tick)).collect();
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    sinks.finish()?;
    let mut summary = Summary { runs: Vec::new(), failed: Vec::new() };
    let mut kept = Vec::new();
    for (p, o) in files.iter().zip(outcomes) {
        match o {
            Ok(o) => {
                for w in &o.warnings {
                    eprintln!("cells: warning: {w}");
                }
                summary.runs.push(o.summary.clone());
                kept.push(Some(o));
            }
            Err(e) => {
                eprintln!("cells: error: {e:#}");
                summary.failed.push(FailedRun { path: p.clone(), error: format!("{e:#}") });
                kept.push(None);
            }
        }
    }
    let path = out.join("summary.json");
    let text = serde_json::to_string_pretty(&summary)?;
    std::fs::write(&path, &text).with_context(|| format!("cannot write {}", path.display()))?;
    Ok((summary, kept))
}

/// Entry point of `cells analyze`.
pub fn run(args: &AnalyzeArgs) -> anyhow::Result<()> {
    let threads = args.analysis.threads.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().context("cannot start the thread pool")?;
    let cfg = RunConfig {
        options: args.analysis.options(),
        every: args.every,
        window: [args.window.0, args.window.1],
        with_grains: !args.no_grains,
        batch_per_worker: 4,
        scene: args.scene.clone().map(|p| (p, args.files.len())),
    };
    let progress = std::io::stderr().is_terminal();
    let (summary, outcomes) = pool.install(|| analyze_files(&args.files, &args.out, &cfg, progress))?;
    let (frames, contacts): (u64, u64) = outcomes.iter().flatten().fold((0, 0), |a, o| (a.0 + o.frames, a.1 + o.contacts));
    eprintln!(
        "cells: {} run(s), {} frame(s), {} contact(s) analysed into {}",
        summary.runs.len(), frames, contacts, args.out.display()
    );
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    }
    if !summary.failed.is_empty() {
        anyhow::bail!("{} of {} run(s) could not be analysed", summary.failed.len(), args.files.len());
    }
    Ok(())
}
