//! [`RecordReader`]: opens a recording, checks it is a quadron file of a known schema version,
//! and streams its messages or frames without loading the file into memory.

use std::fs::File;
use std::path::{Path, PathBuf};

use prost::Message as _;

use super::assemble::FrameAssembler;
use super::chunks::{ChunkDecoder, FrameChunks};
use super::columns::{contacts_column, decode_columns, particles_column};
use super::damage::Damage;
use super::scan::{Scanner, MAGIC};
use crate::error::{Error, Result};
use crate::model::Frame;
use crate::record::{Topic, TopicSet};
use crate::schema::{Contacts, Particles, Run, Stats, Walls, SCHEMA_VERSION};
#[cfg(doc)]
use super::chunks::ChunkJob;

/// One decoded message.
#[derive(Clone, Debug)]
pub enum Record {
    Run(Run),
    Particles(Particles),
    Contacts(Contacts),
    Walls(Walls),
    Stats(Stats),
    /// `/scene` is handed out encoded (`foxglove.SceneUpdate`), with its log time \[ns\].
    Scene { log_time: u64, data: Vec<u8> },
}

/// An open recording. Cheap to hold: the file is memory-mapped and read on demand.
pub struct RecordReader {
    path: PathBuf,
    map: memmap2::Mmap,
    run: Run,
}

fn check_version(topic: Topic, found: u32) -> Result<()> {
    if found == SCHEMA_VERSION {
        Ok(())
    } else {
        Err(Error::UnknownSchemaVersion {
            channel: topic.name().into(),
            found,
            supported: SCHEMA_VERSION,
        })
    }
}

/// Decode one message of `topic`, checking its schema version (the column messages through
/// [`decode_columns`]).
pub(crate) fn decode(topic: Topic, log_time: u64, data: &[u8]) -> Result<Record> {
    let err = |source| Error::Decode {
        channel: topic.name().into(),
        time_ns: log_time,
        source,
    };
    Ok(match topic {
        Topic::Run => {
            let m = Run::decode(data).map_err(err)?;
            check_version(topic, m.schema_version)?;
            Record::Run(m)
        }
        Topic::Particles => {
            let m: Particles = decode_columns(data, particles_column).map_err(err)?;
            check_version(topic, m.schema_version)?;
            Record::Particles(m)
        }
        Topic::Contacts => {
            let m: Contacts = decode_columns(data, contacts_column).map_err(err)?;
            check_version(topic, m.schema_version)?;
            Record::Contacts(m)
        }
        Topic::Walls => {
            let m = Walls::decode(data).map_err(err)?;
            check_version(topic, m.schema_version)?;
            Record::Walls(m)
        }
        Topic::Stats => {
            let m = Stats::decode(data).map_err(err)?;
            check_version(topic, m.schema_version)?;
            Record::Stats(m)
        }
        Topic::Scene => Record::Scene { log_time, data: data.to_vec() },
    })
}

impl RecordReader {
    /// Open `path`: map it, check the MCAP magic, and read `/run` (it must be there and of a
    /// supported schema version).
    pub fn open(path: impl AsRef<Path>) -> Result<RecordReader> {
        let path = path.as_ref().to_path_buf();
        let io = |source| Error::Io { path: path.clone(), source };
        let file = File::open(&path).map_err(io)?;
        if file.metadata().is_ok_and(|m| m.is_dir()) {
            return Err(Error::NotMcap { path, reason: "it is a directory".into() });
        }
        // SAFETY: the map is read-only; a file truncated underneath us by another process is
        // the documented hazard of mmap, and recordings are not rewritten in place.
        let map = unsafe { memmap2::Mmap::map(&file) }.map_err(io)?;
        if map.len() < MAGIC.len() || &map[..MAGIC.len()] != MAGIC {
            return Err(Error::NotMcap {
                path,
                reason: if map.is_empty() { "the file is empty".into() } else { "no MCAP magic at the start".into() },
            });
        }
        let mut scan = Scanner::new(&map, TopicSet::of(&[Topic::Run]));
        let run = match scan.next_message() {
            Some(m) => match decode(m.topic, m.log_time, m.data)? {
                Record::Run(r) => r,
                _ => unreachable!("only /run was asked for"),
            },
            None => {
                let hint = match scan.damages.first() {
                    Some(d) if scan.channels.is_empty() => format!("nothing readable: {d}"),
                    _ => "not a quadron recording (or written without its /run message)".into(),
                };
                return Err(Error::MissingChannel { path, channel: "/run".into(), hint });
            }
        };
        Ok(RecordReader { path, map, run })
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The `/run` message: config, seed, code version and parsed parameters.
    pub fn run(&self) -> &Run {
        &self.run
    }

    /// File size \[bytes\].
    pub fn len(&self) -> u64 {
        self.map.len() as u64
    }

    /// True for an empty file (never the case for an opened reader).
    pub fn is_empty(&self) -> bool {
        self.map.is_empty()
    }

    /// The number of `topic` messages the file's summary section declares (its Statistics
    /// record), without reading the messages: `None` if the file has no readable summary (a run
    /// killed before its writer finished) or no statistics for that channel, `Some(0)` if it
    /// has no such channel. A hint only: nothing checks it against the messages themselves.
    pub fn message_count(&self, topic: Topic) -> Option<u64> {
        let summary = mcap::Summary::read(&self.map).ok().flatten()?;
        let stats = summary.stats.as_ref()?;
        summary
            .channels
            .iter()
            .filter(|(_, c)| c.topic == topic.name())
            .map(|(id, _)| stats.channel_message_counts.get(id).copied())
            .sum()
    }

    pub(crate) fn bytes(&self) -> &[u8] {
        &self.map
    }

    /// Stream every message on `topics`, in file order. Chunks holding none of them are not
    /// decompressed.
    pub fn messages(&self, topics: &[Topic]) -> Messages<'_> {
        Messages { scan: Scanner::new(&self.map, TopicSet::of(topics)), failed: false }
    }

    /// Stream the analysis frames: `/particles`, `/contacts` and `/walls` of the same frame
    /// index, assembled. A file without `/contacts` messages yields an error item at the end.
    pub fn frames(&self) -> Result<Frames<'_>> {
        Ok(Frames { chunks: self.frame_chunks(), dec: ChunkDecoder::default(), asm: self.frame_assembler() })
    }

    /// The chunks of the analysis frames, to decode on several threads ([`ChunkJob::decode`])
    /// and assemble in file order with [`RecordReader::frame_assembler`].
    pub fn frame_chunks(&self) -> FrameChunks<'_> {
        FrameChunks::new(&self.map)
    }

    /// The assembler for [`RecordReader::frame_chunks`].
    pub fn frame_assembler(&self) -> FrameAssembler {
        FrameAssembler::new(self.path.clone())
    }

    /// Every `/walls` message (frame and stats rate), in time order.
    pub fn walls(&self) -> impl Iterator<Item = Result<Walls>> + '_ {
        self.messages(&[Topic::Walls]).map(|r| {
            r.map(|rec| match rec {
                Record::Walls(w) => w,
                _ => unreachable!(),
            })
        })
    }

    /// Every `/stats` message, in time order.
    pub fn stats(&self) -> impl Iterator<Item = Result<Stats>> + '_ {
        self.messages(&[Topic::Stats]).map(|r| {
            r.map(|rec| match rec {
                Record::Stats(s) => s,
                _ => unreachable!(),
            })
        })
    }
}

/// Streaming iterator over decoded messages. Damage ends or skips parts of the stream and is
/// reported by [`Messages::damage`]; a message that fails to decode is an `Err` item.
pub struct Messages<'a> {
    scan: Scanner<'a>,
    failed: bool,
}

impl Messages<'_> {
    /// Everything lost so far (truncation, corrupt chunks). Empty for an intact file.
    pub fn damage(&self) -> &[Damage] {
        &self.scan.damages
    }

    /// Chunks decompressed and chunks skipped without decompression so far.
    pub fn chunk_counts(&self) -> (u64, u64) {
        (self.scan.chunks_read, self.scan.chunks_skipped)
    }
}

impl Iterator for Messages<'_> {
    type Item = Result<Record>;

    fn next(&mut self) -> Option<Result<Record>> {
        if self.failed {
            return None;
        }
        let m = self.scan.next_message()?;
        let r = decode(m.topic, m.log_time, m.data);
        if r.is_err() {
            self.failed = true;
        }
        Some(r)
    }
}

/// Streaming iterator over assembled [`Frame`]s: [`FrameChunks`] decoded on the calling thread
/// and put together by a [`FrameAssembler`] (the same parts a parallel reader spreads over
/// threads).
pub struct Frames<'a> {
    chunks: FrameChunks<'a>,
    dec: ChunkDecoder,
    asm: FrameAssembler,
}

impl Frames<'_> {
    /// Damage met so far (see [`Messages::damage`]).
    pub fn damage(&self) -> &[Damage] {
        self.asm.damage()
    }

    /// Frames seen only in part (a member message lost to damage) and so not yielded.
    pub fn incomplete_frames(&self) -> u64 {
        self.asm.incomplete_frames()
    }
}

impl Iterator for Frames<'_> {
    type Item = Result<Frame>;

    fn next(&mut self) -> Option<Result<Frame>> {
        loop {
            if let Some(f) = self.asm.next_frame() {
                return Some(f);
            }
            let job = if self.asm.wants_more() { self.chunks.next() } else { None };
            match job {
                Some(job) => self.asm.feed(job.decode(&mut self.dec)),
                None => return self.asm.end(self.chunks.contacts_registered()),
            }
        }
    }
}
