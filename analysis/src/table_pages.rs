//! Parquet pages of one frame's rows, encoded where the frame was analysed.
//!
//! `cells.parquet` and `grains.parquet` carry about 80 bytes per contact. Handing DataFrames to a
//! single table thread made it the bottleneck of `cells analyze` (half the CPU time, one core):
//! polars' `BatchedWriter` tries dictionary encoding on every column and, for floats, first
//! estimates the column's cardinality (HyperLogLog) — only to fall back to plain encoding for
//! physical values, which are all distinct. Here each analysis worker encodes its own frame's
//! columns into compressed Parquet data pages ([`TablePages`], one page per column per frame,
//! through polars' own page encoder), and the table thread only appends whole row groups of such
//! pages to the file ([`crate::tables::ParquetSink::write_pages`]).
//!
//! **Encoding.** DELTA_BINARY_PACKED for the varying integer columns (`k`, `flags`, `id`,
//! `contacts`: consecutive or small, a few bits per value; PLAIN + LZ4 left grains.parquet 33 %
//! larger), PLAIN for the others: the physical columns are f32 values that neither dictionary
//! nor RLE would shrink, and the run-constant columns (`run`, `sides`, `friction`, `seed`, and
//! per frame `frame`, `time`, `strain`) are runs of one repeated value that the page compression
//! reduces to a few bytes (polars' delta encoder costs a few ns a value even on a constant
//! column). Both are standard Parquet encodings (polars and pyarrow read them).
//!
//! **Compression** ([`COMPRESSION`]): LZ4_RAW, the codec `cells analyze` always wrote, the
//! fastest standard Parquet codec (compressing and reading). It shrinks the run-constant columns
//! ~100× and the columns that hold runs of NaN (the ellipse and orientation columns, NaN for
//! k = 3 cells and failed fits) about 2×. The columns of dense physical f32 values (positions,
//! areas, stresses) are stored uncompressed: LZ4 gains nothing on them (on the 400-frame bench
//! file it made them 0.4 % *larger*) and costed ~5 % of the CPU time; zstd (default level)
//! shrank cells.parquet by 15 % for 1.6× the CPU time of the whole analysis. Parquet allows a
//! codec per column chunk, and the files are standard Parquet (format version 1 pages) that
//! polars and pyarrow read.

use polars::prelude::*;
use polars_parquet::write::{
    array_to_columns, compress, to_parquet_schema, CompressedPage, CompressionOptions, Encoding, StatisticsOptions, Version,
    WriteOptions,
};

/// Page compression of `cells.parquet` and `grains.parquet` (see the module docs).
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

/// Encode the rows of `df` (single chunk per column) into pages: the integer columns named in
/// `delta` DELTA_BINARY_PACKED, the others PLAIN; compressed with [`COMPRESSION`] except the
/// columns named in `raw` (stored uncompressed).
pub fn encode(df: &DataFrame, raw: &[&str], delta: &[&str]) -> PolarsResult<TablePages> {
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
                let name = type_.get_field_info().name.as_str();
                let encoding = if delta.contains(&name) && is_integer(array) { Encoding::DeltaBinaryPacked } else { Encoding::Plain };
                let codec = if raw.contains(&name) { CompressionOptions::Uncompressed } else { COMPRESSION };
                for pages in array_to_columns(array, type_.clone(), options, &[encoding])? {
                    let mut col = Vec::with_capacity(1);
                    for page in pages {
                        col.push(compress(page?, Vec::new(), codec)?);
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

fn is_integer(array: &ArrayRef) -> bool {
    use polars::prelude::ArrowDataType as A;
    matches!(
        array.dtype(),
        A::Int8 | A::Int16 | A::Int32 | A::Int64 | A::UInt8 | A::UInt16 | A::UInt32 | A::UInt64
    )
}
