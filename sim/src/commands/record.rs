//! `sim record`: build and validate the effective config, run the protocol and record it.
//!
//! The config is rejected before anything runs (and before the output file is touched).
//! An existing `--out` is refused without `--force`. Ctrl-C (or SIGTERM, SIGHUP: Slurm's
//! `scancel` and time limit), an instability or a step cap stop the run; the file is finished
//! on every path and keeps everything written up to then, and the command exits non-zero.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::Instant;

use anyhow::Context;

use crate::cli::RecordArgs;
use crate::config::resolve;
use crate::protocol::{run_protocol, McapSink, ProgressBar, Summary};

/// Run `sim record`.
pub fn run(args: RecordArgs) -> anyhow::Result<()> {
    let cfg = resolve(args.preset, args.config.as_deref(), &args.overrides())
        .context("the run configuration was rejected")?;
    if args.dry_run {
        print!("{}", cfg.to_toml());
        return Ok(());
    }
    anyhow::ensure!(args.threads >= 1, "--threads must be at least 1");
    if args.out.exists() && !args.force {
        anyhow::bail!("{} already exists (pass --force to overwrite it)", args.out.display());
    }

    let stop = stop_flag()?;

    let mut sink = McapSink::create(&args.out, args.force)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let bound = crate::world::stable_dt_bound(cfg.min_mass(), cfg.material.youngs_modulus);
    eprintln!(
        "sim: recording {} — {} grains, N = {}, μ = {}, seed {}, Δt = {:e} s (bound {:.3e} s), {} thread(s)",
        args.out.display(),
        cfg.grains.count,
        cfg.grains.sides,
        cfg.material.friction,
        cfg.seed,
        cfg.time.dt,
        bound,
        args.threads
    );

    let started = Instant::now();
    let mut bar = ProgressBar::new(std::io::stderr().is_terminal());
    let result = run_protocol(&cfg, args.threads, &mut sink, &mut bar, &stop);
    let finished = sink.finish().with_context(|| format!("cannot finish {}", args.out.display()));
    let elapsed = started.elapsed().as_secs_f64();

    match result {
        Ok(summary) => {
            finished?;
            report(&summary, elapsed, &args.out);
            Ok(())
        }
        Err(e) => {
            let kept = if finished.is_ok() {
                format!("{} was finished and keeps everything recorded up to then", args.out.display())
            } else {
                format!("{} could not be finished either", args.out.display())
            };
            Err(anyhow::Error::new(e).context(format!("the run stopped after {elapsed:.1} s; {kept}")))
        }
    }
}

/// The stop flag (Ctrl-C, SIGTERM, SIGHUP), cleared. The handler is installed once per process (the `ctrlc` crate
/// allows only one), so several runs in one process share it.
fn stop_flag() -> anyhow::Result<Arc<AtomicBool>> {
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    if let Some(flag) = FLAG.get() {
        flag.store(false, Ordering::Relaxed);
        return Ok(Arc::clone(flag));
    }
    let flag = Arc::new(AtomicBool::new(false));
    let handler_flag = Arc::clone(&flag);
    ctrlc::set_handler(move || handler_flag.store(true, Ordering::Relaxed))
        .context("cannot install the Ctrl-C / SIGTERM handler")?;
    let _ = FLAG.set(Arc::clone(&flag));
    Ok(flag)
}

fn report(s: &Summary, elapsed: f64, out: &std::path::Path) {
    let phases: Vec<String> = s
        .phase_steps
        .iter()
        .map(|(p, n)| format!("{} {n}", crate::protocol::progress::phase_name(*p)))
        .collect();
    eprintln!(
        "sim: done in {elapsed:.1} s wall: {} steps to t = {:.4} s ({}), {} frames, h0 = {:.4} m, ε = {:.4}, \
         mean side-wall pressure in shear {:.5e} N/m, inertial number I = {:.2e}",
        s.steps,
        s.time,
        phases.join(", "),
        s.frames,
        s.h0,
        s.strain,
        s.mean_side_pressure,
        s.inertial_number
    );
    eprintln!("sim: wrote {}", out.display());
}
