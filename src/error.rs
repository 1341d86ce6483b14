//! Errors of the record format.

use std::path::PathBuf;

/// Result alias of the quadron crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong writing or reading a quadron recording.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("I/O error on {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path} already exists (pass --force / overwrite to replace it)")]
    AlreadyExists { path: PathBuf },
    #[error("MCAP error: {0}")]
    Mcap(#[from] mcap::McapError),
    #[error("cannot decode {channel} message at t = {time_ns} ns: {source}")]
    Decode {
        channel: String,
        time_ns: u64,
        #[source]
        source: prost::DecodeError,
    },
    #[error("{channel}: schema version {found} is not supported (this build reads version {supported})")]
    UnknownSchemaVersion {
        channel: String,
        found: u32,
        supported: u32,
    },
    #[error("{path} is not an MCAP file ({reason})")]
    NotMcap { path: PathBuf, reason: String },
    #[error("{path} has no {channel} channel: {hint}")]
    MissingChannel {
        path: PathBuf,
        channel: String,
        hint: String,
    },
    #[error("{channel} message is inconsistent: {reason}")]
    Inconsistent { channel: String, reason: String },
}

/// The messages of an error and its causes, outermost first, leaving out a cause whose text
/// its parent's message (the cause just above it) already holds: the messages here and in the
/// binaries spell out their sources, which printing the whole chain would repeat. For the
/// binaries' error output.
pub fn distinct_causes(e: &(dyn std::error::Error + 'static)) -> Vec<String> {
    let mut parent = e.to_string();
    let mut out = vec![parent.clone()];
    let mut cause = e.source();
    while let Some(c) = cause {
        let text = c.to_string();
        if !parent.contains(&text) {
            out.push(text.clone());
        }
        parent = text;
        cause = c.source();
    }
    out
}
