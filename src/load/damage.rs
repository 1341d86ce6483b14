//! What a damaged (truncated or corrupt) recording lost.

use std::fmt;

/// Why part of a file could not be read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DamageKind {
    /// The file ends inside a record: the writer was killed or the copy was cut.
    Truncated,
    /// A chunk failed its CRC or did not decompress.
    CorruptChunk,
    /// A record's framing is invalid (garbage length or opcode): nothing after it is readable.
    BadRecord,
    /// A message inside a valid chunk did not decode.
    BadMessage,
}

/// One place where data was lost, with enough context for a user to judge the loss.
#[derive(Clone, Debug, PartialEq)]
pub struct Damage {
    pub kind: DamageKind,
    /// Byte offset of the damaged record in the file.
    pub offset: u64,
    /// File size \[bytes\].
    pub file_len: u64,
    /// Log time \[ns\] of the last message read intact before the damage (0 if none).
    pub last_good_time_ns: u64,
    /// Log-time range \[ns\] the damaged chunk covered, when its header was readable.
    pub lost_time_ns: Option<(u64, u64)>,
    /// Whether reading resumed after the damage (a corrupt chunk is skipped; a truncation or
    /// broken framing ends the file).
    pub resumed: bool,
    /// Details from the decoder.
    pub detail: String,
}

impl fmt::Display for Damage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self.kind {
            DamageKind::Truncated => "file is truncated",
            DamageKind::CorruptChunk => "corrupt chunk",
            DamageKind::BadRecord => "invalid record",
            DamageKind::BadMessage => "undecodable message",
        };
        write!(
            f,
            "{what} at byte {} of {}: data after t = {:.6} s",
            self.offset,
            self.file_len,
            self.last_good_time_ns as f64 * 1e-9
        )?;
        if let Some((a, b)) = self.lost_time_ns {
            write!(f, " (the lost chunk spans t = {:.6} .. {:.6} s)", a as f64 * 1e-9, b as f64 * 1e-9)?;
        }
        if self.resumed {
            write!(f, " was skipped; reading resumed after it")?;
        } else {
            write!(f, " is lost; everything before it was read")?;
        }
        if !self.detail.is_empty() {
            write!(f, " [{}]", self.detail)?;
        }
        Ok(())
    }
}
