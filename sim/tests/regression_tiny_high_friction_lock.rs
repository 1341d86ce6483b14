//! Regression: `tiny` runs at μ ≥ 1 locked in shear and stopped at the 5 % overlap limit.
//!
//! Until session 10 the `tiny` pile was 13 grains wide and 5 high with Y/P0 = 2.5e3; at high
//! friction the top wall's pressure rose to 7–11 × P0 and an overlap grew past the stability
//! limit (11 of 100 campaign runs at N = 5, 6, among them one of `QUADRON_DEMO_PRESET=tiny bash
//! scripts/demo.sh`). These are four of those runs (N, μ, seed as the campaign drew them); each
//! must now reach ε_max with every overlap below 3 % (1.1–2.3 % in session 10).

use std::process::Command;

fn run(sides: &str, mu: &str, seed: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run.mcap");
    let o = Command::new(env!("CARGO_BIN_EXE_sim"))
        .args(["record", "--preset", "tiny", "--sides", sides, "--mu", mu, "--seed", seed, "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "N = {sides}, μ = {mu}, seed {seed}:\n{err}");
    assert!(err.contains("ε = 0.1600"), "the shear reaches ε_max: {err}");
    // the largest overlap over the run, from /stats, against the 5 % limit
    let reader = quadron::load::RecordReader::open(&out).unwrap();
    let max_overlap = reader.stats().map(|s| s.unwrap().max_overlap).fold(0.0, f64::max);
    assert!(max_overlap < 0.03, "N = {sides}, μ = {mu}, seed {seed}: max overlap {max_overlap}");
}

#[test]
fn regression_demo_run_n5_mu10() {
    run("5", "10", "7837092354404766");
}

#[test]
fn regression_n6_mu10() {
    run("6", "10", "488348978658451");
}

#[test]
fn regression_n5_mu10() {
    run("5", "10", "4739244185649342");
}

#[test]
fn regression_n5_mu1() {
    run("5", "1", "8076051947580423");
}
