//! `cells info` on a written file: text and `--json` (the JSON is decoded and checked).

use std::process::Command;

use quadron::model::synthetic::synthetic_frame;
use quadron::record::{RecordWriter, WriteOptions};
use quadron::{Run, SCHEMA_VERSION};

fn write(path: &std::path::Path, frames: u64) {
    let mut w = RecordWriter::create(path, WriteOptions::default()).unwrap();
    w.write_run(&Run {
        schema_version: SCHEMA_VERSION,
        code_version: quadron::record::code_version(),
        writer: "info test".into(),
        config_toml: "seed = 5\n".into(),
        seed: 5,
        sides: 6,
        particle_count: 200,
        ..Default::default()
    })
    .unwrap();
    for f in 0..frames {
        w.write_frame(&synthetic_frame(200, 480, f, 3)).unwrap();
    }
    w.finish().unwrap();
}

#[test]
fn info_prints_channels_counts_and_config_as_text_and_json() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    write(&path, 4);

    let out = Command::new(env!("CARGO_BIN_EXE_cells")).arg("info").arg(&path).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in ["/particles", "/contacts", "/walls", "quadron.Contacts", "seed = 5", "N = 6"] {
        assert!(text.contains(needle), "missing {needle:?} in:\n{text}");
    }

    let out = Command::new(env!("CARGO_BIN_EXE_cells")).args(["info", "--json"]).arg(&path).output().unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("valid JSON on stdout");
    assert_eq!(v["run"]["seed"], 5);
    assert_eq!(v["run"]["sides"], 6);
    assert_eq!(v["finished"], true);
    let ch = v["channels"].as_array().unwrap();
    let count = |t: &str| ch.iter().find(|c| c["topic"] == t).unwrap()["messages"].as_u64().unwrap();
    assert_eq!(count("/run"), 1);
    assert_eq!(count("/particles"), 4);
    assert_eq!(count("/contacts"), 4);
    assert_eq!(count("/walls"), 4);
    assert_eq!(count("/scene"), 0);
    for c in ch {
        if c["topic"] != "/scene" && c["messages"].as_u64().unwrap() > 0 {
            assert_eq!(c["schema_version"], SCHEMA_VERSION);
        }
    }
    assert!(v["damage"].as_array().unwrap().is_empty());
}

#[test]
fn info_on_a_truncated_file_reports_the_damage_and_exits_zero() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    write(&path, 8);
    let bytes = std::fs::read(&path).unwrap();
    let cut = dir.path().join("cut.mcap");
    // Half way is inside the data section (the summary at the end is a small part of 8 frames).
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_cells")).args(["info", "--json"]).arg(&cut).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["finished"], false);
    let damage = v["damage"].as_array().unwrap();
    assert!(damage.iter().any(|d| d.as_str().unwrap().contains("truncated")), "{damage:?}");
}

#[test]
fn info_on_a_missing_or_foreign_file_fails_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.mcap");
    let out = Command::new(env!("CARGO_BIN_EXE_cells")).arg("info").arg(&missing).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("nope.mcap"), "{err}");
    let junk = dir.path().join("junk.mcap");
    std::fs::write(&junk, b"not mcap at all").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_cells")).arg("info").arg(&junk).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("not an MCAP file"));
}
