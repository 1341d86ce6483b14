//! `sim bench`: time the engine on a benchmark scene and print particle-steps per second.

use anyhow::Context;

use crate::bench::run_bench;
use crate::cli::BenchArgs;

/// Run the reference workload; the report goes to stdout (text, or JSON with `--json`).
pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.steps > 0, "--steps must be at least 1");
    anyhow::ensure!(args.threads > 0, "--threads must be at least 1");
    let r = run_bench(&args.scene, args.sides, args.steps, args.threads)
        .with_context(|| format!("benchmark on {} (N = {}) failed", args.scene.display(), args.sides))?;
    if args.json {
        let v = serde_json::json!({
            "scene": args.scene.display().to_string(),
            "sides": args.sides,
            "threads": args.threads,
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
        println!("threads             {}", args.threads);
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
