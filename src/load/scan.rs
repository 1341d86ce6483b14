//! [`Scanner`]: walks an MCAP file record by record, decompresses only the chunks that hold
//! wanted channels (per the message indexes the writer puts after each chunk), checks every
//! chunk's CRC before decoding anything from it, and turns damage into [`Damage`] reports
//! instead of errors: a corrupt chunk is skipped, a truncation ends the walk.

use std::collections::HashMap;
use std::io::Read as _;
use std::sync::Arc;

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

/// The wanted channels of a scan: channel id → topic.
pub(crate) type WantedChannels = Arc<HashMap<u16, Topic>>;

/// A chunk left compressed for the caller to open ([`Scanner::defer`]): everything needed to
/// decompress, check and walk it away from the scanner, on another thread.
pub(crate) struct RawChunk<'a> {
    /// Offset of the chunk record in the file, and the file size (for a damage report).
    pub offset: usize,
    pub file_len: usize,
    pub compression: String,
    pub uncompressed_size: usize,
    pub crc: u32,
    /// Log-time range of the chunk's messages (for a damage report).
    pub lost: Option<(u64, u64)>,
    /// The compressed records.
    pub records: &'a [u8],
    /// The wanted channels when the chunk was met (every channel it holds is registered).
    pub channels: WantedChannels,
}

/// Decompress a chunk's `records` (`compression` as in the chunk header) into `buf` and check
/// its size `n` and CRC (0: none stored). A zstd context is created in `zstd` on first use.
pub(crate) fn decompress(
    compression: &str,
    records: &[u8],
    n: usize,
    crc: u32,
    buf: &mut Vec<u8>,
    zstd: &mut Option<zstd::bulk::Decompressor<'static>>,
) -> Result<(), String> {
    buf.clear();
    let res: Result<(), String> = match compression {
        "" => {
            buf.extend_from_slice(records);
            Ok(())
        }
        "zstd" => {
            let z = match zstd.as_mut() {
                Some(z) => z,
                None => zstd.insert(zstd::bulk::Decompressor::new().expect("zstd context")),
            };
            buf.reserve(n);
            z.decompress_to_buffer(records, buf).map(|_| ()).map_err(|e| e.to_string())
        }
        "lz4" => {
            // the header gives the size: one allocation instead of read_to_end's doublings
            buf.reserve(n);
            lz4::Decoder::new(records).and_then(|mut d| d.read_to_end(buf)).map(|_| ()).map_err(|e| e.to_string())
        }
        other => Err(format!("unsupported compression {other:?}")),
    };
    res.and_then(|()| {
        if buf.len() != n {
            return Err(format!("decompressed {} bytes, header says {n}", buf.len()));
        }
        let got = crc32fast::hash(buf);
        if crc != 0 && got != crc {
            return Err(format!("CRC {got:08x} != stored {crc:08x}"));
        }
        Ok(())
    })
}

/// The next record of a decompressed chunk at `*pos`: (opcode, body range); `None` at the end
/// (or at a record whose length overruns the chunk: the chunk's CRC matched, so that is a writer
/// bug, not file damage, and the rest of the chunk is dropped).
pub(crate) fn next_record(buf: &[u8], pos: &mut usize) -> Option<(u8, usize, usize)> {
    let b = &buf[*pos..];
    if b.len() < 9 {
        *pos = buf.len();
        return None;
    }
    let opcode = b[0];
    let len = le_u64(&b[1..9]);
    if len > (b.len() - 9) as u64 {
        *pos = buf.len();
        return None;
    }
    let (start, end) = (*pos + 9, *pos + 9 + len as usize);
    *pos = end;
    Some((opcode, start, end))
}

/// A message record's channel id and log time, and where its payload starts; `None` for a
/// record too short to be a message.
#[inline]
pub(crate) fn message_header(body: &[u8]) -> Option<(u16, u64)> {
    (body.len() >= 22).then(|| (le_u16(body), le_u64(&body[6..14])))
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
    /// Leave chunks compressed in [`Scanner::deferred`] instead of opening them, where their
    /// message indexes name only registered channels (the others are opened here, so channel
    /// records are always registered in file order).
    pub defer: bool,
    /// The chunk left compressed by the last step (with `defer`).
    pub deferred: Option<RawChunk<'a>>,
    /// Cached map of the wanted channels (rebuilt after a registration).
    wanted: Option<WantedChannels>,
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
            defer: false,
            deferred: None,
            wanted: None,
        }
    }

    /// The registered channels of wanted topics.
    pub fn wanted_channels(&mut self) -> WantedChannels {
        let want = self.want;
        let channels = &self.channels;
        self.wanted
            .get_or_insert_with(|| {
                Arc::new(channels.iter().filter_map(|(&id, c)| c.topic.filter(|t| want.contains(*t)).map(|t| (id, t))).collect())
            })
            .clone()
    }

    /// One step of the top-level walk (see [`Scanner::next_message`]); false when it is over.
    pub fn advance(&mut self) -> bool {
        !self.done && self.next_top_level()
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
            if let Some((topic, log_time, start, end)) = self.next_buffered() {
                return Some(RawMessage { topic, log_time, data: &self.buf[start..end] });
            }
            // 2. The next top-level record.
            if !self.advance() {
                return None;
            }
        }
    }

    /// The next wanted message left in the current decompressed chunk: topic, log time and
    /// payload range in the chunk buffer (see [`Scanner::buffered`]).
    pub fn next_buffered(&mut self) -> Option<(Topic, u64, usize, usize)> {
        while let Some((opcode, start, end)) = next_record(&self.buf, &mut self.buf_pos) {
            if opcode == op::MESSAGE {
                let Some((channel, log_time)) = message_header(&self.buf[start..end]) else { continue };
                let Some(info) = self.channels.get(&channel) else { continue };
                if let Some(t) = self.tally.as_mut() {
                    let e = t.entry(channel).or_default();
                    e.messages += 1;
                    e.bytes += (end - start - 22) as u64;
                    e.first_ns.get_or_insert(log_time);
                    e.last_ns = e.last_ns.max(log_time);
                    e.compressed_bytes += (end - start + 9) as f64 * self.chunk_compressed as f64 / self.buf.len().max(1) as f64;
                }
                let Some(topic) = info.topic.filter(|t| self.want.contains(*t)) else { continue };
                self.last_time = self.last_time.max(log_time);
                return Some((topic, log_time, start + 22, end));
            } else {
                let body = self.buf[start..end].to_vec();
                self.register(opcode, &body);
            }
        }
        None
    }

    /// The current decompressed chunk (ranges from [`Scanner::next_buffered`] point into it).
    pub fn buffered(&self) -> &[u8] {
        &self.buf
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
                self.wanted = None;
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

    fn open_chunk(&mut self, at: usize, body: &'a [u8]) {
        let (header, records) = match mcap::read::parse_record(op::CHUNK, body) {
            Ok(Record::Chunk { header, data }) => (header, data),
            Ok(_) | Err(_) => {
                self.damage(DamageKind::CorruptChunk, at, None, true, "unreadable chunk header".into());
                return;
            }
        };
        let lost = Some((header.message_start_time, header.message_end_time));
        let ids = if (self.skip_unwanted && self.tally.is_none()) || self.defer { self.indexed_channels() } else { Vec::new() };
        if self.skip_unwanted && self.tally.is_none() {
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
        if self.defer && !ids.is_empty() && ids.iter().all(|id| self.channels.contains_key(id)) {
            if let std::borrow::Cow::Borrowed(records) = records {
                self.chunks_read += 1;
                self.deferred = Some(RawChunk {
                    offset: at,
                    file_len: self.data.len(),
                    compression: header.compression,
                    uncompressed_size: n,
                    crc: header.uncompressed_crc,
                    lost,
                    records,
                    channels: self.wanted_channels(),
                });
                return;
            }
        }
        let res = decompress(&header.compression, &records, n, header.uncompressed_crc, &mut self.buf, &mut self.zstd);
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
