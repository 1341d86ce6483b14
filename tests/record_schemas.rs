//! The schemas embedded in a file are exactly those compiled from `schemas/`; unknown schema
//! versions and foreign files are rejected with clear messages.

mod common;

use common::{sample_run, tmp, write_sample};
use prost::Message as _;
use quadron::load::RecordReader;
use quadron::record::{Compression, RecordWriter, WriteOptions};

fn compile_schemas() -> Vec<u8> {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/schemas");
    let files: Vec<String> = std::fs::read_dir(format!("{root}/quadron"))
        .unwrap()
        .map(|e| format!("quadron/{}", e.unwrap().file_name().to_string_lossy()))
        .filter(|f| f.ends_with(".proto"))
        .collect();
    let mut fds = protox::compile(&files, [root]).unwrap();
    fds.file.sort_by(|a, b| a.name.cmp(&b.name));
    fds.encode_to_vec()
}

fn sorted(fds_bytes: &[u8]) -> Vec<u8> {
    let mut fds = prost_types::FileDescriptorSet::decode(fds_bytes).unwrap();
    fds.file.sort_by(|a, b| a.name.cmp(&b.name));
    fds.encode_to_vec()
}

#[test]
fn embedded_schemas_are_the_ones_compiled_from_schemas_dir() {
    let (_d, path) = tmp("schemas.mcap");
    write_sample(&path, Compression::Zstd, 1, 50);
    let bytes = std::fs::read(&path).unwrap();
    let want = compile_schemas();
    let mut seen = std::collections::BTreeSet::new();
    // Read with the mcap crate's own reader, not ours.
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().expect("every channel has a schema");
        assert_eq!(schema.encoding, "protobuf");
        if m.channel.topic == "/scene" {
            assert_eq!(schema.name, "foxglove.SceneUpdate");
            continue;
        }
        assert_eq!(sorted(&schema.data), want, "{}", m.channel.topic);
        assert_eq!(schema.name, format!("quadron.{}", &m.channel.topic[1..2].to_uppercase()) + &m.channel.topic[2..]);
        seen.insert(m.channel.topic.clone());
    }
    assert_eq!(seen.len(), 5, "{seen:?}");
}

#[test]
fn unknown_schema_version_is_rejected_naming_both_versions() {
    let (_d, path) = tmp("v99.mcap");
    let mut run = sample_run();
    run.schema_version = 99;
    let mut w = RecordWriter::create(&path, WriteOptions::default()).unwrap();
    w.write_run(&run).unwrap();
    w.finish().unwrap();
    let err = RecordReader::open(&path).err().expect("must reject").to_string();
    assert!(err.contains("99") && err.contains("version 1") && err.contains("/run"), "{err}");
}

#[test]
fn foreign_and_non_mcap_files_get_clear_errors() {
    let (_d, path) = tmp("foreign.mcap");
    {
        let f = std::fs::File::create(&path).unwrap();
        let mut w = mcap::Writer::new(std::io::BufWriter::new(f)).unwrap();
        let ch = w.add_channel(0, "/imu", "json", &Default::default()).unwrap();
        let h = mcap::records::MessageHeader { channel_id: ch, sequence: 0, log_time: 5, publish_time: 5 };
        w.write_to_known_channel(&h, b"{}").unwrap();
        w.finish().unwrap();
    }
    let err = RecordReader::open(&path).err().expect("must reject").to_string();
    assert!(err.contains("/run") && err.contains("not a quadron recording"), "{err}");

    std::fs::write(&path, b"hello, not an mcap").unwrap();
    let err = RecordReader::open(&path).err().unwrap().to_string();
    assert!(err.contains("not an MCAP file"), "{err}");
    std::fs::write(&path, b"").unwrap();
    let err = RecordReader::open(&path).err().unwrap().to_string();
    assert!(err.contains("empty"), "{err}");
}

#[test]
fn a_file_without_contacts_says_so() {
    let (_d, path) = tmp("nocontacts.mcap");
    let mut w = RecordWriter::create(&path, WriteOptions::default()).unwrap();
    w.write_run(&sample_run()).unwrap();
    w.finish().unwrap();
    let r = RecordReader::open(&path).unwrap();
    let first = r.frames().unwrap().next().expect("an error item");
    let err = first.err().expect("an error").to_string();
    assert!(err.contains("/contacts"), "{err}");
}

#[test]
fn foxglove_layout_plots_only_fields_that_exist() {
    let layout: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/schemas/foxglove_layout.json")).unwrap(),
    )
    .unwrap();
    let fds = prost_types::FileDescriptorSet::decode(quadron::schema::FILE_DESCRIPTOR_SET).unwrap();
    let fields = |msg: &str| -> Vec<String> {
        fds.file
            .iter()
            .flat_map(|f| f.message_type.iter())
            .find(|m| m.name() == msg)
            .map(|m| m.field.iter().map(|f| f.name().to_string()).collect())
            .unwrap_or_default()
    };
    let mut n = 0;
    for (id, panel) in layout["configById"].as_object().unwrap() {
        if !id.starts_with("Plot!") {
            continue;
        }
        for p in panel["paths"].as_array().unwrap() {
            let path = p["value"].as_str().unwrap();
            let (topic, field) = path.split_once('.').unwrap();
            let msg = match topic {
                "/walls" => "Walls",
                "/stats" => "Stats",
                other => panic!("unexpected topic {other}"),
            };
            assert!(fields(msg).contains(&field.to_string()), "{path} is not a field of {msg}");
            n += 1;
        }
    }
    assert!(n >= 6);
    assert!(layout["configById"]["3D!quadron"]["topics"]["/scene"]["visible"].as_bool().unwrap());
}
