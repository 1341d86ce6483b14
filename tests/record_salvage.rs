//! Salvage: a file cut at many offsets, and one with a flipped byte inside a chunk, yields every
//! complete chunk before the damage plus a diagnostic — and never panics.

mod common;

use common::{tmp, write_sample};
use quadron::load::{DamageKind, RecordReader};
use quadron::record::{Compression, Topic};

/// Offsets of the chunks that complete a frame (its `/contacts` and `/walls`), from the intact file's own summary (read with
/// the mcap crate, independently of our reader).
fn frame_chunk_ends(bytes: &[u8]) -> Vec<(u64, u64)> {
    let summary = mcap::read::Summary::read(bytes).unwrap().unwrap();
    let contacts = summary.channels.values().find(|c| c.topic == "/contacts").unwrap().id;
    summary
        .chunk_indexes
        .iter()
        .filter(|ci| ci.message_index_offsets.contains_key(&contacts))
        .map(|ci| (ci.chunk_start_offset, ci.chunk_start_offset + ci.chunk_length))
        .collect()
}

#[test]
fn truncated_files_yield_every_complete_frame_before_the_cut() {
    for compression in [Compression::Zstd, Compression::Lz4] {
        let (dir, path) = tmp("full.mcap");
        let s = write_sample(&path, compression, 8, 200);
        let bytes = std::fs::read(&path).unwrap();
        let chunks = frame_chunk_ends(&bytes);
        assert_eq!(chunks.len(), 8);
        let cut_path = dir.path().join("cut.mcap");
        let footer = mcap::read::footer(&bytes).unwrap();
        let data_end = footer.summary_start as usize - 13; // DataEnd record: 9 + 4 bytes
        let step = (bytes.len() / 97).max(1);
        let mut offsets: Vec<usize> = (0..bytes.len()).step_by(step).collect();
        offsets.extend((0..600).filter(|o| o % 7 == 0)); // header, /run chunk
        offsets.extend(chunks.iter().flat_map(|&(a, b)| [a as usize, b as usize - 1, b as usize]));
        for cut in offsets {
            std::fs::write(&cut_path, &bytes[..cut]).unwrap();
            let reader = match RecordReader::open(&cut_path) {
                Ok(r) => r,
                Err(e) => {
                    // Only a cut before the end of the /run chunk may fail to open.
                    assert!(cut <= chunks[0].0 as usize, "cut at {cut}: {e}");
                    let msg = e.to_string();
                    assert!(msg.contains("MCAP") || msg.contains("/run"), "{msg}");
                    continue;
                }
            };
            let mut frames = reader.frames().unwrap();
            let got: Vec<_> = frames.by_ref().filter_map(|f| f.ok()).collect();
            let complete = chunks.iter().filter(|&&(_, end)| end as usize <= cut).count();
            assert_eq!(got.len(), complete, "cut at {cut} of {}", bytes.len());
            assert_eq!(&got[..], &s.frames[..complete]);
            let damage = frames.damage();
            // Past the data-end record only the summary (an index) is lost: no data damage.
            if cut < data_end {
                assert!(!damage.is_empty(), "cut at {cut}: no diagnostic");
                assert_eq!(damage.last().unwrap().kind, DamageKind::Truncated);
                let text = damage.last().unwrap().to_string();
                assert!(text.contains("truncated") && text.contains("t = "), "{text}");
            }
        }
    }
}

#[test]
fn the_summary_counts_the_frames_and_a_cut_file_has_no_count() {
    let (dir, path) = tmp("full.mcap");
    let s = write_sample(&path, Compression::Zstd, 6, 100);
    let reader = RecordReader::open(&path).unwrap();
    assert_eq!(reader.message_count(Topic::Contacts), Some(6));
    assert_eq!(reader.message_count(Topic::Particles), Some(6));
    // the walls at the stats rate too: three between frames, and one per frame
    assert_eq!(reader.message_count(Topic::Walls), Some(s.walls.len() as u64));
    assert_eq!(reader.message_count(Topic::Run), Some(1));
    // cut inside the summary section: the data is whole, the count is gone
    let bytes = std::fs::read(&path).unwrap();
    let footer = mcap::read::footer(&bytes).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..footer.summary_start as usize + 20]).unwrap();
    let reader = RecordReader::open(&cut).unwrap();
    assert_eq!(reader.message_count(Topic::Contacts), None);
    assert_eq!(reader.frames().unwrap().filter(|f| f.is_ok()).count(), 6);
}

#[test]
fn a_flipped_byte_in_a_chunk_loses_that_chunk_only() {
    let (dir, path) = tmp("flip.mcap");
    let s = write_sample(&path, Compression::Zstd, 6, 200);
    let mut bytes = std::fs::read(&path).unwrap();
    let chunks = frame_chunk_ends(&bytes);
    let (a, b) = chunks[2];
    let mid = ((a + b) / 2) as usize;
    bytes[mid] ^= 0x5a;
    let bad = dir.path().join("bad.mcap");
    std::fs::write(&bad, &bytes).unwrap();

    let reader = RecordReader::open(&bad).unwrap();
    let mut frames = reader.frames().unwrap();
    let got: Vec<_> = frames.by_ref().map(|f| f.unwrap()).collect();
    let want: Vec<_> = s.frames.iter().enumerate().filter(|(k, _)| *k != 2).map(|(_, f)| f.clone()).collect();
    assert_eq!(got, want);
    let damage = frames.damage();
    assert_eq!(damage.len(), 1, "{damage:?}");
    assert_eq!(damage[0].kind, DamageKind::CorruptChunk);
    assert!(damage[0].resumed);
    assert_eq!(damage[0].offset, a);
    let lost = damage[0].lost_time_ns.expect("the chunk header survived");
    assert_eq!(lost.1, (s.frames[2].time() * 1e9).round() as u64);
}

#[test]
fn garbage_never_panics() {
    let (dir, path) = tmp("g.mcap");
    write_sample(&path, Compression::Zstd, 2, 50);
    let bytes = std::fs::read(&path).unwrap();
    let p = dir.path().join("garbage.mcap");
    // Flip bytes all over the file, one at a time, and as many again in the summary section
    // (which `message_count` reads).
    let summary_start = mcap::read::footer(&bytes).unwrap().summary_start as usize;
    let in_summary = (summary_start..bytes.len()).step_by((bytes.len() - summary_start) / 200 + 1);
    let offsets = (8..bytes.len()).step_by(bytes.len() / 200 + 1).chain(in_summary);
    for k in offsets {
        let mut b = bytes.clone();
        b[k] = b[k].wrapping_add(0x81);
        std::fs::write(&p, &b).unwrap();
        if let Ok(r) = RecordReader::open(&p) {
            for f in r.frames().unwrap() {
                let _ = f;
            }
            let _ = quadron::load::FileInfo::read(&r);
            let _ = r.message_count(Topic::Contacts);
        }
    }
}

/// A process killed while a chunk is open leaves that chunk's header as first written (length
/// u64::MAX, zero times); the diagnostic used to print "a chunk of 18446744073709551615 bytes"
/// spanning "t = 0 .. 0 s".
#[test]
fn regression_unfinished_chunk_header_is_reported_as_being_written() {
    let (dir, path) = tmp("full.mcap");
    let s = write_sample(&path, Compression::Zstd, 6, 200);
    let mut bytes = std::fs::read(&path).unwrap();
    let chunks = frame_chunk_ends(&bytes);
    // Make the 4th frame's chunk look unfinished and cut the file inside it.
    let (start, end) = (chunks[3].0 as usize, chunks[3].1 as usize);
    bytes[start + 1..start + 9].copy_from_slice(&u64::MAX.to_le_bytes());
    bytes[start + 9..start + 25].fill(0);
    let cut = dir.path().join("killed.mcap");
    std::fs::write(&cut, &bytes[..(start + end) / 2]).unwrap();
    let reader = RecordReader::open(&cut).unwrap();
    let mut frames = reader.frames().unwrap();
    let got: Vec<_> = frames.by_ref().filter_map(|f| f.ok()).collect();
    assert_eq!(&got[..], &s.frames[..3]);
    let d = frames.damage().last().unwrap();
    assert_eq!(d.kind, DamageKind::Truncated);
    assert_eq!(d.lost_time_ns, None);
    let text = d.to_string();
    assert!(text.contains("still being written") && !text.contains("18446744073709551615") && !text.contains(".. 0.000000 s"), "{text}");
}

/// Regression: opening a directory reported "I/O error on DIR: No such device (os error 19)"
/// (mmap's answer for a directory).
#[test]
fn regression_a_directory_is_reported_as_not_a_recording() {
    let (dir, _) = tmp("unused.mcap");
    let err = RecordReader::open(dir.path()).err().expect("a directory is not a recording");
    assert!(matches!(err, quadron::Error::NotMcap { .. }), "{err:?}");
    assert!(err.to_string().contains("it is a directory"), "{err}");
}
