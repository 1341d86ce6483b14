//! `cells analyze run.mcap [more.mcap …] --out DIR [--every K] [--window A:B] [--json]`.
//!
//! Runs are analysed in parallel (rayon); within a run, the reader decodes frames on the run's
//! thread and hands batches of a few frames per worker to the pool, so memory stays bounded by a
//! few frames per worker whatever the file size. Tables are flushed every ~256k rows.
//! A truncated or corrupt file yields the frames that were readable plus a damage report (stderr
//! and `summary.json`); a file that cannot be analysed at all (not MCAP, unknown schema version,
//! no `/contacts`) is reported and the exit code is 1, while the other runs are still written.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use quadron::load::RecordReader;
use quadron::record::{RecordWriter, WriteOptions};
use rayon::prelude::*;

use crate::cli::AnalyzeArgs;
use crate::frame_analysis::{analyze_frame, FrameResult, Options, StageTimes};
use crate::tables::{RunBuffers, RunMeta, RunSummary, Sinks, SummaryAcc};

/// Rows buffered per run before a flush.
const FLUSH_ROWS: usize = 256 * 1024;

/// Per-run settings.
#[derive(Clone, Debug)]
pub struct RunConfig {
    pub options: Options,
    pub every: u64,
    pub window: [f64; 2],
    pub with_grains: bool,
    /// Frames per worker per batch.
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

/// Analyse one recording into the shared sinks. `on_frame` is called per analysed frame.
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
    let mut buffers = RunBuffers::new(meta.clone(), cfg.with_grains);
    let mut acc = SummaryAcc::new(meta.clone(), cfg.window, cfg.options);
    let mut scene = match &cfg.scene {
        Some((base, n_runs)) => {
            let sp = crate::scene::scene_path(base, &meta.run, *n_runs);
            let mut w = RecordWriter::create(&sp, WriteOptions { overwrite: true, ..Default::default() })
                .with_context(|| format!("cannot create the scene file {}", sp.display()))?;
            w.write_run(run)?;
            Some(w)
        }
        None => None,
    };
    let mut frames = reader.frames().with_context(|| format!("{}: cannot read frames", path.display()))?;
    let workers = rayon::current_num_threads().max(1);
    let batch = (workers * cfg.batch_per_worker).max(1);
    let mut times = StageTimes::default();
    let mut warnings = Vec::new();
    let (mut seen, mut analysed, mut contacts) = (0u64, 0u64, 0u64);
    let mut stop: Option<anyhow::Error> = None;
    let mut pending = Vec::with_capacity(batch);
    loop {
        // decode a batch (serially: the reader is a stream)
        let t0 = Instant::now();
        pending.clear();
        while pending.len() < batch {
            match frames.next() {
                None => break,
                Some(Ok(f)) => {
                    if seen % cfg.every == 0 {
                        pending.push(f);
                    }
                    seen += 1;
                }
                Some(Err(e)) => {
                    stop = Some(anyhow::Error::new(e));
                    break;
                }
            }
        }
        times.decode += t0.elapsed().as_nanos() as u64;
        if pending.is_empty() {
            break;
        }
        let results: Vec<(crate::Result<FrameResult>, StageTimes)> = pending
            .par_iter()
            .map(|f| {
                let mut t = StageTimes::default();
                let r = analyze_frame(f, &cfg.options, &mut t);
                on_frame();
                (r, t)
            })
            .collect();
        let t1 = Instant::now();
        for ((r, t), f) in results.into_iter().zip(pending.iter()) {
            times.add(&t);
            match r {
                Ok(r) => {
                    analysed += 1;
                    contacts += f.contact_count() as u64;
                    warnings.extend(r.warnings.iter().map(|w| format!("{}: {w}", path.display())));
                    acc.push(&r);
                    buffers.push(&r);
                    if let Some(w) = scene.as_mut() {
                        w.write_scene(r.row.time, &crate::scene::cell_scene(&r))?;
                    }
                }
                Err(e) => warnings.push(format!("{}: frame {} skipped: {e}", path.display(), f.index())),
            }
        }
        if buffers.rows() >= FLUSH_ROWS {
            sinks.flush(&mut buffers)?;
        }
        times.tables += t1.elapsed().as_nanos() as u64;
        if stop.is_some() {
            break;
        }
    }
    if let Some(w) = scene {
        w.finish().context("cannot finish the scene file")?;
    }
    let t1 = Instant::now();
    sinks.flush(&mut buffers)?;
    times.tables += t1.elapsed().as_nanos() as u64;
    let mut damage: Vec<String> = frames.damage().iter().map(|d| d.to_string()).collect();
    if frames.incomplete_frames() > 0 {
        damage.push(format!("{} incomplete frame(s) skipped", frames.incomplete_frames()));
    }
    if let Some(e) = stop {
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
        batch_per_worker: 2,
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
