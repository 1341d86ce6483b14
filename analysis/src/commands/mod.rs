//! Subcommands of `cells`: one file each, `run(args)`.

pub mod analyze;
pub mod bench;
pub mod info;
pub mod stats;
pub mod plot;
