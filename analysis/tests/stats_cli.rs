//! `cells stats DIR [--json]` and `cells plot` through the command line parser: tables are
//! written as Parquet, JSON is valid, options are validated.

use clap::Parser;
use polars::prelude::*;
use quadron_analysis::cli::{Cli, Command};
use quadron_analysis::commands;
use quadron_analysis::statistics::synthetic::{write, SyntheticSpec};

#[test]
fn stats_writes_parquet_tables_and_plot_writes_every_figure() {
    let dir = tempfile::tempdir().unwrap();
    write(&SyntheticSpec::small(), dir.path()).unwrap();
    let d = dir.path().to_string_lossy().to_string();
    let Command::Stats(a) = Cli::try_parse_from(["cells", "stats", d.as_str(), "--json"]).unwrap().command else { panic!() };
    assert!(a.json);
    assert_eq!(a.opts.k_max, 8);
    commands::stats::run(&a).unwrap();
    for t in ["pk", "pk_by_sides", "dp_de", "vs_strain", "steady", "angle_pdf", "heatmap", "h_hat_pdf", "fits"] {
        let p = dir.path().join("stats").join(format!("{t}.parquet"));
        let df = ParquetReader::new(std::fs::File::open(&p).unwrap()).finish().unwrap();
        assert!(df.height() > 0, "{t} is empty");
    }
    let fits = ParquetReader::new(std::fs::File::open(dir.path().join("stats/fits.parquet")).unwrap()).finish().unwrap();
    // 2 scalings × (4 (N, μ) + 2 N) samples... per-(N, μ): 4, per N: 2 → 6 samples × 4 fits.
    assert_eq!(fits.height(), 6 * 4);
    for c in ["family", "method", "value1", "se1", "value2", "se2", "log_likelihood", "aic", "ks", "mean"] {
        assert!(fits.column(c).is_ok(), "fits.{c}");
    }
    let figs = dir.path().join("figs").to_string_lossy().to_string();
    let Command::Plot(p) = Cli::try_parse_from(["cells", "plot", "--all", "--input", d.as_str(), "--out", figs.as_str()]).unwrap().command else { panic!() };
    commands::plot::run(&p).unwrap();
    assert_eq!(std::fs::read_dir(dir.path().join("figs")).unwrap().count(), 15);
    let one = dir.path().join("fig4.svg").to_string_lossy().to_string();
    let Command::Plot(p) = Cli::try_parse_from(["cells", "plot", "--fig", "4", "--input", d.as_str(), "--out", one.as_str()]).unwrap().command else { panic!() };
    commands::plot::run(&p).unwrap();
    assert!(std::fs::metadata(&one).unwrap().len() > 1000);
    let Command::Plot(p) = Cli::try_parse_from(["cells", "plot", "--list"]).unwrap().command else { panic!() };
    commands::plot::run(&p).unwrap();
    // Bad usage.
    assert!(Cli::try_parse_from(["cells", "plot", "--fig", "4", "--all"]).is_err());
    assert!(Cli::try_parse_from(["cells", "stats", d.as_str(), "--k-max", "2"]).is_err());
    let Command::Plot(p) = Cli::try_parse_from(["cells", "plot", "--fig", "99", "--input", d.as_str()]).unwrap().command else { panic!() };
    assert!(commands::plot::run(&p).is_err());
    // A directory without tables is a clear error for stats.
    let empty = tempfile::tempdir().unwrap();
    let e = empty.path().to_string_lossy().to_string();
    let Command::Stats(a) = Cli::try_parse_from(["cells", "stats", e.as_str()]).unwrap().command else { panic!() };
    let err = format!("{:#}", commands::stats::run(&a).unwrap_err());
    assert!(err.contains("frames.parquet not found") && err.contains("cells analyze"), "{err}");
}
