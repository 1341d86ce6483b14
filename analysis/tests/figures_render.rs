//! Every data figure renders from a small synthetic analysed campaign as well-formed SVG with
//! the expected series and no NaN coordinates; figures without data write a placeholder that
//! says what they need.

mod svg_check;

use std::path::Path;

use quadron_analysis::figures::{self, Inputs, Outcome, FIGURES};
use quadron_analysis::statistics::synthetic::{write, SyntheticSpec};
use quadron_analysis::statistics::{Campaign, Stats, StatsConfig};

fn check(path: &Path) -> Vec<svg_check::El> {
    let s = std::fs::read_to_string(path).unwrap();
    let els = svg_check::parse(&s).unwrap_or_else(|e| panic!("{}: not well-formed: {e}", path.display()));
    assert!(!svg_check::has_nan(&els), "{}: NaN/inf in the SVG", path.display());
    els
}

#[test]
fn data_figures_render_with_expected_series() {
    let dir = tempfile::tempdir().unwrap();
    let spec = SyntheticSpec::small();
    write(&spec, dir.path()).unwrap();
    let c = Campaign::load(dir.path()).unwrap();
    let s = Stats::compute(&c, &StatsConfig::default());
    let inp = Inputs { dir: dir.path(), campaign: Some(&c), stats: Some(&s) };
    let (n_n, n_mu, n_k3, n_k4) = (2, 2, 6, 5); // N ∈ {5, 64}, μ ∈ {0.1, 1}, k = 3…8, k = 4…8
    // (figure, expected series, minimum <polyline> count, legend texts that must appear)
    let expect: Vec<(u32, usize, usize, Vec<&str>)> = vec![
        (4, n_n, n_n, vec!["N = 5", "N = 64"]),
        (5, n_n * n_mu * 2, n_n * n_mu, vec!["μ = 0.1", "μ = 1", "Weibull fit (MLE)"]),
        (6, 4 * 2 + 2, 4 * 2, vec!["maximum likelihood", "least squares, binned PDF", "paper (Fig. 6)"]),
        (7, n_n * n_mu * n_k3, n_n * n_mu * n_k3, vec!["k = 3", "k = 8"]),
        (8, n_n * n_mu * n_k3, n_n * n_mu * n_k3, vec!["k = 3", "k = 8"]),
        (9, n_n * n_k3, n_n * n_k3, vec!["k = 3", "k = 8"]),
        (11, n_n * n_mu * n_k4, n_n * n_mu * n_k4, vec!["k = 4", "k = 8"]),
        (12, n_n * n_k4, n_n * n_k4, vec!["k = 4", "k = 8"]),
        (13, n_n, n_n, vec!["N = 5", "N = 64"]),
        (14, n_k4, n_k4, vec!["k = 4", "k = 8"]),
        (15, 1, 0, vec!["relative frequency"]),
    ];
    for (n, series, polylines, labels) in expect {
        let out = dir.path().join(format!("fig{n}.svg"));
        let o = figures::render(n, &inp, &out).unwrap();
        assert_eq!(o, Outcome::Drawn { series }, "figure {n}");
        let els = check(&out);
        let pl = svg_check::count(&els, "polyline");
        assert!(pl >= polylines, "figure {n}: {pl} polylines, expected ≥ {polylines}");
        let texts = svg_check::texts(&els);
        for l in labels {
            assert!(texts.iter().any(|t| t == l), "figure {n}: no text {l:?} in {texts:?}");
        }
        // Axis labels carry symbols/units.
        assert!(texts.len() >= 6, "figure {n}: only {} texts", texts.len());
    }
    // Figure 5 draws a marker per non-empty histogram bin; figure 15 a rectangle per filled bin.
    let els = check(&dir.path().join("fig5.svg"));
    assert!(svg_check::count(&els, "circle") >= 20);
    let els = check(&dir.path().join("fig15.svg"));
    assert!(svg_check::count(&els, "rect") >= 100);
}

/// Every data figure, including the 4 × 5 panel grids of figures 7, 8 and 11 over the paper's
/// N × μ campaign, keeps its smallest text at ≥ 6 pt when printed at one column width.
#[test]
fn data_figures_read_at_one_column_width() {
    let dir = tempfile::tempdir().unwrap();
    let mut spec = SyntheticSpec::paper_grid();
    (spec.replicates, spec.frames, spec.cells) = (1, 17, 60);
    write(&spec, dir.path()).unwrap();
    let c = Campaign::load(dir.path()).unwrap();
    let s = Stats::compute(&c, &StatsConfig::default());
    let inp = Inputs { dir: dir.path(), campaign: Some(&c), stats: Some(&s) };
    for n in [4, 5, 6, 7, 8, 9, 11, 12, 13, 14, 15] {
        let out = dir.path().join(format!("fig{n}.svg"));
        let o = figures::render(n, &inp, &out).unwrap();
        assert!(matches!(o, Outcome::Drawn { .. }), "figure {n}: {o:?}");
        let els = check(&out);
        let pt = svg_check::smallest_pt(&els, 85.0);
        assert!(pt >= 6.0, "figure {n}: smallest text {pt:.2} pt at 8.5 cm");
        if [7, 8, 11].contains(&n) {
            // One panel per (N, μ): 20 frames, each headed once by its μ column / N row.
            let texts = svg_check::texts(&els);
            for h in ["μ = 0.01", "μ = 10", "N = 5", "N = 64"] {
                assert_eq!(texts.iter().filter(|t| *t == h).count(), 1, "figure {n}: header {h:?}");
            }
        }
    }
}

#[test]
fn all_figures_render_and_missing_ones_say_what_they_need() {
    let dir = tempfile::tempdir().unwrap();
    write(&SyntheticSpec::small(), dir.path()).unwrap();
    let c = Campaign::load(dir.path()).unwrap();
    let s = Stats::compute(&c, &StatsConfig::default());
    let inp = Inputs { dir: dir.path(), campaign: Some(&c), stats: Some(&s) };
    let figs = dir.path().join("figs");
    std::fs::create_dir_all(&figs).unwrap();
    let res = figures::render_all(&inp, &figs);
    assert_eq!(res.len(), 15);
    for (f, p, r) in res {
        let o = r.unwrap();
        check(&p);
        // The synthetic campaign has no recordings: the geometry figures must say so.
        if [1, 2, 3, 10].contains(&f.number) {
            match o {
                Outcome::Missing { reason } => assert!(reason.contains("summary.json") || reason.contains(".mcap"), "{reason}"),
                o => panic!("figure {}: {o:?}", f.number),
            }
        } else {
            assert!(matches!(o, Outcome::Drawn { .. }), "figure {}: {o:?}", f.number);
        }
    }
    // Without any tables every figure is a placeholder naming the missing input.
    let empty = tempfile::tempdir().unwrap();
    let inp = Inputs { dir: empty.path(), campaign: None, stats: None };
    for f in &FIGURES {
        let p = empty.path().join(figures::file_name(f));
        let o = figures::render(f.number, &inp, &p).unwrap();
        let Outcome::Missing { reason } = o else { panic!("figure {} drawn without data", f.number) };
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(text.contains("data-missing"), "figure {}", f.number);
        assert!(reason.contains("cells analyze") || reason.contains("summary.json"), "figure {}: {reason}", f.number);
        check(&p);
    }
    assert!(figures::render(16, &inp, &empty.path().join("x.svg")).is_err());
}
