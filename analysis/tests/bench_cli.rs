//! `cells bench` run as the real binary: the JSON report, `--compression`, and the tables it
//! writes, which must not depend on how the recording's chunks were compressed.

use std::path::Path;
use std::process::Command;

fn bench(dir: &Path, compression: &str) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_cells"))
        .args(["bench", "--grains", "300", "--frames", "6", "--threads", "1", "--json", "--compression", compression])
        .arg("--dir")
        .arg(dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn bench_tables_are_the_same_whatever_the_chunk_compression() {
    let root = tempfile::tempdir().unwrap();
    let mut reports = Vec::new();
    for c in ["zstd", "lz4", "none"] {
        let dir = root.path().join(c);
        let r = bench(&dir, c);
        assert_eq!(r["compression"], c);
        assert_eq!(r["frames"], 6);
        assert!(r["contacts_per_frame"].as_f64().unwrap() > 300.0, "{r}");
        assert!(r["cells_per_frame"].as_f64().unwrap() > 100.0, "{r}");
        reports.push((dir, r));
    }
    // uncompressed chunks are the largest file
    let bytes = |i: usize| reports[i].1["mcap_bytes"].as_u64().unwrap();
    assert!(bytes(2) > bytes(0) && bytes(2) > bytes(1), "zstd {} lz4 {} none {}", bytes(0), bytes(1), bytes(2));
    for table in ["cells.parquet", "grains.parquet", "frames.parquet"] {
        let want = std::fs::read(reports[0].0.join("tables").join(table)).unwrap();
        for (dir, _) in &reports[1..] {
            let got = std::fs::read(dir.join("tables").join(table)).unwrap();
            assert!(got == want, "{table} differs between zstd and {}", dir.display());
        }
    }
}

/// `cells bench ARGS` must fail before writing anything; its stderr.
fn rejected(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_cells")).arg("bench").args(args).output().unwrap();
    assert!(!out.status.success(), "cells bench {args:?} succeeded");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn bench_rejects_an_unknown_compression() {
    let err = rejected(&["--frames", "1", "--compression", "brotli"]);
    assert!(err.contains("unknown compression `brotli`"), "{err}");
}

#[test]
fn bench_rounds_report_medians_and_the_range() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_cells"))
        .args(["bench", "--grains", "200", "--frames", "4", "--threads", "1", "--json", "--rounds", "3"])
        .arg("--dir")
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["rounds"], 3);
    let median = r["contacts_per_second"].as_f64().unwrap();
    let [lo, hi] = [0, 1].map(|k| r["contacts_per_second_range"][k].as_f64().unwrap());
    assert!(lo > 0.0 && lo <= median && median <= hi, "slowest {lo}, median {median}, fastest {hi}");
    let shares: f64 = r["stages"].as_array().unwrap().iter().map(|s| s[2].as_f64().unwrap()).sum();
    assert!((shares - 1.0).abs() < 1e-9, "stage shares sum to {shares}");
    // the split comes from rounds of their own, with the stage timers on
    assert!(r["contacts_per_second_timed"].as_f64().unwrap() > 0.0);
    // which copy of the multiversioned functions ran (quadron_analysis::cpu)
    assert_eq!(r["cpu"], quadron_analysis::cpu::level());
    assert!(r["stages"].as_array().unwrap().iter().all(|s| s[1].as_f64().unwrap() > 0.0), "every stage took time: {}", r["stages"]);
    // the tables of the last round are there
    assert!(dir.path().join("tables").join("cells.parquet").exists());
}

#[test]
fn bench_rejects_zero_rounds() {
    let err = rejected(&["--frames", "1", "--rounds", "0"]);
    assert!(err.contains("--rounds"), "{err}");
}
