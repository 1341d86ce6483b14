//! Running a campaign's points: one point in this process (`sim campaign --task K`, which is
//! also what every Slurm array task runs), or the whole grid locally, several at once, each
//! point as a child `sim campaign --task K`.

use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use anyhow::Context;
use quadron::load::RecordReader;
use quadron::record::Topic;
use quadron::Phase;

use super::grid::GridPoint;
use super::manifest::Manifest;
use crate::cli::RecordArgs;

/// True if `path` is a finished recording of a completed run: the file has its footer, no
/// damage, and its last `/stats` sample is in the `done` phase. A killed or crashed run fails
/// this and is redone.
pub fn run_is_complete(path: &Path) -> bool {
    let Ok(reader) = RecordReader::open(path) else { return false };
    let mut msgs = reader.messages(&[Topic::Stats]);
    let mut last_phase = None;
    for m in msgs.by_ref() {
        match m {
            Ok(quadron::load::Record::Stats(s)) => last_phase = Some(s.phase),
            _ => return false,
        }
    }
    msgs.damage().is_empty() && last_phase == Some(Phase::Done as i32)
}

/// Run one point in this process (the entry point of `--task K`).
pub fn run_point(dir: &Path, manifest: &Manifest, point: &GridPoint) -> anyhow::Result<()> {
    let g = &manifest.grid;
    let args = RecordArgs {
        out: dir.join(&point.file),
        config: g.config.as_ref().map(Into::into),
        preset: g.preset(),
        sides: Some(point.sides),
        mu: Some(point.mu),
        seed: Some(point.seed),
        particles: g.particles,
        threads: g.threads,
        force: true,
        dry_run: false,
    };
    crate::commands::record::run(args)
        .with_context(|| format!("campaign run {} ({})", point.index, point.file))
}

/// Outcome of a local campaign.
#[derive(Debug, Default)]
pub struct LocalReport {
    pub skipped: Vec<usize>,
    pub done: Vec<usize>,
    pub failed: Vec<(usize, String)>,
}

/// Run every incomplete point of the campaign in `dir`, `jobs` at a time, each as a child
/// process of this executable (`campaign --out DIR --task K`) logging to `DIR/logs/`.
pub fn run_local(dir: &Path, manifest: &Manifest, jobs: usize) -> anyhow::Result<LocalReport> {
    let exe = std::env::current_exe().context("cannot find the sim executable")?;
    let logs = dir.join("logs");
    std::fs::create_dir_all(&logs).with_context(|| format!("cannot create {}", logs.display()))?;
    let mut report = LocalReport::default();
    let todo: Vec<&GridPoint> = manifest
        .runs
        .iter()
        .filter(|p| {
            let complete = run_is_complete(&dir.join(&p.file));
            if complete {
                report.skipped.push(p.index);
            }
            !complete
        })
        .collect();
    eprintln!(
        "campaign: {} runs, {} complete and skipped, {} to run, {} at a time",
        manifest.runs.len(),
        report.skipped.len(),
        todo.len(),
        jobs.max(1)
    );
    let next = AtomicUsize::new(0);
    let results = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..jobs.max(1).min(todo.len().max(1)) {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(p) = todo.get(k) else { break };
                let log = logs.join(p.file.replace(".mcap", ".log"));
                let status = std::fs::File::create(&log).and_then(|f| {
                    Command::new(&exe)
                        .arg("campaign")
                        .arg("--out")
                        .arg(dir)
                        .arg("--task")
                        .arg(p.index.to_string())
                        .stdin(Stdio::null())
                        .stdout(Stdio::null())
                        .stderr(f)
                        .status()
                });
                let r = match status {
                    Ok(s) if s.success() => Ok(()),
                    Ok(s) => Err(format!("exit {s}; see {}", log.display())),
                    Err(e) => Err(e.to_string()),
                };
                eprintln!("campaign: run {} ({}) {}", p.index, p.file, if r.is_ok() { "done" } else { "FAILED" });
                results.lock().unwrap().push((p.index, r));
            });
        }
    });
    let mut results = results.into_inner().unwrap();
    results.sort_by_key(|r| r.0);
    for (k, r) in results {
        match r {
            Ok(()) => report.done.push(k),
            Err(e) => report.failed.push((k, e)),
        }
    }
    Ok(report)
}
