//! The geometry figures (1–3, 10) drawn over real recordings: MCAP files written with the root
//! crate's writer (disordered packings from `bench::jittered_lattice`), analysed by
//! `cells analyze`, then plotted.

mod svg_check;

use std::path::Path;

use clap::Parser;
use quadron::model::Frame;
use quadron::record::{RecordWriter, WriteOptions};
use quadron_analysis::bench::jittered_lattice;
use quadron_analysis::cli::{Cli, Command};
use quadron_analysis::commands;
use quadron_analysis::figures::{self, Inputs, Outcome};
use quadron_analysis::statistics::{Campaign, Stats, StatsConfig};

fn record(path: &Path, sides: u32, mu: f64, seed: u64) {
    let run = quadron::Run { schema_version: quadron::SCHEMA_VERSION, writer: "test".into(), sides, friction: mu, seed, pressure: 2e4, top_velocity: -0.01, ..Default::default() };
    let mut w = RecordWriter::create(path, WriteOptions { overwrite: true, ..Default::default() }).unwrap();
    w.write_run(&run).unwrap();
    for k in 0..5u64 {
        let mut f: Frame = jittered_lattice(300, 1e-3, 0.015, 0.03, seed * 10 + k);
        f.particles.sides = vec![sides; f.particles.id.len()];
        let t = 0.01 * k as f64;
        f.particles.frame = k;
        f.contacts.frame = k;
        f.walls.frame = k as i64;
        f.particles.time = t;
        f.contacts.time = t;
        f.walls.time = t;
        f.walls.strain = 0.04 * k as f64;
        w.write_frame(&f).unwrap();
    }
    w.finish().unwrap();
}

#[test]
fn geometry_figures_render_over_recorded_frames() {
    let dir = tempfile::tempdir().unwrap();
    let runs = [(5, 0.01, 1), (5, 10.0, 2), (64, 0.5, 3)];
    let mut files = Vec::new();
    for (n, mu, seed) in runs {
        let p = dir.path().join(format!("N{n}_mu{mu}.mcap"));
        record(&p, n, mu, seed);
        files.push(p.to_string_lossy().to_string());
    }
    let out = dir.path().join("analysed");
    let mut argv = vec!["cells".to_string(), "analyze".into()];
    argv.extend(files);
    argv.extend(["--out".into(), out.to_string_lossy().to_string()]);
    let Command::Analyze(a) = Cli::try_parse_from(argv).unwrap().command else { panic!() };
    commands::analyze::run(&a).unwrap();
    let c = Campaign::load(&out).unwrap();
    let s = Stats::compute(&c, &StatsConfig::default());
    let inp = Inputs { dir: &out, campaign: Some(&c), stats: Some(&s) };
    for (n, texts, polygons) in [(1u32, vec!["v_y", "P0"], 100), (2, vec!["quadrons A_pc", "cell polygon", "contacts"], 10), (3, vec!["k = 3", "no recorded run N = 5, μ = 0.5", "rattler", "contact force"], 100), (10, vec!["fitted ellipse", "k = 4"], 20)] {
        let p = dir.path().join(format!("fig{n}.svg"));
        let o = figures::render(n, &inp, &p).unwrap();
        assert!(matches!(o, Outcome::Drawn { .. }), "figure {n}: {o:?}");
        let txt = std::fs::read_to_string(&p).unwrap();
        let els = svg_check::parse(&txt).unwrap_or_else(|e| panic!("figure {n}: {e}"));
        assert!(!svg_check::has_nan(&els), "figure {n}: NaN in the SVG");
        let all = svg_check::texts(&els);
        for t in texts {
            assert!(all.iter().any(|x| x == t || x.starts_with(t)), "figure {n}: no text {t:?} in {all:?}");
        }
        let np = svg_check::count(&els, "polygon");
        assert!(np >= polygons, "figure {n}: {np} polygons, expected ≥ {polygons}");
        assert!(all.iter().any(|x| x == "x [mm]") && all.iter().any(|x| x == "y [mm]"), "figure {n}: axis labels");
        // Printed as the paper prints it (figure 3 across the page, the others at one column),
        // no text is smaller than 6 pt.
        let print_mm = if n == 3 { 178.0 } else { 85.0 };
        let pt = svg_check::smallest_pt(&els, print_mm);
        assert!(pt >= 6.0, "figure {n}: smallest text {pt:.2} pt at {print_mm} mm");
    }
    // Without the recordings the geometry figures say which files they need.
    for f in &files_of(&out) {
        std::fs::remove_file(f).unwrap();
    }
    let p = dir.path().join("fig1_missing.svg");
    let Outcome::Missing { reason } = figures::render(1, &inp, &p).unwrap() else { panic!("drawn without recordings") };
    assert!(reason.contains(".mcap"), "{reason}");
}

fn files_of(out: &Path) -> Vec<std::path::PathBuf> {
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    v["runs"].as_array().unwrap().iter().map(|r| r["meta"]["path"].as_str().unwrap().into()).collect()
}
