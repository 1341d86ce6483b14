//! [`Scanner`]: walks an MCAP file record by record, decompresses only the chunks that hold
//! wanted channels (per the message indexes the writer puts after each chunk), checks every
//! chunk's CRC before decoding anything from it, and turns damage into [`Damage`] reports
//! instead of errors: a corrupt chunk is skipped, a truncation ends the walk.

use std::collections::HashMap;
use std::io::Read as _;

use mcap::records::{op, Record};

use super::damage::{Damage, DamageKind};
use crate::record::{Topic, TopicSet};

/// MCAP magic bytes at both ends of a file.
pub(crate) const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";
/// Largest decompressed chunk we accept (a larger size field means corruption).
const MAX_CHUNK: u64 = 1 << 31;

/// A message on a known channel, borrowed from the scanner's chunk buffer.
pub(crate) struct RawMessage<'b> {
    pub topic: Topic,
    pub log_time: u64,
    pub data: &'b [u8],
}

/// What a channel id maps to.
#[derive(Clone, Debug)]
pub(crate) struct ChannelInfo {
    pub topic_name: String,
    pub schema_name: String,
    /// Our topic, if the name and schema are ours.
    pub topic: Option<Topic>,
}

/// Per-channel tallies gathered while scanning (for `cells info`).
#[derive(Clone, Debug, Default)]
pub(crate) struct ChannelTally {
    pub messages: u64,
    pub bytes: u64,
    pub compressed_bytes: f64,
    pub first_ns: Option<u64>,
    pub last_ns: u64,
}

pub(crate) struct Scanner<'a> {
    data: &'a [u8],
    pos: usize,
    want: TopicSet,
    pub channels: HashMap<u16, ChannelInfo>,
    pub schemas: HashMap<u16, String>,
    buf: Vec<u8>,
    buf_pos: usize,
    zstd: Option<zstd::bulk::Decompressor<'static>>,
    pub damages: Vec<Damage>,
    pub last_time: u64,
    /// Reached the data-end record or footer (a cleanly finished file).
    pub clean_end: bool,
    done: bool,
    /// Skip chunks whose message indexes show only unwanted channels.
    pub skip_unwanted: bool,
    pub chunks_read: u64,
    pub chunks_skipped: u64,
    /// Tallies, filled only when `tally` is set.
    pub tally: Option<HashMap<u16, ChannelTally>>,
    chunk_compressed: u64,
}

fn le_u16(b: &[u8]) -> u16 {
    u16::from_le_bytes([b[0], b[1]])
}
fn le_u64(b: &[u8]) -> u64 {
    u64::from_le_bytes(b[..8].try_into().unwrap())
}

impl<'a> Scanner<'a> {
    /// A scanner over a whole file (`data` starts with the magic, checked by the caller).
    pub fn new(data: &'a [u8], want: TopicSet) -> Scanner<'a> {
        Scanner {
            data,
            pos: MAGIC.len(),
            want,
            channels: HashMap::new(),
            schemas: HashMap::new(),
            buf: Vec::new(),
            buf_pos: 0,
            zstd: None,
            damages: Vec::new(),
            last_time: 0,
            clean_end: false,
            done: false,
            skip_unwanted: true,
            chunks_read: 0,
            chunks_skipped: 0,
            tally: None,
            chunk_compressed: 0,
        }
    }

    fn damage(&mut self, kind: DamageKind, offset: usize, lost: Option<(u64, u64)>, resumed: bool, detail: String) {
        self.damages.push(Damage {
            kind,
            offset: offset as u64,
            file_len: self.data.len() as u64,
            last_good_time_ns: self.last_time,
            lost_time_ns: lost,
            resumed,
            detail,
        });
    }

    /// The next message on a wanted channel, or `None` at the end of the readable data.
    pub fn next_message(&mut self) -> Option<RawMessage<'_>> {
        loop {
            // 1. Records left in the current decompressed chunk.
            while self.buf_pos < self.buf.len() {
                let b = &self.buf[self.buf_pos..];
                if b.len() < 9 {
                    self.buf_pos = self.buf.len();
                    break;
                }
                let opcode = b[0];
                let len = le_u64(&b[1..9]);
                if len > (b.len() - 9) as u64 {
                    // The chunk's CRC matched, so this is a writer bug, not file damage.
                    self.buf_pos = self.buf.len();
                    break;
                }
                let (start, end) = (self.buf_pos + 9, self.buf_pos + 9 + len as usize);
                self.buf_pos = end;
                if opcode == op::MESSAGE {
                    if end - start < 22 {
                        continue;
                    }
                    let body = &self.buf[start..end];
                    let channel = le_u16(body);
                    let log_time = le_u64(&body[6..14]);
                    let Some(info) = self.channels.get(&channel) else { continue };
                    if let Some(t) = self.tally.as_mut() {
                        let e = t.entry(channel).or_default();
                        e.messages += 1;
                        e.bytes += (end - start - 22) as u64;
                        e.first_ns.get_or_insert(log_time);
                        e.last_ns = e.last_ns.max(log_time);
                        e.compressed_bytes += (end - start + 9) as f64 * self.chunk_compressed as f64
                            / self.buf.len().max(1) as f64;
                    }
                    let Some(topic) = info.topic.filter(|t| self.want.contains(*t)) else { continue };
                    self.last_time = self.last_time.max(log_time);
                    return Some(RawMessage { topic, log_time, data: &self.buf[start + 22..end] });
                } else {
                    let body = self.buf[start..end].to_vec();
                    self.register(opcode, &body);
                }
            }
            // 2. The next top-level record.
            if self.done || !self.next_top_level() {
                return None;
            }
        }
    }

    /// Register a schema or channel record.
    fn register(&mut self, opcode: u8, body: &[u8]) {
        match mcap::read::parse_record(opcode, body) {
            Ok(Record::Schema { header, .. }) => {
                self.schemas.insert(header.id, header.name);
            }
            Ok(Record::Channel(c)) => {
                let schema_name = self.schemas.get(&c.schema_id).cloned().unwrap_or_default();
                let topic = Topic::from_name(&c.topic).filter(|t| t.schema_name() == schema_name);
                self.channels.insert(
                    c.id,
                    ChannelInfo { topic_name: c.topic, schema_name, topic },
                );
            }
            _ => {}
        }
    }

    /// Read the top-level record at `pos`; false when the walk is over.
    fn next_top_level(&mut self) -> bool {
        let data = self.data;
        let at = self.pos;
        if at >= data.len() {
            self.done = true;
            if !self.clean_end {
                self.damage(DamageKind::Truncated, at, None, false, "no data-end record or footer: the file was not finished".into());
            }
            return false;
        }
        if data.len() - at < 9 {
            self.done = true;
            self.damage(DamageKind::Truncated, at, None, false, "cut inside a record header".into());
            return false;
        }
        let opcode = data[at];
        let len = le_u64(&data[at + 1..at + 9]);
        if len > (data.len() - at - 9) as u64 {
            self.done = true;
            // A writer killed mid-chunk leaves the chunk header as it was first written: length
            // u64::MAX and zero times, patched only when the chunk is closed.
            let unfinished = opcode == op::CHUNK && len == u64::MAX;
            let lost = (opcode == op::CHUNK && !unfinished && data.len() - at - 9 >= 16)
                .then(|| (le_u64(&data[at + 9..]), le_u64(&data[at + 17..])));
            let detail = if unfinished {
                "cut inside a chunk that was still being written (the process stopped before closing it)".to_string()
            } else {
                let what = if opcode == op::CHUNK { "chunk" } else { "record" };
                format!("cut inside a {what} of {len} bytes")
            };
            self.damage(DamageKind::Truncated, at, lost, false, detail);
            return false;
        }
        let body = &data[at + 9..at + 9 + len as usize];
        self.pos = at + 9 + len as usize;
        match opcode {
            op::CHUNK => self.open_chunk(at, body),
            op::SCHEMA | op::CHANNEL => {
                let b = body.to_vec();
                self.register(opcode, &b);
            }
            op::MESSAGE => {
                // Unchunked message: move it into the buffer and let the chunk loop serve it.
                self.buf.clear();
                self.buf.extend_from_slice(&data[at..self.pos]);
                self.buf_pos = 0;
                self.chunk_compressed = (self.pos - at) as u64;
            }
            op::DATA_END | op::FOOTER => {
                self.clean_end = true;
                self.done = true;
                return false;
            }
            op::HEADER | op::MESSAGE_INDEX | op::CHUNK_INDEX | op::ATTACHMENT | op::ATTACHMENT_INDEX
            | op::STATISTICS | op::METADATA | op::METADATA_INDEX | op::SUMMARY_OFFSET => {}
            _ => {
                self.done = true;
                self.damage(DamageKind::BadRecord, at, None, false, format!("unknown opcode 0x{opcode:02x}"));
                return false;
            }
        }
        true
    }

    /// Channel ids listed by the message-index records that follow a chunk.
    fn indexed_channels(&self) -> Vec<u16> {
        let mut ids = Vec::new();
        let mut p = self.pos;
        while self.data.len() - p >= 11 && self.data[p] == op::MESSAGE_INDEX {
            let len = le_u64(&self.data[p + 1..p + 9]) as usize;
            ids.push(le_u16(&self.data[p + 9..]));
            p += 9 + len;
            if p > self.data.len() {
                break;
            }
        }
        ids
    }

    fn open_chunk(&mut self, at: usize, body: &[u8]) {
        let (header, records) = match mcap::read::parse_record(op::CHUNK, body) {
            Ok(Record::Chunk { header, data }) => (header, data),
            Ok(_) | Err(_) => {
                self.damage(DamageKind::CorruptChunk, at, None, true, "unreadable chunk header".into());
                return;
            }
        };
        let lost = Some((header.message_start_time, header.message_end_time));
        if self.skip_unwanted && self.tally.is_none() {
            let ids = self.indexed_channels();
            let unwanted = |id: &u16| {
                self.channels
                    .get(id)
                    .is_some_and(|c| !c.topic.is_some_and(|t| self.want.contains(t)))
            };
            if !ids.is_empty() && ids.iter().all(unwanted) {
                self.chunks_skipped += 1;
                return;
            }
        }
        if header.uncompressed_size > MAX_CHUNK {
            self.damage(DamageKind::CorruptChunk, at, lost, true, format!("implausible size {}", header.uncompressed_size));
            return;
        }
        let n = header.uncompressed_size as usize;
        self.buf.clear();
        self.buf_pos = 0;
        let res: Result<(), String> = match header.compression.as_str() {
            "" => {
                self.buf.extend_from_slice(&records);
                Ok(())
            }
            "zstd" => {
                let z = match self.zstd.as_mut() {
                    Some(z) => z,
                    None => self.zstd.insert(zstd::bulk::Decompressor::new().expect("zstd context")),
                };
                self.buf.reserve(n);
                z.decompress_to_buffer(&records[..], &mut self.buf).map(|_| ()).map_err(|e| e.to_string())
            }
            "lz4" => lz4::Decoder::new(&records[..])
                .and_then(|mut d| d.read_to_end(&mut self.buf))
                .map(|_| ())
                .map_err(|e| e.to_string()),
            other => Err(format!("unsupported compression {other:?}")),
        };
        let res = res.and_then(|()| {
            if self.buf.len() != n {
                return Err(format!("decompressed {} bytes, header says {n}", self.buf.len()));
            }
            let crc = crc32fast::hash(&self.buf);
            if header.uncompressed_crc != 0 && crc != header.uncompressed_crc {
                return Err(format!("CRC {crc:08x} != stored {:08x}", header.uncompressed_crc));
            }
            Ok(())
        });
        match res {
            Ok(()) => {
                self.chunks_read += 1;
                self.chunk_compressed = body.len() as u64;
            }
            Err(detail) => {
                self.buf.clear();
                self.damage(DamageKind::CorruptChunk, at, lost, true, detail);
            }
        }
    }
}
