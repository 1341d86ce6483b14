//! `cells plot --fig N --input DIR --out figN.svg`, `cells plot --all --input DIR --out figs/`,
//! `cells plot --list`.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context};

use crate::cli::PlotArgs;
use crate::figures::{self, Inputs, Outcome, FIGURES};
use crate::statistics::{Campaign, Stats, StatsError};

/// Run `cells plot`.
pub fn run(a: &PlotArgs) -> anyhow::Result<()> {
    if a.list {
        for f in &FIGURES {
            println!("{:>2}  {:<20} {}  [from {}]", f.number, f.name, f.title, f.source);
        }
        return Ok(());
    }
    let Some(input) = &a.input else { bail!("--input DIR (the `cells analyze` output) is required") };
    let t0 = Instant::now();
    let campaign = match Campaign::load(input) {
        Ok(c) => Some(c),
        Err(e @ StatsError::Missing { .. }) => {
            eprintln!("cells plot: {e}; data figures will say what they need");
            None
        }
        Err(e) => return Err(e).with_context(|| format!("reading the analysed tables in {}", input.display())),
    };
    let stats = campaign.as_ref().map(|c| Stats::compute(c, &a.opts.config()));
    let inp = Inputs { dir: input, campaign: campaign.as_ref(), stats: stats.as_ref() };
    let report = |n: u32, p: &std::path::Path, o: &Outcome| match o {
        Outcome::Drawn { series } => eprintln!("figure {n:>2}: {} ({series} series)", p.display()),
        Outcome::Missing { reason } => eprintln!("figure {n:>2}: {} — data missing: {reason}", p.display()),
    };
    match (a.fig, a.all) {
        (Some(n), false) => {
            figures::info(n)?;
            let out = a.out.clone().unwrap_or_else(|| PathBuf::from(format!("fig{n}.svg")));
            let o = figures::render(n, &inp, &out)?;
            report(n, &out, &o);
        }
        (None, true) => {
            let dir = a.out.clone().unwrap_or_else(|| PathBuf::from("figs"));
            std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
            let mut failed = 0;
            for (f, p, r) in figures::render_all(&inp, &dir) {
                match r {
                    Ok(o) => report(f.number, &p, &o),
                    Err(e) => {
                        failed += 1;
                        eprintln!("figure {:>2}: {} failed: {e}", f.number, p.display());
                    }
                }
            }
            if failed > 0 {
                bail!("{failed} figure(s) failed");
            }
        }
        _ => bail!("give exactly one of --fig N, --all or --list"),
    }
    eprintln!("cells plot: done in {:.2} s", t0.elapsed().as_secs_f64());
    Ok(())
}
