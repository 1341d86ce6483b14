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
    /// Anything the record reader reports.
    #[error(transparent)]
    Record(#[from] quadron::Error),
}
