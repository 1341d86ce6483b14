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

    // Code version: crate version + short git hash when the build runs inside a checkout.
    let hash = std::process::Command::new("git")
        .args(["rev-parse", "--short=10", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_default();
    println!("cargo:rustc-env=QUADRON_GIT_HASH={hash}");
    if let Ok(head) = std::fs::read_to_string(".git/HEAD") {
        println!("cargo:rerun-if-changed=.git/HEAD");
        if let Some(r) = head.strip_prefix("ref: ") {
            println!("cargo:rerun-if-changed=.git/{}", r.trim());
        }
    }
    Ok(())
}
