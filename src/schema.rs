//! The channel schemas, generated at build time from `schemas/quadron/*.proto` (the single
//! source of truth) by `prost-build` via `protox`.
//!
//! Every message carries `schema_version`; [`SCHEMA_VERSION`] is the one this build writes and
//! the only one it reads.

#![allow(missing_docs, clippy::all)]

include!(concat!(env!("OUT_DIR"), "/quadron.rs"));

/// Schema version written by this build (`quadron.SchemaVersion.SCHEMA_VERSION_CURRENT`).
pub const SCHEMA_VERSION: u32 = SchemaVersion::Current as u32;

/// The encoded `google.protobuf.FileDescriptorSet` of all quadron schemas, exactly as compiled
/// from `schemas/`. It is stored as the schema data of every quadron channel.
pub const FILE_DESCRIPTOR_SET: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/quadron_fds.bin"));

/// Fully qualified protobuf message names, used as MCAP schema names.
pub mod names {
    pub const RUN: &str = "quadron.Run";
    pub const PARTICLES: &str = "quadron.Particles";
    pub const CONTACTS: &str = "quadron.Contacts";
    pub const WALLS: &str = "quadron.Walls";
    pub const STATS: &str = "quadron.Stats";
    pub const SCENE: &str = "foxglove.SceneUpdate";
}
