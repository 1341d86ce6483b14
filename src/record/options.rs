//! Writer options: chunk compression and overwrite policy.

/// Chunk compression of a recording.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Compression {
    /// zstd (default): best size, fast to read back.
    #[default]
    Zstd,
    /// LZ4: faster to write, larger files.
    Lz4,
    /// Uncompressed chunks.
    None,
}

impl Compression {
    /// The corresponding `mcap` compression, `None` for uncompressed chunks.
    pub fn to_mcap(self) -> Option<mcap::Compression> {
        match self {
            Compression::Zstd => Some(mcap::Compression::Zstd),
            Compression::Lz4 => Some(mcap::Compression::Lz4),
            Compression::None => None,
        }
    }

    /// The name [`Compression::parse`] reads: `zstd`, `lz4` or `none`.
    pub fn name(self) -> &'static str {
        match self {
            Compression::Zstd => "zstd",
            Compression::Lz4 => "lz4",
            Compression::None => "none",
        }
    }

    /// Parse `zstd`, `lz4` or `none`.
    pub fn parse(s: &str) -> Option<Compression> {
        match s.to_ascii_lowercase().as_str() {
            "zstd" => Some(Compression::Zstd),
            "lz4" => Some(Compression::Lz4),
            "none" => Some(Compression::None),
            _ => None,
        }
    }
}

/// How a [`RecordWriter`](super::RecordWriter) writes its file.
#[derive(Clone, Debug)]
pub struct WriteOptions {
    /// Chunk compression (zstd by default).
    pub compression: Compression,
    /// Replace an existing file (otherwise creating over one is an error).
    pub overwrite: bool,
    /// zstd level (3 by default: ~the speed of lz4's writer at zstd's ratio on our columns).
    pub zstd_level: u32,
}

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions {
            compression: Compression::Zstd,
            overwrite: false,
            zstd_level: 3,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back() {
        for c in [Compression::Zstd, Compression::Lz4, Compression::None] {
            assert_eq!(Compression::parse(c.name()), Some(c));
        }
    }
}
