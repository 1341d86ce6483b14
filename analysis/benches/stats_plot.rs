//! `cells stats` + `cells plot --all` over a synthetic 100-run analysed campaign (issue 5's
//! performance target: ≤ 30 s on the 2-core machine).
//!
//! The campaign is the paper's grid (N ∈ {5, 6, 13, 64} × μ ∈ {0.01, 0.1, 0.5, 1, 10} × 5
//! replicates) at the `quick` preset's size: 161 frames to ε = 0.16 and 450 interior cells per
//! frame (≈ 7.2 M cell rows), written by `statistics::synthetic`. Generation is not timed; the
//! two commands are run through the same entry points as the CLI (the text of `stats`
//! goes to the bench's stdout). A stage split (load, compute, write, render) is printed first.
//!
//! `cargo bench -p quadron-analysis --bench stats_plot [-- --cells C --frames F --keep DIR]`

use std::time::Instant;

use clap::Parser;
use quadron_analysis::cli::{Cli, Command};
use quadron_analysis::commands;
use quadron_analysis::statistics::synthetic::{write, SyntheticSpec};

fn arg(args: &[String], name: &str) -> Option<String> {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1).cloned())
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let mut spec = SyntheticSpec::paper_grid();
    if let Some(c) = arg(&args, "--cells") {
        spec.cells = c.parse()?;
    }
    if let Some(f) = arg(&args, "--frames") {
        spec.frames = f.parse()?;
    }
    let tmp = tempfile::tempdir()?;
    let dir = arg(&args, "--keep").map(std::path::PathBuf::from).unwrap_or_else(|| tmp.path().to_path_buf());
    let t = Instant::now();
    let rows = write(&spec, &dir)?;
    let size = std::fs::metadata(dir.join("cells.parquet"))?.len();
    eprintln!(
        "synthetic campaign: {} runs × {} frames × {} cells = {rows} cell rows ({:.0} MB cells.parquet), written in {:.1} s",
        spec.runs(),
        spec.frames,
        spec.cells,
        size as f64 / 1e6,
        t.elapsed().as_secs_f64()
    );
    // Stage split (library calls), then the two commands end to end (the headline figure).
    {
        use quadron_analysis::figures::{render_all, Inputs};
        use quadron_analysis::statistics::{tables, Campaign, Stats, StatsConfig};
        let t = Instant::now();
        let c = Campaign::load(&dir)?;
        let t_load = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let s = Stats::compute(&c, &StatsConfig::default());
        let t_compute = t.elapsed().as_secs_f64();
        let t = Instant::now();
        tables::write_parquet(&s, &dir.join("stats_split"))?;
        let text = tables::text(&s);
        let t_write = t.elapsed().as_secs_f64();
        let figs = dir.join("figs_split");
        std::fs::create_dir_all(&figs)?;
        let t = Instant::now();
        let n = render_all(&Inputs { dir: &dir, campaign: Some(&c), stats: Some(&s) }, &figs).len();
        let t_render = t.elapsed().as_secs_f64();
        eprintln!(
            "stages: load {t_load:.2} s, compute {t_compute:.2} s, write tables + text ({} B) {t_write:.2} s, render {n} figures {t_render:.2} s",
            text.len()
        );
    }
    let d = dir.to_string_lossy().to_string();
    let figs = dir.join("figs").to_string_lossy().to_string();
    let stats = Cli::try_parse_from(["cells", "stats", d.as_str()])?;
    let plot = Cli::try_parse_from(["cells", "plot", "--all", "--input", d.as_str(), "--out", figs.as_str()])?;
    let t0 = Instant::now();
    if let Command::Stats(a) = &stats.command {
        commands::stats::run(a)?;
    }
    let t_stats = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    if let Command::Plot(a) = &plot.command {
        commands::plot::run(a)?;
    }
    let t_plot = t1.elapsed().as_secs_f64();
    let total = t_stats + t_plot;
    eprintln!(
        "BENCH stats_plot: {} runs, {rows} cell rows, {} threads: cells stats {t_stats:.2} s, cells plot --all {t_plot:.2} s, total {total:.2} s (target ≤ 30 s) {}",
        spec.runs(),
        rayon::current_num_threads(),
        if total <= 30.0 { "PASS" } else { "FAIL" }
    );
    Ok(())
}
