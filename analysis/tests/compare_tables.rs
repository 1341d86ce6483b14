//! Bit-for-bit comparison of two `cells analyze` output directories (schemas, row counts and every
//! value; floats compared by their bits, so NaN = NaN and −0 ≠ +0).
//!
//! Used to check that a speed-up changes no number: run the old and the new binary on the same
//! recording, then
//!
//! ```text
//! CELLS_CMP_A=/tmp/before CELLS_CMP_B=/tmp/after cargo test --release --workspace \
//!     --test compare_tables -- --ignored --nocapture
//! ```
//!
//! With `CELLS_CMP_SORT` set, rows are first sorted (stably) by `run, frame`, for directories
//! holding several runs.
//!
//! The committed fixture is always compared against a fresh analysis of itself through two
//! thread counts (the tables must not depend on the scheduling).

use std::path::Path;

use polars::prelude::*;

fn read(path: &Path) -> DataFrame {
    let f = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    ParquetReader::new(f).finish().unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Differences between two tables, as messages (empty when identical).
fn diff(a: &DataFrame, b: &DataFrame) -> Vec<String> {
    let mut out = Vec::new();
    if a.schema() != b.schema() {
        out.push(format!("schemas differ:\n{:?}\n{:?}", a.schema(), b.schema()));
        return out;
    }
    if a.height() != b.height() {
        out.push(format!("heights differ: {} vs {}", a.height(), b.height()));
        return out;
    }
    for (ca, cb) in a.columns().iter().zip(b.columns()) {
        let (sa, sb) = (ca.as_materialized_series(), cb.as_materialized_series());
        let bad = match sa.dtype() {
            DataType::Float32 => {
                let (x, y) = (sa.f32().unwrap(), sb.f32().unwrap());
                x.iter().zip(y.iter()).position(|(p, q)| p.map(f32::to_bits) != q.map(f32::to_bits))
            }
            DataType::Float64 => {
                let (x, y) = (sa.f64().unwrap(), sb.f64().unwrap());
                x.iter().zip(y.iter()).position(|(p, q)| p.map(f64::to_bits) != q.map(f64::to_bits))
            }
            _ => {
                if sa.equals_missing(sb) {
                    None
                } else {
                    Some((0..sa.len()).find(|&i| sa.get(i).unwrap() != sb.get(i).unwrap()).unwrap_or(0))
                }
            }
        };
        if let Some(row) = bad {
            out.push(format!("column {}: first difference at row {row}: {:?} vs {:?}", sa.name(), sa.get(row), sb.get(row)));
        }
    }
    out
}

fn compare_dirs(a: &Path, b: &Path) {
    let mut problems = Vec::new();
    for table in ["cells", "frames", "grains"] {
        let (pa, pb) = (a.join(format!("{table}.parquet")), b.join(format!("{table}.parquet")));
        match (pa.exists(), pb.exists()) {
            (false, false) => continue,
            (true, true) => {}
            _ => {
                problems.push(format!("{table}.parquet exists in only one directory"));
                continue;
            }
        }
        let (mut da, mut db) = (read(&pa), read(&pb));
        if std::env::var_os("CELLS_CMP_SORT").is_some() {
            // several runs per directory: rows of different runs interleave by flushed batch
            let by = |d: &DataFrame| {
                d.sort(["run", "frame"], SortMultipleOptions::default().with_maintain_order(true)).unwrap()
            };
            (da, db) = (by(&da), by(&db));
        }
        eprintln!("{table}: {} rows x {} columns", da.height(), da.width());
        problems.extend(diff(&da, &db).into_iter().map(|m| format!("{table}: {m}")));
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
#[ignore = "compares two directories named by CELLS_CMP_A and CELLS_CMP_B"]
fn directories_are_identical() {
    let a = std::env::var("CELLS_CMP_A").expect("set CELLS_CMP_A");
    let b = std::env::var("CELLS_CMP_B").expect("set CELLS_CMP_B");
    compare_dirs(Path::new(&a), Path::new(&b));
}

#[test]
fn fixture_tables_do_not_depend_on_the_thread_count() {
    let exe = env!("CARGO_BIN_EXE_cells");
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/data/tiny_n6.mcap");
    let tmp = tempfile::tempdir().unwrap();
    for threads in ["1", "2"] {
        let out = tmp.path().join(threads);
        let st = std::process::Command::new(exe)
            .args(["analyze", fixture.to_str().unwrap(), "--out", out.to_str().unwrap(), "--threads", threads])
            .output()
            .unwrap();
        assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    }
    compare_dirs(&tmp.path().join("1"), &tmp.path().join("2"));
    // the row groups too are set by the file alone (the flushes near its end included)
    for table in ["cells", "frames", "grains"] {
        let [a, b] = ["1", "2"].map(|t| std::fs::read(tmp.path().join(t).join(format!("{table}.parquet"))).unwrap());
        assert!(a == b, "{table}.parquet differs between 1 and 2 threads");
    }
}
