//! Round trip: synthetic frames written and read back bit-for-bit, all channels, all
//! compressions; overwrite refusal; channel-filtered reads skip the scene chunks.

mod common;

use common::{tmp, write_sample};
use quadron::load::{Record, RecordReader};
use quadron::record::{Compression, RecordWriter, Topic, WriteOptions};

#[test]
fn every_channel_round_trips_bit_for_bit_with_every_compression() {
    for compression in [Compression::Zstd, Compression::Lz4, Compression::None] {
        let (_d, path) = tmp("rt.mcap");
        let s = write_sample(&path, compression, 6, 300);
        let r = RecordReader::open(&path).unwrap();
        assert_eq!(r.run(), &s.run, "{compression:?}");

        let mut frames = r.frames().unwrap();
        let got: Vec<_> = frames.by_ref().map(|f| f.unwrap()).collect();
        assert!(frames.damage().is_empty(), "{:?}", frames.damage());
        assert_eq!(got, s.frames, "{compression:?}");
        // f32 columns are bit-exact (protobuf `float` is the IEEE bit pattern).
        for (a, b) in got.iter().zip(&s.frames) {
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a.contacts.normal_force), bits(&b.contacts.normal_force));
            assert_eq!(bits(&a.particles.x), bits(&b.particles.x));
        }

        let walls: Vec<_> = r.walls().map(|w| w.unwrap()).collect();
        assert_eq!(walls, s.walls);
        let stats: Vec<_> = r.stats().map(|w| w.unwrap()).collect();
        assert_eq!(stats, s.stats);
        let scenes = r
            .messages(&[Topic::Scene])
            .filter(|m| matches!(m, Ok(Record::Scene { .. })))
            .count();
        assert_eq!(scenes, s.scenes);
    }
}

#[test]
fn analysis_reads_do_not_decompress_scene_chunks() {
    let (_d, path) = tmp("skip.mcap");
    let s = write_sample(&path, Compression::Zstd, 6, 300);
    let r = RecordReader::open(&path).unwrap();
    let mut msgs = r.messages(&[Topic::Contacts]);
    let n = msgs.by_ref().count();
    assert_eq!(n, 6);
    let (read, skipped) = msgs.chunk_counts();
    assert_eq!(skipped as usize, s.scenes + 6, "scene and particle chunks must be skipped unread");
    assert_eq!(read, 6 + 1, "one contacts chunk per frame plus the /run chunk");
}

#[test]
fn creating_over_an_existing_file_is_refused_unless_asked() {
    let (_d, path) = tmp("exists.mcap");
    std::fs::write(&path, b"precious").unwrap();
    let err = RecordWriter::create(&path, WriteOptions::default()).err().expect("must refuse");
    assert!(err.to_string().contains("already exists"), "{err}");
    assert_eq!(std::fs::read(&path).unwrap(), b"precious");
    let w = RecordWriter::create(&path, WriteOptions { overwrite: true, ..Default::default() }).unwrap();
    w.finish().unwrap();
}

#[test]
fn log_times_are_simulation_times() {
    let (_d, path) = tmp("times.mcap");
    let s = write_sample(&path, Compression::Zstd, 3, 100);
    let bytes = std::fs::read(&path).unwrap();
    let mut frame_times = vec![];
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic == "/particles" {
            frame_times.push(m.log_time);
        }
    }
    let want: Vec<u64> = s.frames.iter().map(|f| (f.time() * 1e9).round() as u64).collect();
    assert_eq!(frame_times, want);
}
