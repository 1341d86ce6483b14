//! `cells analyze run.mcap [more.mcap …] --out DIR [--every K] [--window A:B] [--json]`.
//!
//! Runs are analysed in parallel (rayon); within a run, the pool's workers decode the file's
//! chunks and analyse and encode the frames, one at a time each, and take turns writing them
//! in order, so memory stays bounded by a few frames per worker whatever the file size
//! (decoding, analysis and table writing overlap: see [`analyze_file`]). Tables are flushed every ~256k rows,
//! and 16, 4 and 1 frames before the end of a run whose frame count the file's summary gives
//! (`tail_flush`).
//! A truncated or corrupt file yields the frames that were readable plus a damage report (stderr
//! and `summary.json`); a file that cannot be analysed at all (not MCAP, unknown schema version,
//! no `/contacts`) is reported and the exit code is 1, while the other runs are still written.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use quadron::load::{ChunkDecoder, ChunkJob, DecodedChunk, FrameAssembler, FrameChunks, RecordReader};
use quadron::model::Frame;
use quadron::record::{RecordWriter, Topic, WriteOptions};
use rayon::prelude::*;

use crate::cli::AnalyzeArgs;
use crate::cpu_clock::CpuClock;
use crate::frame_analysis::{analyze_frame, FrameResult, Options, StageTimes};
use crate::summary::{RunSummary, SummaryAcc};
use crate::tables::{FramePages, RunBuffers, RunMeta, Sinks};

/// Rows buffered per run before a flush.
const FLUSH_ROWS: usize = 256 * 1024;

/// The last row groups of a run whose frame count is known in advance shrink: a flush also
/// follows the frame after which 16, 4 or 1 frames remain ([`tail_flush`]).
const TAIL_FLUSH: [u64; 3] = [16, 4, 1];

/// Whether to flush after writing frame `seq` (decode order, from 0) of `expected` (the frames
/// the file's summary announces, if it has one): yes when one of [`TAIL_FLUSH`] frames remain.
///
/// Once the last frame is analysed, its row group is all that is left to write, and the other
/// workers are idle meanwhile. With row groups of [`FLUSH_ROWS`] rows alone that was up to
/// 44 frames of the bench file (≈ 7 ms: 3 % of its analysis); with these flushes it is one
/// frame, and each earlier flush (up to 44, then 12, then 3 frames) overlaps the analysis of
/// the frames still to come, which takes longer. The row groups are set by the file alone, so
/// the tables are the same bytes from run to run and whatever the number of threads.
fn tail_flush(seq: u64, expected: Option<u64>) -> bool {
    matches!(expected, Some(n) if seq < n && TAIL_FLUSH.contains(&(n - seq - 1)))
}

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
    /// Time the stages ([`StageTimes::timed`]; `cells bench` does, `cells analyze` does not).
    pub time_stages: bool,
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

/// What a run's tables hand back at the end.
struct Written {
    acc: SummaryAcc,
    warnings: Vec<String>,
    analysed: u64,
    contacts: u64,
    times: StageTimes,
}

/// What the tables of one run are written with: the run's buffers, what the run's summary is
/// built from, and the scene file.
struct TableState {
    buffers: RunBuffers,
    written: Written,
    scene: Option<RecordWriter>,
    /// Frames the run will hand in, from the file's summary ([`tail_flush`]).
    expected: Option<u64>,
}

/// The analysed frames of one run on their way into the tables, which are written in decode
/// order. There is no table thread: the worker that hands in the next frame to write writes
/// it, and every frame that follows it and is already waiting ([`Tables::hand_in`]). A worker
/// that hands in a frame while another writes leaves it to that one and goes back to the
/// analysis. (A table thread cost a wake-up, a system call and a context switch per frame:
/// ~3 % of the CPU time of a 2500-grain frame and ~10 % of a 400-grain one.)
struct Tables {
    /// Handed in out of order, waiting for an earlier frame.
    waiting: std::collections::BTreeMap<u64, Analysed>,
    /// The next frame to write.
    next: u64,
    /// A worker is writing (it owns `state` meanwhile, outside the lock).
    writing: bool,
    state: Option<TableState>,
    /// Writing failed: the workers stop and the run reports this.
    error: Option<anyhow::Error>,
}

impl Tables {
    /// Hand in an analysed frame; write it and what follows it if no other worker is writing.
    /// `Err` once writing has failed (the error itself is kept for the run's report).
    fn hand_in(
        tables: &std::sync::Mutex<Tables>,
        item: Analysed,
        path: &Path,
        sinks: &Sinks,
        feed: &std::sync::Mutex<Feed<'_>>,
        wake: &std::sync::Condvar,
    ) -> Result<(), ()> {
        let timed = item.2.timed;
        let mut t = tables.lock().expect("tables poisoned");
        if t.error.is_some() {
            return Err(());
        }
        t.waiting.insert(item.0, item);
        if t.writing {
            return Ok(());
        }
        let mut clock = CpuClock::start_if(timed);
        loop {
            let next = t.next;
            let Some(item) = t.waiting.remove(&next) else { break };
            t.next += 1;
            t.writing = true;
            let mut state = t.state.take().expect("the tables' state is here while nobody writes");
            drop(t);
            clock.lap();
            let done = state.write(item, path, sinks);
            state.written.times.tables += clock.lap();
            t = tables.lock().expect("tables poisoned");
            t.state = Some(state);
            t.writing = false;
            if let Err(e) = done {
                t.error = Some(e);
                drop(t);
                let mut f = feed.lock().expect("frame feed poisoned");
                f.closed = true;
                drop(f);
                wake.notify_all();
                return Err(());
            }
            let mut f = feed.lock().expect("frame feed poisoned");
            f.in_flight -= 1;
            Feed::release(f, wake);
        }
        Ok(())
    }
}

impl TableState {
    /// Append one frame (in decode order) to the run's buffers, summary and scene; flush the
    /// buffers when they are full.
    fn write(&mut self, item: Analysed, path: &Path, sinks: &Sinks) -> anyhow::Result<()> {
        let (seq, r, t, index, nc) = item;
        let w = &mut self.written;
        w.times.add(&t);
        match r {
            Ok((r, pages)) => {
                w.analysed += 1;
                w.contacts += nc as u64;
                w.warnings.extend(r.warnings.iter().map(|m| format!("{}: {m}", path.display())));
                w.acc.push(&r);
                self.buffers.push(&r, pages);
                if let Some(sc) = self.scene.as_mut() {
                    sc.write_scene(r.row.time, &crate::scene::cell_scene(&r))?;
                }
                r.cells.recycle();
            }
            Err(e) => w.warnings.push(format!("{}: frame {index} skipped: {e}", path.display())),
        }
        if self.buffers.rows() >= FLUSH_ROWS || tail_flush(seq, self.expected) {
            sinks.flush(&mut self.buffers)?;
        }
        Ok(())
    }
}

/// One analysed frame on its way into the tables: decode order, the result and its encoded
/// table pages, stage times, frame index, contacts.
type Analysed = (u64, crate::Result<(FrameResult, FramePages)>, StageTimes, u64, usize);

/// The shared state of one run's workers ([`analyze_file`]): the chunk walk, decoded chunks
/// waiting for their turn, the frame assembler, and the frames ready for analysis.
struct Feed<'a> {
    chunks: FrameChunks<'a>,
    /// Chunks handed out so far, and the next one to assemble.
    taken: u64,
    next: u64,
    /// Decoded out of order, waiting for an earlier chunk.
    early: std::collections::BTreeMap<u64, DecodedChunk>,
    asm: FrameAssembler,
    /// Assembled frames kept by `--every`, with their decode order, for any worker to analyse.
    ready: std::collections::VecDeque<(u64, Frame)>,
    /// Complete frames seen (for `--every`) and frames kept.
    seen: u64,
    sent: u64,
    /// Frames kept but not yet written to the tables (bounds memory).
    in_flight: usize,
    /// The walk is over (or a decode error ended the stream).
    walked: bool,
    /// The end of the stream was handled (no frame will be added to `ready`).
    ended: bool,
    /// Writing the tables failed: workers stop too.
    closed: bool,
    stop: Option<anyhow::Error>,
    decode_ns: u64,
    /// Workers now blocked on the feed's condition variable: a change is signalled only when
    /// there is one (every `notify_all` is a futex system call, ~10 µs on this VM's cores).
    waiting: usize,
}

impl Feed<'_> {
    /// Release the feed and wake the workers, if any waits (`notify_all` is a system call).
    fn release(feed: std::sync::MutexGuard<'_, Self>, wake: &std::sync::Condvar) {
        let waiting = feed.waiting > 0;
        drop(feed);
        if waiting {
            wake.notify_all();
        }
    }

    /// Assemble the chunks now in order, keeping every `every`-th frame.
    fn assemble(&mut self, every: u64) {
        while let Some(c) = self.early.remove(&self.next) {
            self.next += 1;
            self.asm.feed(c);
            self.drain(every);
        }
        if self.walked && self.next == self.taken && !self.ended {
            self.ended = true;
            if self.stop.is_none() {
                if let Some(Err(e)) = self.asm.end(self.chunks.contacts_registered()) {
                    self.stop = Some(anyhow::Error::new(e));
                }
            }
        }
    }

    fn drain(&mut self, every: u64) {
        while self.stop.is_none() {
            match self.asm.next_frame() {
                None => break,
                Some(Ok(f)) => {
                    let keep = self.seen % every == 0;
                    self.seen += 1;
                    if keep {
                        self.ready.push_back((self.sent, f));
                        self.sent += 1;
                        self.in_flight += 1;
                    }
                }
                Some(Err(e)) => {
                    self.stop = Some(anyhow::Error::new(e));
                    self.walked = true;
                }
            }
        }
    }
}

/// What a worker does next.
enum Step<'a> {
    Analyse(u64, Frame),
    Decode(u64, ChunkJob<'a>),
    Done,
}

/// Analyse one recording into the shared sinks. `on_frame` is called per analysed frame.
///
/// `workers` loops on the rayon pool share the reading and the analysis, without a barrier
/// between frames: a worker analyses the next assembled frame if there is one, else takes the
/// next chunk of the file ([`FrameChunks`]: the walk only reads chunk headers), decompresses and
/// decodes it, and feeds it — and any chunks other workers decoded out of turn — to the frame
/// assembler in file order; each analysed frame's table pages are encoded on its worker (see
/// [`FramePages`]), and the worker whose frame is the next in decode order appends it and the
/// waiting frames after it to the run's buffers, flushes them to Parquet and writes the scene
/// (`Tables`). Memory: a worker takes a new
/// chunk only while fewer than `batch_per_worker × workers` frames are assembled but not yet
/// written, whatever the file size.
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
    let workers = rayon::current_num_threads().max(1);
    let limit = (workers * cfg.batch_per_worker).max(2);
    let every = cfg.every;
    let timed = cfg.time_stages;
    let feed = std::sync::Mutex::new(Feed {
        chunks: reader.frame_chunks(),
        taken: 0,
        next: 0,
        early: Default::default(),
        asm: reader.frame_assembler(),
        ready: Default::default(),
        seen: 0,
        sent: 0,
        in_flight: 0,
        walked: false,
        ended: false,
        closed: false,
        stop: None,
        decode_ns: 0,
        waiting: 0,
    });
    let wake = std::sync::Condvar::new();
    let lock = || feed.lock().expect("frame feed poisoned");
    let tables = std::sync::Mutex::new(Tables {
        waiting: Default::default(),
        next: 0,
        writing: false,
        state: Some(TableState {
            buffers: RunBuffers::new(meta.clone(), cfg.with_grains),
            written: Written { acc: SummaryAcc::new(meta.clone(), cfg.window, cfg.options), warnings: Vec::new(), analysed: 0, contacts: 0, times: StageTimes::default() },
            scene,
            expected: reader.message_count(Topic::Contacts).map(|n| n.div_ceil(every.max(1))),
        }),
        error: None,
    });
    rayon::scope(|sc| {
        for _ in 0..workers {
            let (meta, wake, lock, tables, feed) = (&meta, &wake, &lock, &tables, &feed);
            sc.spawn(move |_| {
                let mut dec = ChunkDecoder::default();
                loop {
                    let step = {
                        let mut f = lock();
                        loop {
                            if f.closed {
                                break Step::Done;
                            }
                            if let Some((seq, fr)) = f.ready.pop_front() {
                                break Step::Analyse(seq, fr);
                            }
                            if f.ended {
                                break Step::Done;
                            }
                            if !f.walked && f.in_flight < limit {
                                let mut t = CpuClock::start_if(timed);
                                let job = f.chunks.next();
                                f.decode_ns += t.lap();
                                match job {
                                    Some(job) => {
                                        let c = f.taken;
                                        f.taken += 1;
                                        break Step::Decode(c, job);
                                    }
                                    None => {
                                        f.walked = true;
                                        f.assemble(every);
                                        if f.waiting > 0 {
                                            wake.notify_all();
                                        }
                                        continue;
                                    }
                                }
                            }
                            // other workers are decoding the last chunks, or the tables
                            // are behind: wait for either
                            f.waiting += 1;
                            f = wake.wait(f).expect("frame feed poisoned");
                            f.waiting -= 1;
                        }
                    };
                    match step {
                        Step::Done => break,
                        Step::Decode(c, job) => {
                            let mut t = CpuClock::start_if(timed);
                            let d = job.decode(&mut dec);
                            let mut f = lock();
                            f.early.insert(c, d);
                            f.assemble(every);
                            f.decode_ns += t.lap();
                            Feed::release(f, wake);
                        }
                        Step::Analyse(seq, fr) => {
                            let mut t = StageTimes { timed, ..Default::default() };
                            let r = analyze_frame(&fr, &cfg.options, &mut t).and_then(|r| {
                                let mut t0 = CpuClock::start_if(timed);
                                let pages = FramePages::encode(meta, &r, cfg.with_grains)?;
                                t.tables += t0.lap();
                                Ok((r, pages))
                            });
                            on_frame();
                            let item = (seq, r, t, fr.index(), fr.contact_count());
                            if Tables::hand_in(tables, item, path, sinks, feed, wake).is_err() {
                                break; // writing failed: the error is reported below
                            }
                        }
                    }
                }
            });
        }
    });
    let tables = tables.into_inner().expect("tables poisoned");
    if let Some(e) = tables.error {
        return Err(e);
    }
    let TableState { mut buffers, written: mut w, scene, .. } = tables.state.expect("the tables' state is back once every worker is done");
    let mut clock = CpuClock::start_if(timed);
    sinks.flush(&mut buffers)?;
    if let Some(sc) = scene {
        sc.finish().context("cannot finish the scene file")?;
    }
    w.times.tables += clock.lap();
    let written = w;
    let Written { acc, mut warnings, analysed, contacts, mut times } = written;
    let mut f = feed.into_inner().expect("frame feed poisoned");
    times.decode += f.decode_ns;
    let mut damage: Vec<String> = f.asm.damage().iter().map(|d| d.to_string()).collect();
    if f.asm.incomplete_frames() > 0 {
        damage.push(format!("{} incomplete frame(s) skipped", f.asm.incomplete_frames()));
    }
    if let Some(e) = f.stop.take() {
        if analysed == 0 && damage.is_empty() {
            return Err(e.context(format!("{}: no frame could be analysed", path.display())));
        }
        damage.push(format!("reading stopped: {}", crate::error::chain_message(&*e)));
    }
    if analysed == 0 && damage.is_empty() {
        anyhow::bail!("{}: the file holds no analysis frames", path.display());
    }
    let damage = if damage.is_empty() { None } else { Some(damage.join("; ")) };
    // Unmapping the file tears down its page tables (≈ 2 ms for the bench file's 92 MB, and the
    // last thing of a run): left to an idle worker of the pool, while this one goes on.
    drop(f);
    rayon::spawn(move || drop(reader));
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

/// Analyse all files into `out`; returns the summary and the outcomes. The tables and
/// summary.json are written under hidden partial names and renamed into place at the end
/// ([`Sinks::commit`]); on an error the files in place are left as they were.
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
                let message = crate::error::chain_message(&*e);
                eprintln!("cells: error: {message}");
                summary.failed.push(FailedRun { path: p.clone(), error: message });
                kept.push(None);
            }
        }
    }
    // summary.json beside the tables, replaced with them (a partial file first, as the tables)
    let path = out.join("summary.json");
    let partial = out.join(".summary.json.partial");
    let text = serde_json::to_string_pretty(&summary)?;
    if let Err(e) = std::fs::write(&partial, &text) {
        sinks.discard();
        let _ = std::fs::remove_file(&partial);
        return Err(e).with_context(|| format!("cannot write {}", partial.display()));
    }
    if let Err(e) = sinks.commit() {
        let _ = std::fs::remove_file(&partial);
        return Err(e.into());
    }
    std::fs::rename(&partial, &path).with_context(|| format!("cannot write {}", path.display()))?;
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
        time_stages: false,
    };
    let progress = std::io::stderr().is_terminal();
    let (summary, outcomes) = pool.install(|| analyze_files(&args.files, &args.out, &cfg, progress))?;
    let (frames, contacts): (u64, u64) = outcomes.iter().flatten().fold((0, 0), |a, o| (a.0 + o.frames, a.1 + o.contacts));
    eprintln!(
        "cells: {} run(s), {} frame(s), {} contact(s) analysed into {}",
        summary.runs.len(), frames, contacts, args.out.display()
    );
    if let Some(base) = &args.scene {
        // with several runs each has a scene file of its own (`scene::scene_path`): say where
        let n = args.files.len();
        let written: Vec<String> = args
            .files
            .iter()
            .filter(|f| !summary.failed.iter().any(|x| &x.path == *f))
            .map(|f| crate::scene::scene_path(base, &run_id(f), n).display().to_string())
            .collect();
        if !written.is_empty() {
            eprintln!("cells: scene{} in {}", if written.len() > 1 { "s" } else { "" }, written.join(", "));
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    }
    if !summary.failed.is_empty() {
        anyhow::bail!("{} of {} run(s) could not be analysed", summary.failed.len(), args.files.len());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_last_row_groups_are_16_then_4_then_1_frames_from_the_end() {
        let flushes: Vec<u64> = (0..100).filter(|&seq| tail_flush(seq, Some(100))).collect();
        // after these frames 16, 4 and 1 frames remain; the last frame's group goes out at
        // the end of the run
        assert_eq!(flushes, [83, 95, 98]);
        assert!((0..100).all(|seq| !tail_flush(seq, None)), "no count, no early flush");
        // a summary that announces fewer frames than come: no flush past its count
        assert!((5..100).all(|seq| !tail_flush(seq, Some(5))));
        assert_eq!((0..5).filter(|&seq| tail_flush(seq, Some(5))).collect::<Vec<_>>(), [0, 3]);
    }
}
