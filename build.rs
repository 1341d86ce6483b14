//! Compiles `schemas/quadron/*.proto` (the single source of truth for the record format) into
//! Rust types with `prost-build`, using `protox` so no system `protoc` is needed. The encoded
//! `FileDescriptorSet` is also written to `OUT_DIR` and embedded in every MCAP file we write.

use std::path::PathBuf;

const PROTOS: &[&str] = &[
    "quadron/common.proto",
    "quadron/run.proto",
    "quadron/particles.proto",
    "quadron/contacts.proto",
    "quadron/walls.proto",
    "quadron/stats.proto",
];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("cargo:rerun-if-changed=schemas");
    let out = PathBuf::from(std::env::var("OUT_DIR")?);

    let fds = protox::compile(PROTOS, ["schemas"])?;
    let bytes = prost::Message::encode_to_vec(&fds);
    std::fs::write(out.join("quadron_fds.bin"), &bytes)?;
    prost_build::Config::new().compile_fds(fds)?;

    // Code version: the short git hash of HEAD, with "-dirty" when tracked files differ from
    // it, if the build runs inside a git checkout or worktree (empty otherwise, e.g. from a
    // crate tarball). `--no-optional-locks` keeps git from refreshing the index, which would
    // make the index look changed and this script rerun at every build.
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .arg("--no-optional-locks")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let mut version = git(&["rev-parse", "--short=10", "HEAD"]).unwrap_or_default();
    if !version.is_empty() && git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty()) {
        version.push_str("-dirty");
    }
    println!("cargo:rustc-env=QUADRON_GIT_HASH={version}");
    // Rerun when HEAD moves (checkout), its branch gets a commit (the loose ref, or the packed
    // refs) or the index changes (staging, commit). The paths come from git itself, so they are
    // right in a worktree too, where `.git` is a file; only existing files are named (Cargo
    // reruns a script at every build for a path that does not exist).
    let mut watch = vec!["HEAD".to_string(), "index".to_string(), "packed-refs".to_string()];
    watch.extend(git(&["symbolic-ref", "-q", "HEAD"]));
    for name in watch {
        if let Some(path) = git(&["rev-parse", "--git-path", &name]) {
            if std::path::Path::new(&path).exists() {
                println!("cargo:rerun-if-changed={path}");
            }
        }
    }
    Ok(())
}
