//! `cells stats DIR [--json]`: the campaign statistics of issue 5, printed (text or JSON) and
//! written as Parquet under `DIR/stats/` (see [`crate::statistics::tables`]).

use std::time::Instant;

use anyhow::Context;

use crate::cli::StatsArgs;
use crate::statistics::{tables, Campaign, Stats};

/// Run `cells stats`.
pub fn run(a: &StatsArgs) -> anyhow::Result<()> {
    let t0 = Instant::now();
    let cfg = a.opts.config();
    let c = Campaign::load(&a.dir).with_context(|| format!("reading the analysed tables in {}", a.dir.display()))?;
    let t_load = t0.elapsed().as_secs_f64();
    let s = Stats::compute(&c, &cfg);
    let out = a.out.clone().unwrap_or_else(|| a.dir.join("stats"));
    let files = tables::write_parquet(&s, &out)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&s)?);
    } else {
        print!("{}", tables::text(&s));
    }
    eprintln!(
        "cells stats: {} runs, {} cells; {} tables written to {} (load {:.2} s, total {:.2} s)",
        s.runs,
        s.cells,
        files.len(),
        out.display(),
        t_load,
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
