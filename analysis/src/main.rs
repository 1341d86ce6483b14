//! `cells` — the cell analysis CLI. Data on stdout, logs on stderr; exit code 1 on error.

use clap::Parser;
use quadron_analysis::cli::{Cli, Command};
use quadron_analysis::commands;

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    if matches!(cli.command, Command::Analyze(_) | Command::Bench(_)) {
        quadron_analysis::heap::keep_freed_memory();
    }
    let r = match &cli.command {
        Command::Analyze(a) => commands::analyze::run(a),
        Command::Info(a) => commands::info::run(a),
        Command::Bench(a) => commands::bench::run(a),
        Command::Stats(a) => commands::stats::run(a),
        Command::Plot(a) => commands::plot::run(a),
    };
    match r {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("cells: error: {}", quadron_analysis::error::chain_message(&*e));
            std::process::ExitCode::FAILURE
        }
    }
}
