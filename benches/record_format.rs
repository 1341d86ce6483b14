//! Record-format benchmark (a bench binary that prints figures; see BENCHMARKS.md).
//!
//! `cargo bench --bench record_format [-- FILE.mcap]`
//!
//! For a frame of 2500 grains and ~6000 contacts (synthetic, or the frames of FILE if given):
//! - encode + compress one analysis frame (`/particles` + `/contacts` + `/walls`), one core;
//! - bytes per contact per frame of the analysis channels with zstd;
//! - reading `/contacts` back into column vectors (contacts/s, one core);
//! - the cost of `/scene` for a reader that asks only for analysis channels, and its share of
//!   the file.

use std::time::Instant;

use quadron::load::{FileInfo, Record, RecordReader};
use quadron::model::synthetic::synthetic_frame;
use quadron::model::Frame;
use quadron::record::{Compression, RecordWriter, Topic, WriteOptions};
use quadron::scene::{frame_scene, SceneStyle};

fn frames_from(path: Option<&str>) -> Vec<Frame> {
    match path {
        Some(p) => {
            let r = RecordReader::open(p).expect("open bench input");
            r.frames().unwrap().map(|f| f.unwrap()).collect()
        }
        None => (0..40).map(|k| synthetic_frame(2500, 6000, k, 1)).collect(),
    }
}

fn run() -> quadron::Run {
    quadron::Run { schema_version: quadron::SCHEMA_VERSION, writer: "bench".into(), ..Default::default() }
}

fn main() {
    let arg = std::env::args().skip(1).find(|a| a.ends_with(".mcap"));
    let frames = frames_from(arg.as_deref());
    assert!(!frames.is_empty(), "no frames");
    let grains = frames[0].grain_count();
    let contacts: usize = frames.iter().map(|f| f.contact_count()).sum::<usize>() / frames.len();
    let src = arg.as_deref().unwrap_or("synthetic");
    println!("input: {src}: {} frames, {grains} grains, {contacts} contacts/frame", frames.len());
    let dir = tempfile::tempdir().unwrap();

    for compression in [Compression::Zstd, Compression::Lz4, Compression::None] {
        let path = dir.path().join(format!("{compression:?}.mcap"));
        let reps = 3;
        let mut best = f64::MAX;
        for _ in 0..reps {
            let mut w = RecordWriter::create(&path, WriteOptions { compression, overwrite: true, ..Default::default() }).unwrap();
            w.write_run(&run()).unwrap();
            let t0 = Instant::now();
            for f in &frames {
                w.write_frame(f).unwrap();
            }
            let dt = t0.elapsed().as_secs_f64() / frames.len() as f64;
            w.finish().unwrap();
            best = best.min(dt);
        }
        let reader = RecordReader::open(&path).unwrap();
        let info = FileInfo::read(&reader);
        let analysis: u64 = info
            .channels
            .iter()
            .filter(|c| ["/particles", "/contacts", "/walls"].contains(&c.topic.as_str()))
            .map(|c| c.compressed_bytes)
            .sum();
        let per_contact = analysis as f64 / (frames.len() * contacts) as f64;
        // Read /contacts back into column vectors.
        let mut best_read = f64::MAX;
        let mut n = 0usize;
        for _ in 0..5 {
            let t0 = Instant::now();
            n = 0;
            for m in reader.messages(&[Topic::Contacts]) {
                if let Record::Contacts(c) = m.unwrap() {
                    n += c.i.len();
                }
            }
            best_read = best_read.min(t0.elapsed().as_secs_f64());
        }
        println!(
            "{compression:>5?}: encode+compress {:.2} ms/frame, analysis channels {:.2} B/contact/frame, read /contacts {:.1} M contacts/s",
            best * 1e3,
            per_contact,
            n as f64 / best_read / 1e6
        );
    }

    // The scene: share of the file at one scene per frame (the worst case; the simulator's
    // default display rate is lower), and what it costs an analysis reader.
    let path = dir.path().join("scene.mcap");
    let mut w = RecordWriter::create(&path, WriteOptions { overwrite: true, ..Default::default() }).unwrap();
    w.write_run(&run()).unwrap();
    let style = SceneStyle::default();
    let t0 = Instant::now();
    for f in &frames {
        w.write_frame(f).unwrap();
    }
    let t_frames = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    for f in &frames {
        w.write_scene(f.time(), &frame_scene(f, &style)).unwrap();
    }
    let t_scene = t0.elapsed().as_secs_f64();
    w.finish().unwrap();
    let reader = RecordReader::open(&path).unwrap();
    let info = FileInfo::read(&reader);
    let scene = info.channels.iter().find(|c| c.topic == "/scene").unwrap();
    let t0 = Instant::now();
    let mut msgs = reader.messages(&[Topic::Particles, Topic::Contacts, Topic::Walls]);
    let k = msgs.by_ref().count();
    let t_read = t0.elapsed().as_secs_f64();
    let (read, skipped) = msgs.chunk_counts();
    println!(
        "scene: {:.0} kB/scene compressed, {:.1} % of a file with one scene per frame; building+writing {:.2} ms/scene (frames {:.2} ms)",
        scene.compressed_bytes as f64 / scene.messages as f64 / 1e3,
        100.0 * scene.compressed_bytes as f64 / info.size as f64,
        t_scene / frames.len() as f64 * 1e3,
        t_frames / frames.len() as f64 * 1e3
    );
    println!(
        "analysis read of that file: {k} messages in {:.1} ms, {read} chunks decompressed, {skipped} scene chunks skipped undecompressed",
        t_read * 1e3
    );
}
