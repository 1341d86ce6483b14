//! `sim campaign`: run the grid N × μ × replicates locally (several runs at once), write a
//! Slurm job array for it (`--slurm`), or run one grid point (`--task K`, what both use).

use anyhow::Context;

use crate::campaign::{run_is_complete, run_local, run_point, slurm, Grid, Manifest};
use crate::cli::CampaignArgs;

/// Run `sim campaign`.
pub fn run(args: CampaignArgs) -> anyhow::Result<()> {
    if let Some(k) = args.task {
        let manifest = Manifest::read(&args.out)?;
        let point = manifest.point(k)?;
        if run_is_complete(&args.out.join(&point.file)) {
            eprintln!("campaign: run {k} ({}) is complete; skipped", point.file);
            return Ok(());
        }
        return run_point(&args.out, &manifest, point);
    }
    let config = match &args.config {
        Some(p) => Some(
            p.canonicalize()
                .with_context(|| format!("cannot find --config {}", p.display()))?
                .display()
                .to_string(),
        ),
        None => None,
    };
    let grid = Grid {
        preset: args.preset.name().to_string(),
        config,
        particles: args.particles,
        sides: args.sides.clone(),
        mu: args.mu.clone(),
        replicates: args.replicates,
        base_seed: args.seed,
        threads: args.threads,
    };
    grid.validate()?;
    // Every point's config must be valid before anything runs.
    for p in grid.points() {
        let o = crate::config::Overrides { sides: Some(p.sides), friction: Some(p.mu), seed: Some(p.seed), particles: grid.particles };
        crate::config::resolve(grid.preset(), args.config.as_deref(), &o)
            .with_context(|| format!("campaign run {} (N = {}, mu = {}) has an invalid config", p.index, p.sides, p.mu))?;
    }
    let manifest = Manifest::new(grid);
    manifest.write(&args.out)?;
    if args.slurm {
        let script = slurm::write_script(&args.out, &manifest, args.jobs)?;
        println!("{}", script.display());
        eprintln!(
            "campaign: {} runs; submit with `sbatch {}`, then `cells analyze {}/*.mcap --out analysis/`",
            manifest.runs.len(),
            script.display(),
            args.out.display()
        );
        return Ok(());
    }
    let report = run_local(&args.out, &manifest, args.jobs)?;
    if args.json {
        println!(
            "{}",
            serde_json::json!({
                "runs": manifest.runs.len(),
                "skipped": report.skipped,
                "done": report.done,
                "failed": report.failed.iter().map(|(k, e)| serde_json::json!({"index": k, "error": e})).collect::<Vec<_>>(),
            })
        );
    } else {
        println!("{} runs: {} skipped (complete), {} done, {} failed", manifest.runs.len(), report.skipped.len(), report.done.len(), report.failed.len());
    }
    anyhow::ensure!(
        report.failed.is_empty(),
        "{} campaign runs failed: {}",
        report.failed.len(),
        report.failed.iter().map(|(k, e)| format!("#{k}: {e}")).collect::<Vec<_>>().join("; ")
    );
    Ok(())
}
