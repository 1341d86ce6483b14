//! Errors of the analysis library.

/// Result alias of the analysis library.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// What can go wrong analysing a frame or writing the tables.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A packed column has the wrong length.
    #[error("frame {frame}: {channel}.{column} has {len} entries, expected {expected}")]
    ColumnLength {
        frame: u64,
        channel: &'static str,
        column: &'static str,
        len: usize,
        expected: usize,
    },
    /// A contact refers to a grain id that is not in `/particles`.
    #[error("frame {frame}: contact {contact} refers to grain id {id}, which is not in /particles")]
    UnknownGrain { frame: u64, contact: usize, id: u32 },
    /// A wall id appears as `i` (walls are always `j`).
    #[error("frame {frame}: contact {contact} has a wall id as i (walls are always j)")]
    WallAsI { frame: u64, contact: usize },
    /// A grain in contact with itself.
    #[error("frame {frame}: contact {contact} joins grain {id} to itself")]
    SelfContact { frame: u64, contact: usize, id: u32 },
    /// Grain ids that are not unique.
    #[error("frame {frame}: grain id {id} appears more than once in /particles")]
    DuplicateGrain { frame: u64, id: u32 },
    /// The /particles and /contacts messages of a frame disagree.
    #[error("frame mismatch: /particles is frame {particles} (t = {tp} s), /contacts frame {contacts} (t = {tc} s)")]
    FrameMismatch { particles: u64, contacts: u64, tp: f64, tc: f64 },
    /// Non-finite positions or forces.
    #[error("frame {frame}: non-finite value in {channel}.{column} at row {row}")]
    NonFinite { frame: u64, channel: &'static str, column: &'static str, row: usize },
    /// Polars failed (building or writing a table).
    #[error("table {table}: {source}")]
    Polars {
        table: &'static str,
        #[source]
        source: polars::error::PolarsError,
    },
    /// I/O on an output file.
    #[error("I/O error on {path}: {source}")]
    Io {
        path: std::path::PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A table whose rows could not all be written (the error was reported with the run that
    /// met it); the table in place was left as it was.
    #[error("{path} was not replaced: a write to it failed (see the run's error); the previous file is left as it was")]
    Incomplete { path: std::path::PathBuf },
    /// Anything the record reader reports.
    #[error(transparent)]
    Record(#[from] quadron::Error),
}

/// An error and its causes, outermost first, joined by ": ", without a cause whose text its
/// parent's message already holds ([`quadron::error::distinct_causes`]; `{:#}` would print
/// such a source a second time).
pub fn chain_message(e: &(dyn std::error::Error + 'static)) -> String {
    quadron::error::distinct_causes(e).join(": ")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Regression: `cells analyze missing.mcap` printed the OS error twice ("…: No such file or
    /// directory (os error 2): No such file or directory (os error 2)").
    #[test]
    fn regression_a_cause_spelled_out_by_its_parent_is_printed_once() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "No such file or directory (os error 2)");
        let e = anyhow::Error::new(Error::Io { path: "x.parquet".into(), source: io }).context("cannot open x.parquet");
        assert_eq!(chain_message(&*e), "cannot open x.parquet: I/O error on x.parquet: No such file or directory (os error 2)");
        let plain = anyhow::anyhow!("inner").context("outer");
        assert_eq!(chain_message(&*plain), "outer: inner");
    }
}
