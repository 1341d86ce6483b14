//! Timing of the per-frame table encoding (not a correctness test; run with --ignored).
use quadron_analysis::bench::jittered_lattice;
use quadron_analysis::frame_analysis::{analyze_frame, Options, StageTimes};
use quadron_analysis::tables::{cells_df, grains_df, FramePages, RunMeta};
use quadron_analysis::cpu_clock::thread_cpu_ns;

/// Least CPU time of `f` over 5 rounds of `n` calls [s per call].
fn best(n: usize, mut f: impl FnMut()) -> f64 {
    (0..5).map(|_| { let t0 = thread_cpu_ns().unwrap(); for _ in 0..n { f() } (thread_cpu_ns().unwrap() - t0) as f64 * 1e-9 / n as f64 }).fold(f64::INFINITY, f64::min)
}

#[test]
#[ignore = "timing"]
fn encode_speed() {
    let f = jittered_lattice(2500, 2.5e-3, 0.012, 0.03, 1);
    let mut t = StageTimes::default();
    let r = analyze_frame(&f, &Options::default(), &mut t).unwrap();
    let meta = RunMeta { run: "bench".into(), ..Default::default() };
    let n = 40;
    let dfs = best(n, || { std::hint::black_box(cells_df(&meta, &r).unwrap()); std::hint::black_box(grains_df(&meta, &r).unwrap()); });
    let all = best(n, || { std::hint::black_box(FramePages::encode(&meta, &r, true).unwrap()); });
    let an = best(n, || { std::hint::black_box(analyze_frame(&f, &Options::default(), &mut t).unwrap()); });
    eprintln!("per frame (CPU, best of 5): dataframes {:.1} us, encode total {:.1} us, analyze {:.1} us ({} contacts)", dfs * 1e6, all * 1e6, an * 1e6, f.contact_count());
}
