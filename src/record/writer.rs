//! [`RecordWriter`]: writes a run to MCAP, one channel per [`Topic`], protobuf-encoded.
//!
//! Chunking: one analysis frame is two chunks — `/particles` (with the stats-rate `/walls` and
//! `/stats` logged since the previous frame), then `/contacts` + the frame's `/walls` — each
//! flushed to disk when closed; a killed process therefore leaves every finished frame
//! readable. Each
//! `/scene` message gets a chunk of its own, so a reader asking only for the analysis channels
//! skips the scene without decompressing it (the chunk's message indexes say what it holds).

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::BufWriter;
use std::path::{Path, PathBuf};


use super::channels::Topic;
use super::options::{Compression, WriteOptions};
use crate::error::{Error, Result};
use crate::model::{time_to_ns, Frame};
use crate::schema::{Run, Stats, Walls, FILE_DESCRIPTOR_SET};
use crate::scene::SceneUpdate;

/// The version of the code that wrote a file: crate version plus the git hash when the build
/// ran inside a checkout, e.g. `0.1.0+3f2a9c1d0e`, marked `-dirty` (`0.1.0+3f2a9c1d0e-dirty`)
/// when tracked files differed from that commit at the last build of this crate (see
/// `build.rs`: the mark is refreshed when HEAD, its branch or the index change).
pub fn code_version() -> String {
    let hash = env!("QUADRON_GIT_HASH");
    if hash.is_empty() {
        env!("CARGO_PKG_VERSION").to_string()
    } else {
        format!("{}+{}", env!("CARGO_PKG_VERSION"), hash)
    }
}

/// The level as the mcap crate takes it. mcap 0.26 takes a `u32` and hands `level as i32` to
/// zstd (`Writer::zstd_encoder`), so the wrapping cast here brings a negative (fast) level
/// through unchanged; `negative_zstd_levels_reach_the_encoder` checks the chunks it writes.
fn mcap_level(level: i32) -> u32 {
    level as u32
}

/// Streams a run into an MCAP file. Call [`finish`](Self::finish) on every exit path; dropping
/// the writer also finishes the file but swallows errors.
pub struct RecordWriter {
    path: PathBuf,
    mcap: mcap::Writer<BufWriter<File>>,
    channel_ids: [u16; 6],
    sequence: [u32; 6],
    buf: Vec<u8>,
    /// Whether messages have been written since the last chunk boundary.
    chunk_open: bool,
}

impl RecordWriter {
    /// Create `path` (refused if it exists, unless `opts.overwrite`) and register every channel
    /// with the schemas compiled from `schemas/`.
    pub fn create(path: impl AsRef<Path>, opts: WriteOptions) -> Result<RecordWriter> {
        let path = path.as_ref().to_path_buf();
        let io = |source| Error::Io {
            path: path.clone(),
            source,
        };
        let mut oo = OpenOptions::new();
        oo.write(true);
        if opts.overwrite {
            oo.create(true).truncate(true);
        } else {
            oo.create_new(true);
        }
        let file = oo.open(&path).map_err(|e| {
            if e.kind() == std::io::ErrorKind::AlreadyExists {
                Error::AlreadyExists { path: path.clone() }
            } else {
                io(e)
            }
        })?;
        let mut mopts = mcap::WriteOptions::new()
            .profile("")
            .library(format!("quadron {}", code_version()))
            .compression(opts.compression.to_mcap())
            // Chunks are closed explicitly at frame boundaries; this is only a safety cap.
            .chunk_size(Some(64 << 20));
        if opts.compression == Compression::Zstd {
            // Single-threaded compression (0 workers): the simulator's threads are busy with
            // physics, and output bytes do not depend on the machine's core count.
            mopts = mopts.compression_level(mcap_level(opts.zstd_level)).compression_threads(0);
        }
        let mut mcap = mopts.create(BufWriter::with_capacity(1 << 20, file))?;

        let mut channel_ids = [0u16; 6];
        let scene_schema = scene_schema();
        for t in Topic::ALL {
            let (name, data): (&str, &[u8]) = match t {
                Topic::Scene => (&scene_schema.name, &scene_schema.data),
                _ => (t.schema_name(), FILE_DESCRIPTOR_SET),
            };
            let schema_id = mcap.add_schema(name, "protobuf", data)?;
            channel_ids[t as usize] =
                mcap.add_channel(schema_id, t.name(), "protobuf", &BTreeMap::new())?;
        }
        Ok(RecordWriter {
            path,
            mcap,
            channel_ids,
            sequence: [0; 6],
            buf: Vec::with_capacity(1 << 20),
            chunk_open: false,
        })
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn write_encoded(&mut self, topic: Topic, time_s: f64, msg: &impl prost::Message) -> Result<()> {
        self.buf.clear();
        msg.encode(&mut self.buf)
            .expect("a Vec<u8> grows to fit any message");
        let t = time_to_ns(time_s);
        let k = topic as usize;
        let header = mcap::records::MessageHeader {
            channel_id: self.channel_ids[k],
            sequence: self.sequence[k],
            log_time: t,
            publish_time: t,
        };
        self.sequence[k] = self.sequence[k].wrapping_add(1);
        self.mcap.write_to_known_channel(&header, &self.buf)?;
        self.chunk_open = true;
        Ok(())
    }

    /// Close the current chunk and flush it to disk.
    fn close_chunk(&mut self) -> Result<()> {
        if self.chunk_open {
            self.mcap.flush()?;
            self.chunk_open = false;
        }
        Ok(())
    }

    /// Write the `/run` message (once, at t = 0) and flush it.
    pub fn write_run(&mut self, run: &Run) -> Result<()> {
        self.write_encoded(Topic::Run, 0.0, run)?;
        self.close_chunk()
    }

    /// Write one analysis frame (`/particles`, `/contacts`, `/walls` at the frame's time) and
    /// flush the chunk that holds it.
    pub fn write_frame(&mut self, frame: &Frame) -> Result<()> {
        let t = frame.particles.time;
        self.write_encoded(Topic::Particles, t, &frame.particles)?;
        // Contacts in a chunk of their own: a reader of /contacts alone (network statistics,
        // force chains) then skips the particle columns without decompressing them.
        self.close_chunk()?;
        self.write_encoded(Topic::Contacts, t, &frame.contacts)?;
        self.write_encoded(Topic::Walls, t, &frame.walls)?;
        self.close_chunk()
    }

    /// Write a stats-rate `/walls` message (its `frame` is −1).
    pub fn write_walls(&mut self, walls: &Walls) -> Result<()> {
        self.write_encoded(Topic::Walls, walls.time, walls)
    }

    /// Write a `/stats` message.
    pub fn write_stats(&mut self, stats: &Stats) -> Result<()> {
        self.write_encoded(Topic::Stats, stats.time, stats)
    }

    /// Write a `/scene` message at `time_s` \[s\], in a chunk of its own.
    pub fn write_scene(&mut self, time_s: f64, scene: &SceneUpdate) -> Result<()> {
        self.close_chunk()?;
        self.write_encoded(Topic::Scene, time_s, scene)?;
        self.close_chunk()
    }

    /// Write the summary section and footer and flush the file.
    pub fn finish(mut self) -> Result<()> {
        self.mcap.finish()?;
        use std::io::Write as _;
        let path = self.path.clone();
        let mut inner = self.mcap.into_inner();
        inner.flush().map_err(|source| Error::Io { path, source })?;
        Ok(())
    }
}

/// The MCAP schema of `/scene`: Foxglove's own `foxglove.SceneUpdate` descriptor.
#[allow(dead_code)]
pub(crate) fn scene_schema() -> SceneSchema {
    use foxglove::Encode as _;
    let s = SceneUpdate::get_schema().expect("foxglove messages carry their schema");
    SceneSchema {
        name: s.name,
        data: s.data.into_owned(),
    }
}

pub(crate) struct SceneSchema {
    pub name: String,
    pub data: Vec<u8>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load::scan::next_record;
    use crate::model::synthetic::synthetic_frame;
    use crate::record::DEFAULT_ZSTD_LEVEL;

    /// Literals_Block_Type of every compressed block in the zstd frames of `data` (0 raw,
    /// 1 RLE, 2 Huffman-coded, 3 Huffman-coded with the previous block's table), from the
    /// frame and block headers of RFC 8878.
    fn literal_types(mut data: &[u8]) -> Vec<u8> {
        let mut types = Vec::new();
        while !data.is_empty() {
            assert_eq!(data[..4], 0xFD2F_B528u32.to_le_bytes(), "a zstd frame");
            let fhd = data[4];
            let single = fhd & 0x20 != 0;
            let fcs = match fhd >> 6 {
                0 => usize::from(single),
                1 => 2,
                2 => 4,
                _ => 8,
            };
            let dict = [0, 1, 2, 4][(fhd & 3) as usize];
            let mut pos = 5 + usize::from(!single) + dict + fcs;
            loop {
                let h = u32::from_le_bytes([data[pos], data[pos + 1], data[pos + 2], 0]);
                let (last, kind, size) = (h & 1 != 0, (h >> 1) & 3, (h >> 3) as usize);
                pos += 3;
                if kind == 2 {
                    types.push(data[pos] & 3);
                }
                pos += if kind == 1 { 1 } else { size };
                if last {
                    break;
                }
            }
            pos += if fhd & 4 != 0 { 4 } else { 0 };
            data = &data[pos..];
        }
        types
    }

    /// The literal block types of every chunk of a recording written at `level`.
    fn chunk_literal_types(level: i32) -> Vec<u8> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.mcap");
        let opts = WriteOptions { overwrite: true, zstd_level: level, ..Default::default() };
        let mut w = RecordWriter::create(&path, opts).unwrap();
        for f in 0..3 {
            w.write_frame(&synthetic_frame(400, 1000, f, 7)).unwrap();
        }
        w.finish().unwrap();
        let data = std::fs::read(&path).unwrap();
        let mut pos = 8; // the magic
        let mut types = Vec::new();
        let mut chunks = 0;
        while let Some((op, start, end)) = next_record(&data, &mut pos) {
            if op != mcap::records::op::CHUNK {
                continue;
            }
            chunks += 1;
            // the chunk header as the reader parses it (`Scanner::open_chunk`)
            let Ok(mcap::records::Record::Chunk { header, data: records }) = mcap::read::parse_record(op, &data[start..end]) else {
                panic!("an unreadable chunk header at {start}");
            };
            assert_eq!(header.compression, "zstd");
            types.extend(literal_types(&records));
        }
        assert!(chunks >= 3, "one chunk a frame at least, got {chunks}");
        types
    }

    #[test]
    fn negative_zstd_levels_reach_the_encoder() {
        // the default (−1) stores every block's literals raw …
        assert_eq!(WriteOptions::default().zstd_level, -1);
        let fast = chunk_literal_types(DEFAULT_ZSTD_LEVEL);
        assert!(!fast.is_empty(), "the chunks hold compressed blocks");
        assert!(fast.iter().all(|&t| t == 0 || t == 1), "literal block types at level -1: {fast:?}");
        // … where level 3 Huffman-codes them (so the check above can fail)
        let normal = chunk_literal_types(3);
        assert!(normal.iter().any(|&t| t >= 2), "literal block types at level 3: {normal:?}");
    }
}
