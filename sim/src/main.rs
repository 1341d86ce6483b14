//! `sim`: the soft-contact polygon DEM of the paper's appendix driving its biaxial protocol.
//! See `sim --help`, `sim record --help` and `sim bench --help`.

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = quadron_sim::cli::Cli::parse();
    match quadron_sim::commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // The anyhow chain, outermost first, without a backtrace; a cause that its parent's
            // message already spells out is not repeated.
            let causes = quadron::error::distinct_causes(&*e);
            eprintln!("error: {}", causes[0]);
            for text in &causes[1..] {
                eprintln!("  caused by: {text}");
            }
            ExitCode::FAILURE
        }
    }
}
