//! `cells bench`: end-to-end throughput (decode → rattlers → cells → quadrons → stresses →
//! ellipses → Parquet) on a synthetic disordered packing, in contacts per second, with the split
//! by stage.
//!
//! It builds a few distinct packings ([`crate::bench::jittered_lattice`], or discs from
//! `--packing FILE`), writes `--frames` frames of them to an MCAP through the root crate's
//! `RecordWriter` (zstd as `sim` records, or `--compression`; not timed), then times `cells analyze` on that file
//! (wall clock, all worker threads), `--rounds` times, each time into an empty folder.
//!
//! The split by stage comes from rounds of their own, one after each timed round, with the stage
//! timers on: they are thread CPU clocks ([`crate::cpu_clock`]), summed over threads, and a
//! clock read is a system call (≈ 1 µs on the project machine, ≈ 20 a frame), which the
//! end-to-end figures should not carry: `cells analyze` runs without them. With several rounds
//! every figure is the median over the rounds, taken figure by figure.

use std::time::Instant;

use anyhow::Context;
use quadron::model::Frame;
use quadron::record::{RecordWriter, WriteOptions};

use crate::bench::{from_discs, jittered_lattice, parse_discs};
use crate::cli::BenchArgs;
use crate::commands::analyze::{analyze_files, RunConfig};

/// Distinct packings cycled through the frames.
const VARIANTS: u64 = 8;

/// Result of a benchmark run.
#[derive(Debug, serde::Serialize)]
pub struct BenchResult {
    pub threads: usize,
    /// Instruction set the multiversioned analysis functions ran ([`crate::cpu::level`]).
    pub cpu: &'static str,
    /// Chunk compression of the recording (`zstd`, `lz4`, `none`).
    pub compression: String,
    pub frames: u64,
    pub grains_per_frame: f64,
    pub contacts_per_frame: f64,
    pub cells_per_frame: f64,
    /// Rounds timed; the figures below are medians over them.
    pub rounds: u32,
    pub wall_seconds: f64,
    pub contacts_per_second: f64,
    /// Contacts per second of the slowest and of the fastest round.
    pub contacts_per_second_range: [f64; 2],
    /// Median contacts per second of the rounds with the stage timers on (those of `stages`).
    pub contacts_per_second_timed: f64,
    /// User + system CPU seconds of the process during the analysis (from /proc/self/stat), and
    /// contacts per CPU second: robust against other load on the machine.
    pub cpu_seconds: Option<f64>,
    pub contacts_per_cpu_second: Option<f64>,
    /// (stage, CPU ns per contact, share of CPU time).
    pub stages: Vec<(String, f64, f64)>,
    pub mcap_bytes: u64,
}

fn frames_for(args: &BenchArgs) -> anyhow::Result<Vec<Frame>> {
    let mut out = Vec::new();
    match &args.packing {
        Some(p) => {
            let text = std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?;
            let discs = parse_discs(&text).map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?;
            let rmax = discs.iter().fold(0.0f64, |a, d| a.max(d.2));
            let (mut l, mut r, mut b, mut t) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
            for d in &discs {
                l = l.min(d.0 - d.2);
                r = r.max(d.0 + d.2);
                b = b.min(d.1 - d.2);
                t = t.max(d.1 + d.2);
            }
            let e = 1e-3 * rmax;
            // grow each disc by a small factor so a settled pile of polygons is a contact network
            for v in 0..VARIANTS {
                let grow = 1.0 + 0.004 + 0.001 * v as f64;
                let g: Vec<_> = discs.iter().map(|d| (d.0, d.1, d.2 * grow)).collect();
                out.push(from_discs(&g, [l + e, r - e, b + e, t - e], v));
            }
        }
        None => {
            for v in 0..VARIANTS {
                out.push(jittered_lattice(args.grains, 2.5e-3, 0.012, 0.03, v + 1));
            }
        }
    }
    Ok(out)
}

/// User + system CPU time of this process [s] (Linux /proc/self/stat; None elsewhere).
fn process_cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &s[s.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    // fields after the command: state(0) … utime(11) stime(12), in clock ticks (USER_HZ = 100)
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// Median of a non-empty list (the mean of the two middle values for an even count).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) }
}

/// Entry point of `cells bench`.
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    let dir = match &args.dir {
        Some(d) => d.clone(),
        None => std::env::temp_dir().join(format!("cells-bench-{}", std::process::id())),
    };
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let variants = frames_for(args)?;
    let mcap = dir.join("bench.mcap");
    {
        let mut w = RecordWriter::create(&mcap, WriteOptions { overwrite: true, compression: args.compression, ..Default::default() })
            .with_context(|| format!("cannot create {}", mcap.display()))?;
        let run = quadron::Run {
            schema_version: quadron::SCHEMA_VERSION,
            writer: "cells bench".into(),
            sides: 64,
            particle_count: variants[0].grain_count() as u32,
            friction: 0.5,
            ..Default::default()
        };
        w.write_run(&run)?;
        for k in 0..args.frames {
            let mut f = variants[k % variants.len()].clone();
            let t = 1e-3 * k as f64;
            f.particles.frame = k as u64;
            f.contacts.frame = k as u64;
            f.walls.frame = k as i64;
            f.particles.time = t;
            f.contacts.time = t;
            f.walls.time = t;
            f.walls.strain = 0.1;
            w.write_frame(&f)?;
        }
        w.finish()?;
    }
    let mcap_bytes = std::fs::metadata(&mcap).map(|m| m.len()).unwrap_or(0);
    let threads = args.analysis.threads.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    let cfg = RunConfig {
        options: args.analysis.options(),
        every: 1,
        window: [0.08, 0.16],
        with_grains: true,
        batch_per_worker: 4,
        scene: None,
        time_stages: false,
    };
    let timed_cfg = RunConfig { time_stages: true, ..cfg.clone() };
    let out = dir.join("tables");
    // (wall s, CPU s, stage times) of the rounds, and of the rounds with stage timers
    let (mut rounds, mut timed) = (Vec::new(), Vec::new());
    let mut last = None;
    for _ in 0..args.rounds {
        for (cfg, into) in [(&cfg, &mut rounds), (&timed_cfg, &mut timed)] {
            // every round analyses into an empty folder, as a first analysis does: the previous
            // round's tables are removed here, untimed (replacing them would add the file
            // system's cost of dropping ≈ 90 MB of page cache to the round)
            match std::fs::remove_dir_all(&out) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(e).with_context(|| format!("cannot remove {}", out.display())),
                _ => {}
            }
            let cpu0 = process_cpu_seconds();
            let t0 = Instant::now();
            let (summary, outcomes) = pool.install(|| analyze_files(&[mcap.clone()], &out, cfg, false))?;
            let wall = t0.elapsed().as_secs_f64();
            let cpu = process_cpu_seconds().zip(cpu0).map(|(a, b)| a - b);
            let o = outcomes.into_iter().next().flatten().context("the benchmark run failed")?;
            into.push((wall, cpu, o.times.stages()));
            last = Some((summary, o));
        }
    }
    let (summary, o) = last.context("no round ran")?;
    let s = &summary.runs[0];
    let c = o.contacts as f64;
    let wall = median(rounds.iter().map(|r| r.0).collect());
    let cpu = rounds.iter().map(|r| r.1).collect::<Option<Vec<f64>>>().map(median);
    let stage_ns: Vec<(String, f64)> = timed[0]
        .2
        .iter()
        .enumerate()
        .map(|(k, &(name, _))| (name.to_string(), median(timed.iter().map(|r| r.2[k].1 as f64).collect()) / c))
        .collect();
    let total: f64 = stage_ns.iter().map(|x| x.1).sum();
    let (fastest, slowest) = rounds.iter().fold((f64::INFINITY, 0.0f64), |(a, b), r| (a.min(r.0), b.max(r.0)));
    let cells: u64 = s.cells_in_window;
    let r = BenchResult {
        threads: pool.current_num_threads(),
        cpu: crate::cpu::level(),
        compression: args.compression.name().to_string(),
        frames: o.frames,
        grains_per_frame: variants.iter().map(|f| f.grain_count()).sum::<usize>() as f64 / variants.len() as f64,
        contacts_per_frame: c / o.frames as f64,
        cells_per_frame: cells as f64 / o.frames as f64,
        rounds: args.rounds,
        wall_seconds: wall,
        contacts_per_second: c / wall,
        contacts_per_second_range: [c / slowest, c / fastest],
        contacts_per_second_timed: c / median(timed.iter().map(|r| r.0).collect()),
        cpu_seconds: cpu,
        contacts_per_cpu_second: cpu.map(|t| c / t),
        stages: stage_ns.into_iter().map(|(n, ns)| (n, ns, ns / total)).collect(),
        mcap_bytes,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        println!(
            "cells bench: {} frames x {:.0} grains, {:.0} contacts/frame, {:.0} cells/frame, {} thread(s), {} code",
            r.frames, r.grains_per_frame, r.contacts_per_frame, r.cells_per_frame, r.threads, r.cpu
        );
        println!(
            "end to end: {:.3} s wall, {:.2} M contacts/s (MCAP {:.1} MB, {})",
            r.wall_seconds,
            r.contacts_per_second / 1e6,
            mcap_bytes as f64 / 1e6,
            r.compression
        );
        if r.rounds > 1 {
            let [lo, hi] = r.contacts_per_second_range;
            println!("medians of {} rounds; slowest–fastest round {:.2}–{:.2} M contacts/s", r.rounds, lo / 1e6, hi / 1e6);
        }
        if let (Some(t), Some(r)) = (r.cpu_seconds, r.contacts_per_cpu_second) {
            println!("CPU: {t:.3} s user+sys, {:.2} M contacts per CPU second", r / 1e6);
        }
        println!(
            "split by stage, from {} more round(s) with stage timers on ({:.2} M contacts/s):",
            timed.len(),
            r.contacts_per_second_timed / 1e6
        );
        println!("{:<10} {:>12} {:>8}", "stage", "CPU ns/contact", "share");
        for (n, ns, sh) in &r.stages {
            println!("{:<10} {:>12.1} {:>7.1}%", n, ns, 100.0 * sh);
        }
    }
    if args.dir.is_none() {
        let _ = std::fs::remove_dir_all(&dir);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::median;

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), 2.5);
        assert_eq!(median(vec![7.0]), 7.0);
    }
}
