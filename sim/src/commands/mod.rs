//! The subcommands of `sim`, each a `run(args)`.

pub mod bench;
pub mod campaign;
pub mod record;

use crate::cli::{Cli, Command};

/// Dispatch the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Record(args) => record::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Campaign(args) => campaign::run(args),
    }
}
