//! Frames decoded in parallel: [`FrameChunks`] walks a recording and hands out its chunks still
//! compressed ([`ChunkJob`]), any thread opens one ([`ChunkJob::decode`]: decompress, check the
//! CRC, decode the protobuf messages), and a [`FrameAssembler`](super::FrameAssembler) puts the
//! decoded chunks back together into frames, in file order.
//!
//! Decompressing and decoding is most of the cost of reading a frame (zstd ≈ 1 GB/s), so a
//! single reader thread caps a parallel analysis; the walk itself only parses chunk headers and
//! the message indexes after each chunk. It opens a chunk itself only where those indexes name a
//! channel not yet registered (the first chunk, which holds the channel records, in files of our
//! writer) or are missing; channel records are thereby registered in file order, as in the
//! sequential [`Messages`](super::Messages). Damage found by the walk (truncation, broken
//! framing, an unreadable chunk header) comes out as a job of its own, in place, so the
//! assembled stream reports everything in the order the sequential reader does.

use super::damage::{Damage, DamageKind};
use super::reader::{decode, Record};
use super::scan::{decompress, message_header, next_record, RawChunk, Scanner};
use crate::error::Error;
use crate::record::{Topic, TopicSet};

/// The walk over a recording's analysis chunks; yields [`ChunkJob`]s in file order.
pub struct FrameChunks<'a> {
    scan: Scanner<'a>,
    /// Damages of the walk already handed out as jobs.
    reported: usize,
}

/// One piece of a recording to decode, independent of the others (`Send`: borrows the
/// memory-mapped file only).
pub struct ChunkJob<'a>(Job<'a>);

enum Job<'a> {
    /// A compressed chunk.
    Raw(RawChunk<'a>),
    /// The wanted messages of a chunk the walk opened itself: topic, log time, payload.
    Messages(Vec<(Topic, u64, Vec<u8>)>),
    /// Damage found by the walk.
    Damage(Damage),
}

/// A decoded [`ChunkJob`], for [`FrameAssembler::feed`](super::FrameAssembler::feed).
#[derive(Default)]
pub struct DecodedChunk {
    /// The chunk's wanted messages, decoded, in order.
    pub(crate) records: Vec<Record>,
    /// The message that failed to decode (the stream ends there).
    pub(crate) error: Option<Error>,
    /// The chunk is lost (its `last_good_time_ns` is set by the assembler).
    pub(crate) damage: Option<Damage>,
    /// Largest log time of the wanted messages (the failing one included) [ns].
    pub(crate) last_time: u64,
}

/// Per-thread state for [`ChunkJob::decode`]: a zstd context and the decompression buffer,
/// reused from chunk to chunk.
#[derive(Default)]
pub struct ChunkDecoder {
    zstd: Option<zstd::bulk::Decompressor<'static>>,
    buf: Vec<u8>,
}

impl<'a> FrameChunks<'a> {
    /// A walk over `data` (a whole file, magic checked) for `/particles`, `/contacts`, `/walls`.
    pub(crate) fn new(data: &'a [u8]) -> FrameChunks<'a> {
        let mut scan = Scanner::new(data, TopicSet::of(&[Topic::Particles, Topic::Contacts, Topic::Walls]));
        scan.defer = true;
        FrameChunks { scan, reported: 0 }
    }

    /// Whether a `/contacts` channel has been registered so far.
    pub fn contacts_registered(&self) -> bool {
        self.scan.channels.values().any(|c| c.topic == Some(Topic::Contacts))
    }
}

impl<'a> Iterator for FrameChunks<'a> {
    type Item = ChunkJob<'a>;

    fn next(&mut self) -> Option<ChunkJob<'a>> {
        loop {
            if let Some(d) = self.scan.damages.get(self.reported) {
                self.reported += 1;
                return Some(ChunkJob(Job::Damage(d.clone())));
            }
            if let Some(raw) = self.scan.deferred.take() {
                return Some(ChunkJob(Job::Raw(raw)));
            }
            let mut msgs = Vec::new();
            while let Some((topic, log_time, start, end)) = self.scan.next_buffered() {
                msgs.push((topic, log_time, self.scan.buffered()[start..end].to_vec()));
            }
            if !msgs.is_empty() {
                return Some(ChunkJob(Job::Messages(msgs)));
            }
            if !self.scan.advance() && self.reported == self.scan.damages.len() {
                return None;
            }
        }
    }
}

/// Decode messages in order until one fails.
fn decode_all<'m>(msgs: impl Iterator<Item = (Topic, u64, &'m [u8])>) -> DecodedChunk {
    let mut out = DecodedChunk::default();
    for (topic, log_time, data) in msgs {
        out.last_time = out.last_time.max(log_time);
        match decode(topic, log_time, data) {
            Ok(r) => out.records.push(r),
            Err(e) => {
                out.error = Some(e);
                break;
            }
        }
    }
    out
}

impl ChunkJob<'_> {
    /// Decompress, check and decode the job (on any thread).
    pub fn decode(self, dec: &mut ChunkDecoder) -> DecodedChunk {
        match self.0 {
            Job::Damage(d) => DecodedChunk { damage: Some(d), ..Default::default() },
            Job::Messages(msgs) => decode_all(msgs.iter().map(|(t, lt, d)| (*t, *lt, &d[..]))),
            Job::Raw(raw) => {
                if let Err(detail) = decompress(&raw.compression, raw.records, raw.uncompressed_size, raw.crc, &mut dec.buf, &mut dec.zstd) {
                    let damage = Damage {
                        kind: DamageKind::CorruptChunk,
                        offset: raw.offset as u64,
                        file_len: raw.file_len as u64,
                        last_good_time_ns: 0,
                        lost_time_ns: raw.lost,
                        resumed: true,
                        detail,
                    };
                    return DecodedChunk { damage: Some(damage), ..Default::default() };
                }
                let buf = &dec.buf;
                let mut pos = 0;
                let msgs = std::iter::from_fn(|| {
                    while let Some((opcode, start, end)) = next_record(buf, &mut pos) {
                        if opcode != mcap::records::op::MESSAGE {
                            continue; // channel records: the walk registered every channel used here
                        }
                        let Some((channel, log_time)) = message_header(&buf[start..end]) else { continue };
                        if let Some(&topic) = raw.channels.get(&channel) {
                            return Some((topic, log_time, &buf[start + 22..end]));
                        }
                    }
                    None
                });
                decode_all(msgs)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_send<T: Send>() {}

    #[test]
    fn jobs_and_results_cross_threads() {
        assert_send::<ChunkJob<'static>>();
        assert_send::<DecodedChunk>();
        assert_send::<ChunkDecoder>();
    }
}
