//! `sim campaign`: the local runner skips finished runs and redoes a killed one; the Slurm
//! script maps array index K to the same run as the local runner; and, where a Slurm is up
//! (`QUADRON_SLURM=1`, started by `.ci/run`), a two-task `tiny` array really runs.

use std::path::Path;
use std::process::Command;

use quadron::load::RecordReader;
use quadron_sim::campaign::{run_is_complete, Manifest};

fn sim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sim"))
}

fn grid_args(dir: &Path) -> Vec<String> {
    ["campaign", "--preset", "tiny", "--sides", "6", "--mu", "0.1,1", "--replicates", "1", "--seed", "9", "--out"]
        .iter()
        .map(|s| s.to_string())
        .chain([dir.display().to_string()])
        .collect()
}

fn seed_of(path: &Path) -> u64 {
    RecordReader::open(path).unwrap().run().seed
}

#[test]
fn local_campaign_skips_finished_runs_and_redoes_a_killed_one() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = sim().args(grid_args(d)).args(["--jobs", "2", "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["done"], serde_json::json!([0, 1]));
    let m = Manifest::read(d).unwrap();
    for p in &m.runs {
        let f = d.join(&p.file);
        assert!(run_is_complete(&f), "{}", p.file);
        assert_eq!(seed_of(&f), p.seed, "the recorded seed is the manifest's");
    }
    assert_ne!(m.runs[0].seed, m.runs[1].seed);

    // Rerun: everything is complete.
    let out = sim().args(grid_args(d)).args(["--json"]).output().unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["skipped"], serde_json::json!([0, 1]));
    assert_eq!(v["done"], serde_json::json!([]));

    // "Kill" run 1: cut its file in half, as a killed writer leaves it.
    let f1 = d.join(&m.runs[1].file);
    let bytes = std::fs::read(&f1).unwrap();
    std::fs::write(&f1, &bytes[..bytes.len() / 2]).unwrap();
    assert!(!run_is_complete(&f1));
    let out = sim().args(grid_args(d)).args(["--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["skipped"], serde_json::json!([0]));
    assert_eq!(v["done"], serde_json::json!([1]));
    assert!(run_is_complete(&f1));
    // Same config + seed: the redone run's analysis channels equal the first attempt's.
    let a = RecordReader::open(&f1).unwrap();
    let frames: Vec<_> = a.frames().unwrap().map(|f| f.unwrap()).collect();
    let cut = d.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let b = RecordReader::open(&cut).unwrap();
    let partial: Vec<_> = b.frames().unwrap().filter_map(|f| f.ok()).collect();
    assert!(!partial.is_empty());
    assert_eq!(&frames[..partial.len()], &partial[..]);
}

#[test]
fn a_different_grid_in_the_same_directory_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = sim().args(grid_args(d)).arg("--slurm").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out = sim().args(["campaign", "--preset", "tiny", "--sides", "5", "--mu", "0.1", "--replicates", "1", "--slurm", "--out"]).arg(d).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("different campaign"));
    let out = sim().args(["campaign", "--task", "7", "--out"]).arg(d).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("outside the campaign"));
    let out = sim().args(["campaign", "--sides", "2", "--slurm", "--out"]).arg(d.join("x")).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--sides"));
}

/// The script's array covers every manifest index, and its task command is the local
/// runner's entry point: running it for K = 1 records exactly manifest run 1.
#[test]
fn slurm_script_maps_array_index_to_the_local_runners_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = sim().args(grid_args(d)).arg("--slurm").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let script_path = String::from_utf8(out.stdout).unwrap().trim().to_string();
    let script = std::fs::read_to_string(&script_path).unwrap();
    let m = Manifest::read(d).unwrap();
    assert!(script.contains(&format!("#SBATCH --array=0-{}", m.runs.len() - 1)), "{script}");
    assert!(script.contains("campaign --out") && script.contains("--task \"$SLURM_ARRAY_TASK_ID\""), "{script}");
    let st = Command::new("bash").arg(&script_path).env("SLURM_ARRAY_TASK_ID", "1").status().unwrap();
    assert!(st.success());
    let f = d.join(&m.runs[1].file);
    assert!(run_is_complete(&f));
    let run = RecordReader::open(&f).unwrap().run().clone();
    assert_eq!(run.seed, m.runs[1].seed);
    assert_eq!(run.friction, m.runs[1].mu);
    assert_eq!(run.sides, m.runs[1].sides);
    assert!(!d.join(&m.runs[0].file).exists(), "task 1 must run point 1 only");
}

#[test]
fn real_slurm_runs_a_two_task_tiny_array() {
    if std::env::var("QUADRON_SLURM").as_deref() != Ok("1") {
        assert!(std::env::var_os("CI").is_none(), "CI must start Slurm and set QUADRON_SLURM=1 (see .ci/run)");
        eprintln!("skipped: no Slurm (set QUADRON_SLURM=1 after .ci/slurm-up)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = sim().args(grid_args(d)).arg("--slurm").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let script_path = String::from_utf8(out.stdout).unwrap().trim().to_string();
    let out = Command::new("timeout").args(["300", "sbatch", "--wait"]).arg(&script_path).output().unwrap();
    assert!(out.status.success(), "sbatch: {}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    let m = Manifest::read(d).unwrap();
    for p in &m.runs {
        let f = d.join(&p.file);
        assert!(run_is_complete(&f), "array task {} did not complete {}", p.index, p.file);
        assert_eq!(seed_of(&f), p.seed);
    }
}
