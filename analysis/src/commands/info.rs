//! `cells info FILE [--json]`: run config, channels with message counts and time range, schema
//! versions and bytes per channel. (Owned by the record-format work.)

use crate::cli::InfoArgs;

/// Print the summary of one recorded run.
pub fn run(args: &InfoArgs) -> anyhow::Result<()> {
    let _ = args;
    anyhow::bail!("cells info: not implemented yet")
}
