//! Interoperability with readers we did not write: the official Python `mcap` reader with
//! `mcap-protobuf-support` decodes every message of every channel, and
//! `foxglove-schemas-protobuf` parses `/scene`.
//!
//! Needs a Python with those packages: `.ci/run` makes a venv and sets `QUADRON_PYTHON`. Without
//! it the test is skipped locally, and fails under CI (`CI=true`).

mod common;

use common::{tmp, write_sample};
use quadron::record::Compression;

#[test]
fn python_mcap_decodes_every_message() {
    let Some(python) = std::env::var_os("QUADRON_PYTHON") else {
        assert!(std::env::var_os("CI").is_none(), "CI must set QUADRON_PYTHON (see .ci/run)");
        eprintln!("skipped: set QUADRON_PYTHON to a python with mcap, mcap-protobuf-support, foxglove-schemas-protobuf");
        return;
    };
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/interop/read_all.py");
    for compression in [Compression::Zstd, Compression::Lz4, Compression::None] {
        let (_d, path) = tmp("interop.mcap");
        let s = write_sample(&path, compression, 4, 120);
        let out = std::process::Command::new(&python).arg(script).arg(&path).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let counts = &v["counts"];
        assert_eq!(counts["/run"], 1);
        assert_eq!(counts["/particles"], s.frames.len());
        assert_eq!(counts["/contacts"], s.frames.len());
        assert_eq!(counts["/walls"], s.walls.len());
        assert_eq!(counts["/stats"], s.stats.len());
        assert_eq!(counts["/scene"], s.scenes);
        let checks = &v["checks"];
        let contacts: usize = s.frames.iter().map(|f| f.contact_count()).sum();
        assert_eq!(checks["contacts"], contacts);
        assert_eq!(checks["particles"], 120 * s.frames.len());
        assert_eq!(checks["scene_entities"], 3 * s.scenes);
        assert_eq!(checks["finite"], true);
        assert_eq!(checks["run_seed"], s.run.seed);
        assert_eq!(checks["schema_versions"], serde_json::json!([quadron::SCHEMA_VERSION]));
    }
}
