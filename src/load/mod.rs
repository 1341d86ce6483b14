//! Reading recordings back: [`RecordReader`] streams messages and frames (or hands out a
//! frame stream's chunks to decode on several threads, [`FrameChunks`]), [`Damage`] says what a
//! truncated or corrupt file lost, [`FileInfo`] summarises a file for `cells info`.

mod assemble;
mod chunks;
mod columns;
mod damage;
mod info;
mod reader;
pub(crate) mod scan;

pub use assemble::FrameAssembler;
pub use chunks::{ChunkDecoder, ChunkJob, DecodedChunk, FrameChunks};
pub use damage::{Damage, DamageKind};
pub use info::{ChannelInfo, FileInfo};
pub use reader::{Frames, Messages, Record, RecordReader};
