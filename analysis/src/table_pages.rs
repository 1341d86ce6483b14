//! Parquet pages of one frame's rows, encoded where the frame was analysed.
//!
//! `cells.parquet` and `grains.parquet` carry about 80 bytes per contact. Handing DataFrames to a
//! single table thread made it the bottleneck of `cells analyze` (half the CPU time, one core):
//! polars' `BatchedWriter` tries dictionary encoding on every column and, for floats, first
//! estimates the column's cardinality (HyperLogLog) — only to fall back to plain encoding for
//! physical values, which are all distinct. Here each analysis worker encodes its own frame's
//! columns into compressed Parquet data pages ([`TablePages`], one page per column per frame),
//! and the worker writing the tables only appends whole row groups of such pages to the file
//! (`ParquetSink::write_pages` in [`crate::tables`]). The pages are written straight from the
//! analysis columns ([`TableLayout::encode`]: format version 1 data pages of optional columns,
//! as polars writes them, uncompressed but for the constant columns, whose LZ4 block is written
//! directly: `constant_page`); building a DataFrame per frame and running it
//! through polars' generic array encoder cost more than the encoding itself.
//!
//! **Encoding.** DELTA_BINARY_PACKED for the varying integer columns (`k`, `flags`, `id`,
//! `contacts`: consecutive or small, a few bits per value; PLAIN + LZ4 left grains.parquet 33 %
//! larger; written by [`crate::delta_packed`], polars' encoder without its array path), PLAIN for
//! the others: the physical columns are f32 values that neither dictionary
//! nor RLE would shrink, and the run-constant columns (`run`, `sides`, `friction`, `seed`, and
//! per frame `frame`, `time`, `strain`) are runs of one repeated value that the page compression
//! reduces to a few bytes (polars' delta encoder costs a few ns a value even on a constant
//! column). Both are standard Parquet encodings (polars and pyarrow read them).
//!
//! **Nulls.** A NaN in a Float32 column (an undefined value) is written as a null
//! ([`float_nulls`]: definition levels, then only the defined values); a column without NaN
//! gets the same bytes as before nulls.
//!
//! **Compression.** Only the run-constant columns are compressed: LZ4_RAW ([`COMPRESSION`], the
//! fastest standard Parquet codec), which shrinks them ~100× (`constant_page` writes their LZ4
//! block directly). The other pages are stored uncompressed:
//! * the Float32 columns: LZ4 gains nothing on dense physical values (on the 400-frame bench
//!   file it made them 0.4 % *larger*) and cost ~5 % of the CPU time; zstd (default level)
//!   shrank cells.parquet by 15 % for 1.6× the CPU time of the whole analysis. (Until session
//!   10 the ellipse and orientation columns held NaN for k = 3 cells and were LZ4-compressed,
//!   at ~40 instructions a value.)
//! * the delta-packed integer and the boolean columns (since session 15): LZ4 shrank them
//!   little, as delta packing already stores a few bits a value. Without it cells.parquet grows
//!   0.7 % and grains.parquet 1.4 % on the bench file, and `cells analyze` takes 1.3 % less CPU
//!   time.
//!
//! Parquet allows a codec per column chunk, and the files are standard Parquet (format version
//! 1 pages) that polars and pyarrow read. frames.parquet, a row per frame, is LZ4-compressed
//! whole ([`encode`]).

use polars::prelude::*;
use polars_parquet::parquet::metadata::Descriptor;
use polars_parquet::parquet::compression::Compression;
use polars_parquet::parquet::page::{CompressedDataPage, DataPage, DataPageHeader, DataPageHeaderV1};
use polars_parquet::parquet::schema::types::PrimitiveType;
use polars_parquet::parquet::CowBuffer;
use polars_parquet::write::{
    array_to_columns, compress, to_parquet_schema, write_def_levels, CompressedPage, CompressionOptions, Encoding, Page, ParquetType,
    StatisticsOptions, Version, WriteOptions,
};

use crate::{delta_packed, float_nulls};

/// Page compression of the run-constant columns and of frames.parquet (see the module docs).
pub const COMPRESSION: CompressionOptions = CompressionOptions::Lz4Raw;

/// One frame's rows of one table as compressed Parquet data pages.
pub struct TablePages {
    /// Schema of the rows (the same for every frame of a table).
    pub schema: SchemaRef,
    /// Number of rows.
    pub rows: usize,
    /// Pages per column, in schema order (empty when `rows` is 0).
    pub columns: Vec<Vec<CompressedPage>>,
}

/// One column of a frame's rows, borrowed from the analysis outputs, as [`TableLayout::encode`]
/// writes it.
#[derive(Clone, Copy, Debug)]
pub enum Values<'a> {
    /// One value on every row (run-constant and frame-constant columns): PLAIN.
    Str(&'a str),
    U32(u32),
    U64(u64),
    F64(f64),
    /// Varying small integers: DELTA_BINARY_PACKED.
    Delta(&'a [u32]),
    DeltaU16(&'a [u16]),
    /// Flags: PLAIN (bit-packed).
    Bool(&'a [bool]),
    /// Physical values, stored as Float32 (rounded from f64, as `as f32` does): PLAIN, NaN as
    /// null ([`float_nulls`]).
    F32(&'a [f64]),
}

/// A table's fixed layout: its schema and, per column, the Parquet type.
/// Encoding a frame's rows with it writes the pages straight from the analysis columns: no
/// DataFrame, no intermediate arrays (building those and encoding them through the generic
/// array path cost more than the encoding itself).
pub struct TableLayout {
    schema: SchemaRef,
    types: Vec<PrimitiveType>,
}

impl TableLayout {
    /// The layout of `schema` (pages uncompressed but for the one-value columns, LZ4: see the
    /// module docs).
    pub fn new(schema: Schema) -> PolarsResult<TableLayout> {
        let parquet = to_parquet_schema(&schema.to_arrow(CompatLevel::newest()))?;
        let mut types = Vec::with_capacity(schema.len());
        for field in parquet.fields() {
            let ParquetType::PrimitiveType(t) = field else {
                polars_bail!(ComputeError: "frame table: nested column {}", field.get_field_info().name);
            };
            types.push(t.clone());
        }
        Ok(TableLayout { schema: SchemaRef::new(schema), types })
    }

    /// Encode `rows` rows given column by column in schema order (slices of length `rows`).
    pub fn encode(&self, rows: usize, columns: &[Values]) -> PolarsResult<TablePages> {
        if columns.len() != self.types.len() {
            polars_bail!(ComputeError: "frame table: {} column(s) for {} in the schema", columns.len(), self.types.len());
        }
        let mut out = Vec::new();
        if rows > 0 {
            out.reserve(columns.len());
            for (values, t) in columns.iter().zip(&self.types) {
                // a column keeps one codec in every frame (Parquet wants one per column chunk,
                // and a row group holds the pages of several frames): LZ4 for the one-value
                // columns, also where their page is too short for `constant_page`, and none
                // for the others
                let page = match constant(*values) {
                    Some(one) if rows >= 16 && one.len() <= u16::MAX as usize => constant_page(rows, &one, t)?,
                    Some(_) => compress(page(rows, *values, t)?, Vec::new(), COMPRESSION)?,
                    None => compress(page(rows, *values, t)?, Vec::new(), CompressionOptions::Uncompressed)?,
                };
                out.push(vec![page]);
            }
        }
        Ok(TablePages { schema: self.schema.clone(), rows, columns: out })
    }
}

/// One data page (format version 1, the optional column's definition levels first: all set).
/// PLAIN pages, and DELTA_BINARY_PACKED ones through [`delta_packed`] (polars' encoder, byte for
/// byte, without its generic array path).
fn page(rows: usize, values: Values, t: &PrimitiveType) -> PolarsResult<Page> {
    let check = |len: usize| {
        if len == rows {
            Ok(())
        } else {
            Err(PolarsError::ComputeError(format!("frame table: column {} has {len} values for {rows} rows", t.field_info.name).into()))
        }
    };
    let mut buf = Vec::new();
    if let Values::F32(v) = values {
        check(v.len())?;
        // NaN → null: the definition levels are written with the values
        float_nulls::encode(v, &mut buf);
        return Ok(data_page(rows, Encoding::Plain, buf, t));
    }
    write_def_levels(&mut buf, true, None, rows, Version::V1)?;
    let repeat = |buf: &mut Vec<u8>, bytes: &[u8]| {
        buf.reserve(rows * bytes.len());
        for _ in 0..rows {
            buf.extend_from_slice(bytes);
        }
    };
    match values {
        Values::Str(v) => {
            let mut one = (v.len() as u32).to_le_bytes().to_vec();
            one.extend_from_slice(v.as_bytes());
            repeat(&mut buf, &one);
        }
        Values::U32(v) => repeat(&mut buf, &v.to_le_bytes()),
        Values::U64(v) => repeat(&mut buf, &v.to_le_bytes()),
        Values::F64(v) => repeat(&mut buf, &v.to_le_bytes()),
        Values::Delta(v) => {
            check(v.len())?;
            delta_packed::encode(v, &mut buf);
            return Ok(data_page(rows, Encoding::DeltaBinaryPacked, buf, t));
        }
        Values::DeltaU16(v) => {
            check(v.len())?;
            delta_packed::encode(v, &mut buf);
            return Ok(data_page(rows, Encoding::DeltaBinaryPacked, buf, t));
        }
        Values::Bool(v) => {
            check(v.len())?;
            // bit-packed, least significant bit first
            buf.extend(v.chunks(8).map(|c| c.iter().enumerate().fold(0u8, |b, (i, &x)| b | (x as u8) << i)));
        }
        Values::F32(_) => {} // written above, with its own definition levels
    }
    Ok(data_page(rows, Encoding::Plain, buf, t))
}

/// A V1 data page of `rows` values in `encoding` (the bytes `buf`: definition levels, values).
fn data_page(rows: usize, encoding: Encoding, buf: Vec<u8>, t: &PrimitiveType) -> Page {
    let header = page_header(rows, encoding);
    Page::Data(DataPage::new(header, CowBuffer::Owned(buf), Descriptor { primitive_type: t.clone(), max_def_level: 0, max_rep_level: 0 }, rows))
}

/// The header of a V1 data page of `rows` values in `encoding`, without statistics.
fn page_header(rows: usize, encoding: Encoding) -> DataPageHeader {
    DataPageHeader::V1(DataPageHeaderV1 {
        num_values: rows as i32,
        encoding: encoding.into(),
        definition_level_encoding: Encoding::Rle.into(),
        repetition_level_encoding: Encoding::Rle.into(),
        statistics: None,
    })
}

/// The PLAIN bytes of the value of a constant column.
fn constant(values: Values) -> Option<Vec<u8>> {
    Some(match values {
        Values::Str(v) => {
            let mut one = (v.len() as u32).to_le_bytes().to_vec();
            one.extend_from_slice(v.as_bytes());
            one
        }
        Values::U32(v) => v.to_le_bytes().to_vec(),
        Values::U64(v) => v.to_le_bytes().to_vec(),
        Values::F64(v) => v.to_le_bytes().to_vec(),
        _ => return None,
    })
}

/// The LZ4_RAW page of a constant column (`rows` ≥ 16 copies of the PLAIN bytes `one`, at most
/// 65535 of them: an LZ4 match offset is 16 bits), with
/// the LZ4 block written directly instead of searched for: the page is the definition levels
/// D and `one` repeated, i.e. the literals D + `one`, one match of the period |one| up to the
/// last 12 bytes, and those 12 as literals (the LZ4 block format ends with at least 5 literal
/// bytes and starts its last match at least 12 bytes before the end). Compressing the
/// repeated bytes instead cost more than all other page work of a frame together.
fn constant_page(rows: usize, one: &[u8], t: &PrimitiveType) -> PolarsResult<CompressedPage> {
    const TAIL: usize = 12;
    let mut head = Vec::new();
    write_def_levels(&mut head, true, None, rows, Version::V1)?;
    let levels = head.len();
    head.extend_from_slice(one);
    let total = levels + rows * one.len();
    let (lit, period) = (head.len(), one.len());
    // rows ≥ 16 copies: the match covers at least 15 periods minus the tail, well above LZ4's 4
    let matched = total - TAIL - lit;
    // an LZ4 length: 4 bits in the token, the rest in 255-bytes
    let ext = |out: &mut Vec<u8>, mut n: usize| {
        while n >= 255 {
            out.push(255);
            n -= 255;
        }
        out.push(n as u8);
    };
    let mut block = Vec::with_capacity(lit + 32);
    let (ml, ll) = (matched - 4, lit);
    block.push(((ll.min(15) as u8) << 4) | ml.min(15) as u8);
    if ll >= 15 {
        ext(&mut block, ll - 15);
    }
    block.extend_from_slice(&head);
    block.extend_from_slice(&(period as u16).to_le_bytes());
    if ml >= 15 {
        ext(&mut block, ml - 15);
    }
    block.push((TAIL as u8) << 4);
    block.extend((total - TAIL..total).map(|i| one[(i - levels) % period]));
    let header = page_header(rows, Encoding::Plain);
    let descriptor = Descriptor { primitive_type: t.clone(), max_def_level: 0, max_rep_level: 0 };
    Ok(CompressedPage::Data(CompressedDataPage::new(header, CowBuffer::Owned(block), Compression::Lz4Raw, total, descriptor, rows)))
}

/// Encode the rows of a DataFrame (single chunk per column; frames.parquet, a row per frame)
/// into PLAIN pages compressed with [`COMPRESSION`].
pub fn encode(df: &DataFrame) -> PolarsResult<TablePages> {
    let schema = df.schema().clone();
    let rows = df.height();
    let mut columns = Vec::new();
    if rows > 0 {
        let parquet = to_parquet_schema(&schema.to_arrow(CompatLevel::newest()))?;
        let options = WriteOptions {
            statistics: StatisticsOptions::empty(),
            version: Version::V1,
            compression: COMPRESSION,
            data_page_size: None,
        };
        columns.reserve(df.width());
        for batch in df.iter_chunks(CompatLevel::newest(), false) {
            for (array, type_) in batch.columns().iter().zip(parquet.fields()) {
                for pages in array_to_columns(array, type_.clone(), options, &[Encoding::Plain])? {
                    let mut col = Vec::with_capacity(1);
                    for page in pages {
                        col.push(compress(page?, Vec::new(), COMPRESSION)?);
                    }
                    columns.push(col);
                }
            }
        }
        if columns.len() != df.width() {
            polars_bail!(ComputeError: "frame table: {} chunk(s) for {} column(s)", columns.len(), df.width());
        }
    }
    Ok(TablePages { schema, rows, columns })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Write the pages as one row group the way `cells analyze` does (no statistics) and read
    /// the file back.
    fn round_trip(schema: &Schema, pages: TablePages) -> DataFrame {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.parquet");
        let mut w = ParquetWriter::new(std::fs::File::create(&path).unwrap())
            .with_statistics(polars::prelude::StatisticsOptions::empty())
            .batched(schema)
            .unwrap();
        w.write_row_group(pages.rows as u64, &pages.columns).unwrap();
        w.finish().unwrap();
        ParquetReader::new(std::fs::File::open(&path).unwrap()).finish().unwrap()
    }

    #[test]
    fn pages_read_back_as_the_values() {
        let schema = Schema::from_iter([
            Field::new("run".into(), DataType::String),
            Field::new("n".into(), DataType::UInt32),
            Field::new("t".into(), DataType::Float64),
            Field::new("k".into(), DataType::UInt32),
            Field::new("f".into(), DataType::UInt32),
            Field::new("b".into(), DataType::Boolean),
            Field::new("x".into(), DataType::Float32),
        ]);
        let layout = TableLayout::new(schema.clone()).unwrap();
        let (k, f, b, x) = ([3u32, 4, 5, 300, 7, 3, 3, 9, 12], [0u16, 4, 4, 32, 0, 0, 1, 0, 8], [true, false, true, true, false, false, false, true, true], [0.1f64, -2.5, f64::NAN, 1e-30, 3.0, -0.0, 7.25, 1e38, 0.3]);
        let cols = [Values::Str("run-a"), Values::U32(64), Values::F64(0.125), Values::Delta(&k), Values::DeltaU16(&f), Values::Bool(&b), Values::F32(&x)];
        let df = round_trip(&schema, layout.encode(9, &cols).unwrap());
        assert_eq!(df.schema(), &SchemaRef::new(schema));
        let col = |n: &str| df.column(n).unwrap().as_materialized_series().clone();
        assert!(col("run").str().unwrap().iter().all(|s| s == Some("run-a")));
        assert!(col("n").u32().unwrap().iter().all(|v| v == Some(64)));
        assert!(col("t").f64().unwrap().iter().all(|v| v == Some(0.125)));
        assert_eq!(col("k").u32().unwrap().iter().flatten().collect::<Vec<_>>(), k);
        assert_eq!(col("f").u32().unwrap().iter().flatten().collect::<Vec<_>>(), f.map(u32::from));
        assert_eq!(col("b").bool().unwrap().iter().flatten().collect::<Vec<_>>(), b);
        let xs: Vec<Option<u32>> = col("x").f32().unwrap().iter().map(|v| v.map(f32::to_bits)).collect();
        assert_eq!(xs, x.map(|v| (!v.is_nan()).then(|| (v as f32).to_bits())), "NaN reads back as null, the rest as its f32 bits");
    }

    /// Through polars' own reader: nulls in place for sparse (RLE levels) and dense (bit-packed)
    /// NaN, lengths around the group of 8 and past a one-byte run header.
    #[test]
    fn float_pages_with_nan_read_back_with_nulls_in_place() {
        let schema = Schema::from_iter([Field::new("x".into(), DataType::Float32), Field::new("y".into(), DataType::Float32)]);
        let layout = TableLayout::new(schema.clone()).unwrap();
        for rows in [1, 7, 8, 9, 17, 64, 65, 513, 5000] {
            let sparse: Vec<f64> = (0..rows).map(|i| if i % 97 == 5 { f64::NAN } else { i as f64 * 0.37 - 5.0 }).collect();
            let dense: Vec<f64> = (0..rows).map(|i| if i % 3 != 1 { f64::NAN } else { 1e-4 * i as f64 }).collect();
            let df = round_trip(&schema, layout.encode(rows, &[Values::F32(&sparse), Values::F32(&dense)]).unwrap());
            for (name, want) in [("x", &sparse), ("y", &dense)] {
                let got: Vec<Option<u32>> = df.column(name).unwrap().f32().unwrap().iter().map(|v| v.map(f32::to_bits)).collect();
                let want: Vec<Option<u32>> = want.iter().map(|v| (!v.is_nan()).then(|| (*v as f32).to_bits())).collect();
                assert_eq!(got, want, "{name}, {rows} rows");
            }
        }
    }

    /// Frames of fewer than 16 rows (no constant page: their one-value columns are PLAIN pages)
    /// and of more share a row group: every column chunk must keep one codec (polars refuses to
    /// write "pages within a column chunk compressed with different codecs"; it did for a `tiny`
    /// run at `--min-contacts 3` when only the constant pages kept LZ4).
    #[test]
    fn regression_frames_below_and_above_16_rows_share_a_row_group() {
        let schema = Schema::from_iter([
            Field::new("run".into(), DataType::String),
            Field::new("t".into(), DataType::Float64),
            Field::new("k".into(), DataType::UInt32),
            Field::new("b".into(), DataType::Boolean),
            Field::new("x".into(), DataType::Float32),
        ]);
        let layout = TableLayout::new(schema.clone()).unwrap();
        let mut merged: Option<TablePages> = None;
        let mut want_k = Vec::new();
        for (rows, t) in [(5usize, 0.5), (20, 0.75), (3, 1.0)] {
            let k: Vec<u32> = (0..rows as u32).map(|i| 3 + i % 4).collect();
            let b: Vec<bool> = (0..rows).map(|i| i % 3 == 0).collect();
            let x: Vec<f64> = (0..rows).map(|i| i as f64 * 0.5).collect();
            let p = layout.encode(rows, &[Values::Str("run-a"), Values::F64(t), Values::Delta(&k), Values::Bool(&b), Values::F32(&x)]).unwrap();
            want_k.extend(k);
            match &mut merged {
                None => merged = Some(p),
                Some(m) => {
                    for (dst, src) in m.columns.iter_mut().zip(p.columns) {
                        dst.extend(src);
                    }
                    m.rows += p.rows;
                }
            }
        }
        let df = round_trip(&schema, merged.unwrap());
        assert_eq!(df.height(), 28);
        let col = |n: &str| df.column(n).unwrap().as_materialized_series().clone();
        assert!(col("run").str().unwrap().iter().all(|s| s == Some("run-a")));
        let t: Vec<f64> = col("t").f64().unwrap().iter().flatten().collect();
        assert_eq!(t, [vec![0.5; 5], vec![0.75; 20], vec![1.0; 3]].concat());
        assert_eq!(col("k").u32().unwrap().iter().flatten().collect::<Vec<_>>(), want_k);
    }

    #[test]
    fn constant_pages_of_any_length_read_back() {
        let schema = Schema::from_iter([
            Field::new("run".into(), DataType::String),
            Field::new("n".into(), DataType::UInt32),
            Field::new("t".into(), DataType::Float64),
        ]);
        let layout = TableLayout::new(schema.clone()).unwrap();
        let names = ["r", "a-run-name-longer-than-fifteen-bytes"];
        for rows in [16, 17, 100, 1000, 4321] {
            for name in names {
                let df = round_trip(&schema, layout.encode(rows, &[Values::Str(name), Values::U32(7), Values::F64(-1.5e-3)]).unwrap());
                assert_eq!(df.height(), rows);
                let col = |n: &str| df.column(n).unwrap().as_materialized_series().clone();
                assert!(col("run").str().unwrap().iter().all(|s| s == Some(name)), "{rows} {name}");
                assert!(col("n").u32().unwrap().iter().all(|v| v == Some(7)));
                assert!(col("t").f64().unwrap().iter().all(|v| v == Some(-1.5e-3)));
            }
        }
    }
}
