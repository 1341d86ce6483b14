//! Where the protocol's messages go: an MCAP file through [`quadron::record::RecordWriter`],
//! or memory (tests, determinism checks).

use std::path::Path;

use quadron::model::{Frame, Run, Stats, Walls};
use quadron::record::{Compression, RecordWriter, WriteOptions};

/// Receiver of the recorded messages, in log-time order.
pub trait RecordSink {
    /// `/run`, once, first.
    fn run(&mut self, run: &Run) -> quadron::Result<()>;
    /// An analysis frame (`/particles` + `/contacts` + `/walls`).
    fn frame(&mut self, frame: &Frame) -> quadron::Result<()>;
    /// A stats-rate `/walls` sample (`frame = -1`).
    fn walls(&mut self, walls: &Walls) -> quadron::Result<()>;
    /// A `/stats` sample.
    fn stats(&mut self, stats: &Stats) -> quadron::Result<()>;
    /// A display-rate `/scene` update of the state in `frame` (its index is not a recorded
    /// frame's unless it also went to [`RecordSink::frame`]).
    fn scene(&mut self, frame: &Frame) -> quadron::Result<()>;
}

/// Writes an MCAP recording. [`McapSink::finish`] must be called on every exit path.
pub struct McapSink {
    writer: RecordWriter,
    style: quadron::scene::SceneStyle,
}

impl McapSink {
    /// Create `path` (zstd chunks); an existing file is refused unless `overwrite`.
    pub fn create(path: &Path, overwrite: bool) -> quadron::Result<McapSink> {
        let opts = WriteOptions { compression: Compression::Zstd, overwrite, ..Default::default() };
        Ok(McapSink { writer: RecordWriter::create(path, opts)?, style: Default::default() })
    }

    /// Write the summary and close the file.
    pub fn finish(self) -> quadron::Result<()> {
        self.writer.finish()
    }
}

impl RecordSink for McapSink {
    fn run(&mut self, run: &Run) -> quadron::Result<()> {
        self.writer.write_run(run)
    }
    fn frame(&mut self, frame: &Frame) -> quadron::Result<()> {
        self.writer.write_frame(frame)
    }
    fn walls(&mut self, walls: &Walls) -> quadron::Result<()> {
        self.writer.write_walls(walls)
    }
    fn stats(&mut self, stats: &Stats) -> quadron::Result<()> {
        self.writer.write_stats(stats)
    }
    fn scene(&mut self, frame: &Frame) -> quadron::Result<()> {
        let scene = quadron::scene::frame_scene(frame, &self.style);
        self.writer.write_scene(frame.time(), &scene)
    }
}

/// Keeps every message in memory (scenes are only counted).
#[derive(Clone, Debug, Default)]
pub struct MemorySink {
    pub run: Option<Run>,
    pub frames: Vec<Frame>,
    pub walls: Vec<Walls>,
    pub stats: Vec<Stats>,
    pub scenes: usize,
}

impl RecordSink for MemorySink {
    fn run(&mut self, run: &Run) -> quadron::Result<()> {
        self.run = Some(run.clone());
        Ok(())
    }
    fn frame(&mut self, frame: &Frame) -> quadron::Result<()> {
        self.frames.push(frame.clone());
        Ok(())
    }
    fn walls(&mut self, walls: &Walls) -> quadron::Result<()> {
        self.walls.push(*walls);
        Ok(())
    }
    fn stats(&mut self, stats: &Stats) -> quadron::Result<()> {
        self.stats.push(*stats);
        Ok(())
    }
    fn scene(&mut self, _frame: &Frame) -> quadron::Result<()> {
        self.scenes += 1;
        Ok(())
    }
}
