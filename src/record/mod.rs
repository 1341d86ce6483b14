//! Writing a run to MCAP: [`RecordWriter`], its [`WriteOptions`] and the [`Topic`]s.

mod channels;
mod options;
mod writer;

pub use channels::{Topic, TopicSet};
pub use options::{Compression, WriteOptions, DEFAULT_ZSTD_LEVEL};
pub use writer::{code_version, RecordWriter};
