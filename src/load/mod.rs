//! Reading recordings back: [`RecordReader`] streams messages and frames, [`Damage`] says what a
//! truncated or corrupt file lost, [`FileInfo`] summarises a file for `cells info`.

mod damage;
mod info;
mod reader;
mod scan;

pub use damage::{Damage, DamageKind};
pub use info::{ChannelInfo, FileInfo};
pub use reader::{Frames, Messages, Record, RecordReader};
