//! `cells analyze --scene`: the Foxglove scene of the cells, written by the real binary over the
//! committed recording, is a readable record (its `/run` is the run's), has one `SceneUpdate`
//! per analysed frame on the run's time base, and draws exactly the cells of `cells.parquet`:
//! a fan of k triangles per cell and a 48-segment ellipse per cell with a fitted ellipse.

use std::collections::BTreeMap;
use std::process::Command;

use polars::prelude::*;
use prost::Message;
use quadron::load::{Record, RecordReader};
use quadron::record::Topic;
use quadron::scene::fox;

const FIXTURE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/data/tiny_n6.mcap");

fn column<T: PolarsNumericType>(df: &DataFrame, name: &str) -> Vec<T::Native> {
    df.column(name).unwrap().as_materialized_series().unpack::<T>().unwrap().into_no_null_iter().collect()
}

#[test]
fn scene_draws_every_analysed_cell_at_its_frame_time() {
    let dir = tempfile::tempdir().unwrap();
    let (out, scene) = (dir.path().join("an"), dir.path().join("cells.mcap"));
    let st = Command::new(env!("CARGO_BIN_EXE_cells")).arg("analyze").arg(FIXTURE).arg("--out").arg(&out).arg("--scene").arg(&scene).output().unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));

    // Per analysed frame: time, Σ k over cells, cells with an ellipse.
    let df = ParquetReader::new(std::fs::File::open(out.join("cells.parquet")).unwrap()).finish().unwrap();
    let (frame, time, k, alpha) = (column::<UInt64Type>(&df, "frame"), column::<Float64Type>(&df, "time"), column::<UInt32Type>(&df, "k"), df.column("alpha").unwrap().cast(&DataType::Float64).unwrap().f64().unwrap().clone());
    let mut want: BTreeMap<u64, (f64, usize, usize)> = BTreeMap::new();
    for i in 0..frame.len() {
        let e = want.entry(frame[i]).or_insert((time[i], 0, 0));
        e.1 += k[i] as usize;
        e.2 += alpha.get(i).is_some_and(f64::is_finite) as usize;
    }
    let frames = ParquetReader::new(std::fs::File::open(out.join("frames.parquet")).unwrap()).finish().unwrap();
    let analysed = frames.height();
    assert!(want.len() >= 10 && analysed >= want.len(), "{} frames with cells of {analysed}", want.len());

    let rec = RecordReader::open(&scene).unwrap();
    let run = RecordReader::open(FIXTURE).unwrap().run().clone();
    assert_eq!((rec.run().seed, rec.run().sides, rec.run().config_toml.clone()), (run.seed, run.sides, run.config_toml));
    let mut updates = 0;
    let mut matched = 0;
    for m in rec.messages(&[Topic::Scene]) {
        let Record::Scene { log_time, data } = m.unwrap() else { panic!("only /scene was asked for") };
        let u = fox::SceneUpdate::decode(data.as_slice()).unwrap();
        updates += 1;
        let names: Vec<&str> = u.entities.iter().map(|e| e.id.as_str()).collect();
        assert_eq!(names, ["cells", "ellipses"]);
        let tri: usize = u.entities[0].triangles.iter().map(|t| t.points.len()).sum();
        let seg: usize = u.entities[1].lines.iter().map(|l| l.points.len()).sum();
        // The frame of this instant (log time is simulation time in ns).
        match want.iter().find(|(_, w)| quadron::model::time_to_ns(w.0) == log_time) {
            Some((_, &(_, sum_k, ellipses))) => {
                assert_eq!(tri, 3 * sum_k, "t = {log_time} ns: a fan of k triangles per cell");
                assert_eq!(seg, 2 * 48 * ellipses, "t = {log_time} ns: 48 segments per fitted ellipse");
                matched += 1;
            }
            None => assert_eq!((tri, seg), (0, 0), "t = {log_time} ns: cells drawn in a frame without cells"),
        }
    }
    assert_eq!(updates, analysed, "one SceneUpdate per analysed frame");
    assert_eq!(matched, want.len(), "every frame with cells has its scene");
}

#[test]
fn with_two_runs_each_scene_has_its_own_file_and_the_log_names_them() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("first.mcap"), dir.path().join("second.mcap"));
    std::fs::copy(FIXTURE, &a).unwrap();
    std::fs::copy(FIXTURE, &b).unwrap();
    let scene = dir.path().join("cells.mcap");
    let st = Command::new(env!("CARGO_BIN_EXE_cells"))
        .arg("analyze")
        .args([&a, &b])
        .arg("--out")
        .arg(dir.path().join("an"))
        .arg("--scene")
        .arg(&scene)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(st.status.success(), "{err}");
    assert!(!scene.exists(), "two runs do not share one scene file");
    for run in ["first", "second"] {
        let p = dir.path().join(format!("cells-{run}.mcap"));
        assert!(RecordReader::open(&p).unwrap().messages(&[Topic::Scene]).count() > 0, "{} has no scene", p.display());
        assert!(err.contains(&p.display().to_string()), "the log does not name {}: {err}", p.display());
    }
}
