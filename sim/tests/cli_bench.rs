//! The real `sim` binary: `sim bench`, one timed world and the comparison of thread counts.

use std::process::{Command, Output};

fn sim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sim")).args(args).output().expect("run sim")
}

/// A small pile as a scene file in `dir`: rows of 10 grains of r = 2.5 mm, 4.9 mm apart (a
/// little overlapping), each row 4.2 mm above the last and shifted by half a spacing, the
/// first pressed into the floor; 150 grains. `sim bench` relaxes it before timing.
fn small_pile(dir: &std::path::Path) -> std::path::PathBuf {
    let lines: Vec<String> = (0..150)
        .map(|k| {
            let (row, col) = (k / 10, k % 10);
            let x = -0.025 + 0.0049 * col as f64 + 0.00245 * (row % 2) as f64;
            let y = 0.0021 + 0.0042 * row as f64;
            format!("{x} {y} 0.0025 {}", 0.1 * k as f64)
        })
        .collect();
    let p = dir.join("pile.txt");
    std::fs::write(&p, lines.join("\n")).unwrap();
    p
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("one JSON object on stdout")
}

#[test]
fn one_thread_count_reports_one_timed_world() {
    let dir = tempfile::tempdir().unwrap();
    let scene = small_pile(dir.path());
    let v = json(&sim(&["bench", "--scene", scene.to_str().unwrap(), "--sides", "6", "--steps", "50", "--json"]));
    assert_eq!((v["grains"].as_u64(), v["steps"].as_u64(), v["threads"].as_u64()), (Some(150), Some(50), Some(1)));
    let rate = v["particle_steps_per_s"].as_f64().unwrap();
    let seconds = v["seconds"].as_f64().unwrap();
    assert!((rate * seconds - 150.0 * 50.0).abs() < 1e-6 * rate * seconds, "{v}");
    assert!(v["contacts"].as_u64().unwrap() >= 10, "at least the bottom row rests on the floor: {v}");
}

#[test]
fn thread_counts_are_compared_round_by_round() {
    let dir = tempfile::tempdir().unwrap();
    let scene = small_pile(dir.path());
    let o = sim(&["bench", "--scene", scene.to_str().unwrap(), "--sides", "6", "--steps", "40", "--threads", "1,2", "--rounds", "3", "--json"]);
    let v = json(&o);
    assert_eq!((v["grains"].as_u64(), v["steps"].as_u64(), v["rounds"].as_u64()), (Some(150), Some(40), Some(3)));
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.iter().map(|r| r["threads"].as_u64().unwrap()).collect::<Vec<_>>(), vec![1, 2]);
    for r in runs {
        let seconds: Vec<f64> = r["seconds"].as_array().unwrap().iter().map(|s| s.as_f64().unwrap()).collect();
        assert_eq!(seconds.len(), 3);
        let mut sorted = seconds.clone();
        sorted.sort_by(f64::total_cmp);
        assert_eq!(r["median_seconds"].as_f64().unwrap(), sorted[1]);
        let rate = r["particle_steps_per_s"].as_f64().unwrap();
        assert!((rate * sorted[1] - 150.0 * 40.0).abs() < 1e-6 * 150.0 * 40.0, "{r}");
    }
    // the ratio is to the first count's median, and the same steps end in the same contacts
    assert_eq!(runs[0]["ratio"].as_f64(), Some(1.0));
    let (m0, m1) = (runs[0]["median_seconds"].as_f64().unwrap(), runs[1]["median_seconds"].as_f64().unwrap());
    assert!((runs[1]["ratio"].as_f64().unwrap() - m0 / m1).abs() < 1e-12);
    assert_eq!(runs[0]["contacts"], runs[1]["contacts"]);
    // the text report has a row per count
    let o = sim(&["bench", "--scene", scene.to_str().unwrap(), "--sides", "6", "--steps", "10", "--threads", "1,2", "--rounds", "1"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("ratio to 1 thread(s)") && text.lines().count() == 5, "{text}");
}

#[test]
fn zero_threads_or_rounds_are_rejected() {
    for extra in [["--threads", "1,0"], ["--rounds", "0"]] {
        let mut args = vec!["bench", "--scene", "nowhere.txt", "--sides", "6"];
        args.extend(extra);
        let o = sim(&args);
        assert!(!o.status.success());
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains("must be at least 1"), "{e}");
    }
}
