//! End to end with the real binaries: `sim record` → `cells info` (text and `--json`) →
//! `cells analyze` (tables and `--json` summary), and a killed recording analysed as far as
//! it is readable. Needs the workspace binaries: run as `cargo test --release --workspace`.

use std::path::PathBuf;
use std::process::{Command, Stdio};

/// A workspace binary next to this test's own target directory.
fn bin(name: &str) -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().and_then(|d| d.parent()).unwrap(); // target/<profile>/deps/.. 
    let p = dir.join(name);
    assert!(p.exists(), "{} not built: run `cargo test --release --workspace`", p.display());
    p
}

fn fixture_config() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny_fixture.toml")
}

#[test]
fn record_info_analyze_on_a_tiny_run() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run.mcap");
    let out = Command::new(bin("sim"))
        .args(["record", "--preset", "tiny", "--sides", "5", "--mu", "0.1", "--seed", "3", "--config"])
        .arg(fixture_config())
        .arg("--out")
        .arg(&run)
        .output()
        .unwrap();
    assert!(out.status.success(), "sim: {}", String::from_utf8_lossy(&out.stderr));

    let out = Command::new(bin("cells")).args(["info", "--json"]).arg(&run).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let info: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(info["run"]["sides"], 5);
    assert_eq!(info["run"]["seed"], 3);
    assert_eq!(info["run"]["friction"], 0.1);
    assert_eq!(info["finished"], true);
    assert!(info["run"]["config_toml"].as_str().unwrap().contains("[material]"));
    let frames = info["channels"].as_array().unwrap().iter().find(|c| c["topic"] == "/contacts").unwrap()["messages"]
        .as_u64()
        .unwrap();
    assert!(frames >= 30, "{frames} frames");
    let text = Command::new(bin("cells")).arg("info").arg(&run).output().unwrap();
    assert!(String::from_utf8_lossy(&text.stdout).contains("quadron.Particles"));

    let tables = dir.path().join("tables");
    let out = Command::new(bin("cells")).args(["analyze", "--json", "--out"]).arg(&tables).arg(&run).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).expect("summary JSON on stdout");
    assert_eq!(summary["runs"][0]["frames"], frames);
    for t in ["cells.parquet", "frames.parquet", "grains.parquet", "summary.json"] {
        assert!(tables.join(t).metadata().unwrap().len() > 0, "{t}");
    }
}

#[test]
fn a_killed_recording_is_analysed_as_far_as_it_is_readable() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("killed.mcap");
    let mut child = Command::new(bin("sim"))
        .args(["record", "--preset", "tiny", "--sides", "6", "--config"])
        .arg(fixture_config())
        .arg("--out")
        .arg(&run)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Let it record a few frames, then kill it without warning (SIGKILL: no clean finish).
    let t0 = std::time::Instant::now();
    while std::fs::metadata(&run).map(|m| m.len()).unwrap_or(0) < 60_000 && t0.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    child.kill().unwrap();
    child.wait().unwrap();

    let out = Command::new(bin("cells")).args(["info", "--json"]).arg(&run).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let info: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(info["finished"], false);
    assert!(!info["damage"].as_array().unwrap().is_empty());

    let tables = dir.path().join("tables");
    let out = Command::new(bin("cells")).args(["analyze", "--json", "--out"]).arg(&tables).arg(&run).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("truncated"), "the damage must be reported: {err}");
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(summary["runs"][0]["frames"].as_u64().unwrap() >= 1);
}
