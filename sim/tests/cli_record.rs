//! The real `sim` binary: config errors, the output-file policy and `--dry-run`.

use std::process::{Command, Output};

fn sim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sim")).args(args).output().expect("run sim")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn bad_config_file_fails_naming_the_field_and_range() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("bad.toml");
    std::fs::write(&cfg, "[time]\ndt = 1.0\n").unwrap();
    let out = dir.path().join("run.mcap");
    let o = sim(&["record", "--out", out.to_str().unwrap(), "--preset", "tiny", "--config", cfg.to_str().unwrap()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("`time.dt`") && e.contains("stability bound"), "{e}");
    assert!(!out.exists(), "nothing may run (or be created) for an invalid config");
}

#[test]
fn bad_flag_value_fails_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run.mcap");
    let o = sim(&["record", "--out", out.to_str().unwrap(), "--preset", "tiny", "--sides", "2", "--mu", "-1"]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("`grains.sides`") && e.contains("3 ..="), "{e}");
    assert!(e.contains("`material.friction`"), "{e}");
}

#[test]
fn unknown_key_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("typo.toml");
    std::fs::write(&cfg, "[shear]\ntop_speed = 0.01\n").unwrap();
    let o = sim(&["record", "--out", "x.mcap", "--config", cfg.to_str().unwrap(), "--dry-run"]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("unknown field `top_speed`"), "{e}");
}

#[test]
fn existing_output_is_refused_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run.mcap");
    std::fs::write(&out, b"precious").unwrap();
    let o = sim(&["record", "--out", out.to_str().unwrap(), "--preset", "tiny"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("already exists"), "{}", stderr(&o));
    assert_eq!(std::fs::read(&out).unwrap(), b"precious");
}

#[test]
fn dry_run_prints_the_effective_config_with_overrides() {
    let o = sim(&["record", "--out", "x.mcap", "--preset", "quick", "--sides", "13", "--mu", "0.1", "--seed", "42", "--particles", "550", "--dry-run"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let cfg = quadron_sim::config::SimConfig::from_toml(&text).unwrap();
    assert_eq!((cfg.grains.sides, cfg.material.friction, cfg.seed, cfg.grains.count), (13, 0.1, 42, 550));
    let quick = quadron_sim::config::Preset::Quick.config();
    assert_eq!(cfg.material.youngs_modulus, quick.material.youngs_modulus);
}

#[test]
fn config_file_then_flags() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("run.toml");
    std::fs::write(&cfg, "seed = 5\n[grains]\nsides = 5\ncount = 70\n").unwrap();
    let o = sim(&["record", "--out", "x.mcap", "--preset", "tiny", "--config", cfg.to_str().unwrap(), "--seed", "6", "--dry-run"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let c = quadron_sim::config::SimConfig::from_toml(&String::from_utf8(o.stdout).unwrap()).unwrap();
    assert_eq!((c.seed, c.grains.sides, c.grains.count), (6, 5, 70));
}

/// Interrupt a `tiny` run with `signal` after 1.5 s: it stops, says so, and finishes the file.
fn signal_stops_the_run_and_finishes_the_file(signal: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("int.mcap");
    let child = Command::new(env!("CARGO_BIN_EXE_sim"))
        .args(["record", "--out", out.to_str().unwrap(), "--preset", "tiny"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let killed = Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    let e = stderr(&o);
    assert!(!o.status.success(), "{signal}: an interrupted run exits non-zero: {e}");
    assert!(e.contains("interrupted") && e.contains("was finished"), "{signal}: {e}");
    let reader = quadron::load::RecordReader::open(&out).expect("finished file opens");
    assert_eq!(reader.run().writer, "sim");
    let mut frames = reader.frames().unwrap();
    assert!(frames.by_ref().count() >= 1);
    assert!(frames.damage().is_empty(), "{signal}: the file was finished, not cut: {:?}", frames.damage());
    assert!(reader.stats().count() >= 1);
}

#[test]
fn ctrl_c_stops_the_run_and_finishes_the_file() {
    signal_stops_the_run_and_finishes_the_file("-INT");
}

/// Slurm sends SIGTERM on `scancel` and at the time limit (then SIGKILL after KillWait).
#[test]
fn sigterm_stops_the_run_and_finishes_the_file() {
    signal_stops_the_run_and_finishes_the_file("-TERM");
}

#[test]
fn record_command_runs_twice_in_one_process() {
    // The Ctrl-C handler can be installed once per process; a second run must reuse it.
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("cap.toml");
    std::fs::write(&cfg, "[deposit]\nmax_steps = 20\n").unwrap();
    for k in 0..2 {
        let args = quadron_sim::cli::RecordArgs {
            out: dir.path().join(format!("r{k}.mcap")),
            config: Some(cfg.clone()),
            preset: quadron_sim::config::Preset::Tiny,
            sides: None,
            mu: None,
            seed: None,
            particles: None,
            threads: 1,
            force: false,
            dry_run: false,
        };
        let err = quadron_sim::commands::record::run(args).unwrap_err();
        let text = format!("{err:#}");
        assert!(text.contains("deposit.max_steps"), "run {k}: {text}");
    }
}
