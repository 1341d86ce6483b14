//! Writer options: chunk compression and overwrite policy.

/// Chunk compression of a recording.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Compression {
    /// zstd (default): smaller than LZ4 and, at the default level, faster to read back.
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

/// The default zstd level, −1: zstd's fastest level that still looks for long matches.
///
/// A negative level stores the literals (the bytes no match covers) as they are instead of
/// Huffman-coding them. Most of a recording is f32 columns whose low mantissa bytes are noise,
/// so Huffman coding gains little on them and is most of the cost of reading them back: on the
/// 400-frame `cells bench` file, decoding a chunk (decompression and protobuf) takes 16 CPU ns
/// per contact at level −1 against 53 at level 3, and the whole analysis ≈ 12 % less CPU.
/// The price is size: recorded runs grow by 4–6 % (the six `quick` runs of `scripts/demo.sh`
/// +4.5 to +5.9 %, a `paper` run's chunks recompressed 41.7 → 43.2 MB), the synthetic bench
/// file by 11 % (83.0 → 91.9 MB). Level 3, the default before, is still a choice
/// ([`WriteOptions::zstd_level`]); `BENCHMARKS.md` has the figures. Any zstd reader reads
/// either: the level is not part of the format.
pub const DEFAULT_ZSTD_LEVEL: i32 = -1;

/// How a [`RecordWriter`](super::RecordWriter) writes its file.
#[derive(Clone, Debug)]
pub struct WriteOptions {
    /// Chunk compression (zstd by default).
    pub compression: Compression,
    /// Replace an existing file (otherwise creating over one is an error).
    pub overwrite: bool,
    /// zstd level, zstd's own scale: 1 … 22, or a negative "fast" level (see [`DEFAULT_ZSTD_LEVEL`]).
    pub zstd_level: i32,
}

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions {
            compression: Compression::Zstd,
            overwrite: false,
            zstd_level: DEFAULT_ZSTD_LEVEL,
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
