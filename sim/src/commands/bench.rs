//! `sim bench`: time the engine on a benchmark scene and print particle-steps per second.

use anyhow::Context;

use crate::bench::{run_bench, run_scaling, ScalingReport};
use crate::cli::BenchArgs;

/// Run the reference workload; the report goes to stdout (text, or JSON with `--json`).
pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.steps > 0, "--steps must be at least 1");
    anyhow::ensure!(!args.threads.is_empty() && args.threads.iter().all(|&t| t > 0), "--threads must be at least 1");
    anyhow::ensure!(args.rounds > 0, "--rounds must be at least 1");
    let failed = || format!("benchmark on {} (N = {}) failed", args.scene.display(), args.sides);
    if let ([threads], 1) = (&args.threads[..], args.rounds) {
        return single(&args, *threads, failed);
    }
    let r = run_scaling(&args.scene, args.sides, args.steps, &args.threads, args.rounds).with_context(failed)?;
    print_scaling(&args, &r);
    Ok(())
}

/// One world, timed right after its preparation.
fn single(args: &BenchArgs, threads: usize, failed: impl Fn() -> String) -> anyhow::Result<()> {
    let r = run_bench(&args.scene, args.sides, args.steps, threads).with_context(failed)?;
    if args.json {
        let v = serde_json::json!({
            "scene": args.scene.display().to_string(),
            "sides": args.sides,
            "threads": threads,
            "grains": r.grains,
            "steps": r.steps,
            "seconds": r.seconds,
            "cpu_seconds": r.cpu_seconds,
            "particle_steps_per_s": r.particle_steps_per_s,
            "contacts": r.contacts,
        });
        println!("{v}");
    } else {
        println!("scene               {}", args.scene.display());
        println!("sides               {}", args.sides);
        println!("threads             {threads}");
        println!("grains              {}", r.grains);
        println!("steps               {}", r.steps);
        println!("seconds             {:.3}", r.seconds);
        match r.cpu_seconds {
            Some(c) => println!("cpu seconds         {c:.2} (all threads)"),
            None => println!("cpu seconds         unavailable"),
        }
        println!("particle-steps/s    {:.3e}", r.particle_steps_per_s);
        println!("contacts            {}", r.contacts);
    }
    Ok(())
}

/// The comparison of thread counts: per count, the median over the rounds and its ratio to the
/// first count's.
fn print_scaling(args: &BenchArgs, r: &ScalingReport) {
    let rate = |s: f64| (r.grains * r.steps) as f64 / s;
    let base = r.runs[0].median_seconds();
    if args.json {
        let runs: Vec<_> = r
            .runs
            .iter()
            .map(|t| {
                let m = t.median_seconds();
                serde_json::json!({
                    "threads": t.threads,
                    "seconds": t.seconds,
                    "median_seconds": m,
                    "particle_steps_per_s": rate(m),
                    "ratio": base / m,
                    "contacts": t.contacts,
                })
            })
            .collect();
        let v = serde_json::json!({
            "scene": args.scene.display().to_string(),
            "sides": args.sides,
            "grains": r.grains,
            "steps": r.steps,
            "rounds": r.rounds,
            "runs": runs,
        });
        println!("{v}");
    } else {
        println!("scene    {} (N = {}, {} grains)", args.scene.display(), args.sides, r.grains);
        println!("steps    {} per run, {} rounds", r.steps, r.rounds);
        println!("threads  median s  particle-steps/s  fastest–slowest run  ratio to {} thread(s)", r.runs[0].threads);
        for t in &r.runs {
            let m = t.median_seconds();
            let (lo, hi) = t.seconds.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &s| (a.min(s), b.max(s)));
            println!("{:>7}  {:>8.3}  {:>16.3e}  {:>8.3e}–{:.3e}  {:>5.2}", t.threads, m, rate(m), rate(lo), rate(hi), base / m);
        }
    }
}
