//! [`FileInfo`]: what `cells info` prints — config, channels with message counts, time range,
//! schema versions and bytes per channel, and any damage.

use std::collections::HashMap;

use prost::Message as _;

use super::damage::Damage;
use super::reader::RecordReader;
use super::scan::Scanner;
use crate::record::{Topic, TopicSet};
use crate::schema::Run;

/// One channel of a file.
#[derive(Clone, Debug)]
pub struct ChannelInfo {
    pub topic: String,
    pub schema: String,
    /// `schema_version` of the channel's first message (quadron channels only).
    pub schema_version: Option<u32>,
    pub messages: u64,
    /// Log-time range \[s\] (simulation time).
    pub first_time: f64,
    pub last_time: f64,
    /// Encoded message bytes (uncompressed).
    pub bytes: u64,
    /// Share of the compressed chunk bytes, attributed by uncompressed size \[bytes\].
    pub compressed_bytes: u64,
}

/// Summary of one recording.
#[derive(Clone, Debug)]
pub struct FileInfo {
    pub size: u64,
    pub run: Run,
    pub channels: Vec<ChannelInfo>,
    pub chunks: u64,
    /// True if the file ends with its data-end record and footer.
    pub finished: bool,
    pub damage: Vec<Damage>,
}

/// `schema_version` is field 1 of every quadron message; decode just that.
#[derive(Clone, PartialEq, prost::Message)]
struct VersionOnly {
    #[prost(uint32, tag = "1")]
    schema_version: u32,
}

impl FileInfo {
    /// Scan the whole file (every chunk is decompressed once).
    pub fn read(reader: &RecordReader) -> FileInfo {
        let mut scan = Scanner::new(reader.bytes(), TopicSet::all());
        scan.tally = Some(HashMap::new());
        let mut versions: HashMap<Topic, u32> = HashMap::new();
        while let Some(m) = scan.next_message() {
            if m.topic != Topic::Scene && !versions.contains_key(&m.topic) {
                if let Ok(v) = VersionOnly::decode(m.data) {
                    versions.insert(m.topic, v.schema_version);
                }
            }
        }
        let tally = scan.tally.take().unwrap_or_default();
        let mut ids: Vec<_> = scan.channels.keys().copied().collect();
        ids.sort_unstable();
        let channels = ids
            .into_iter()
            .map(|id| {
                let c = &scan.channels[&id];
                let t = tally.get(&id).cloned().unwrap_or_default();
                ChannelInfo {
                    topic: c.topic_name.clone(),
                    schema: c.schema_name.clone(),
                    schema_version: c.topic.and_then(|tp| versions.get(&tp).copied()),
                    messages: t.messages,
                    first_time: t.first_ns.unwrap_or(0) as f64 * 1e-9,
                    last_time: t.last_ns as f64 * 1e-9,
                    bytes: t.bytes,
                    compressed_bytes: t.compressed_bytes.round() as u64,
                }
            })
            .collect();
        FileInfo {
            size: reader.len(),
            run: reader.run().clone(),
            channels,
            chunks: scan.chunks_read,
            finished: scan.clean_end,
            damage: scan.damages,
        }
    }
}
