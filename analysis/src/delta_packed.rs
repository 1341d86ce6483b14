//! DELTA_BINARY_PACKED encoding of the small-integer table columns (`k`, `flags`, `id`,
//! `contacts`), byte for byte as polars-parquet 0.55 writes it.
//!
//! polars' encoder is only reachable through its generic array path (a `UInt32Chunked` built per
//! column, `array_to_columns`, an `i64` iterator chain), which cost several times the encoding
//! itself per frame. [`encode`] is that encoder written out for a slice: one block of 256 values
//! with a single miniblock, the deltas minus the block's minimum bit-packed least significant
//! bit first. It reproduces polars' output exactly, down to the padding of the last block,
//! which polars fills from a reused buffer with the deltas of the previous block (a reader
//! ignores those bits; the test in this module checks every byte against polars).

/// Values per block; one miniblock per block.
const BLOCK: usize = 256;

/// Unsigned LEB128 (the block header fields; also the run headers of [`crate::float_nulls`]).
pub(crate) fn uleb128(out: &mut Vec<u8>, mut v: u64) {
    loop {
        let byte = (v as u8) & 0x7f;
        v >>= 7;
        if v == 0 {
            out.push(byte);
            return;
        }
        out.push(byte | 0x80);
    }
}

/// Zigzag LEB128 (the first value and each block's minimum delta).
fn zigzag(out: &mut Vec<u8>, v: i64) {
    uleb128(out, ((v << 1) ^ (v >> 63)) as u64);
}

/// The value polars encodes: a UInt32 column is Parquet INT32, so the u32 is reinterpreted as
/// an i32 before it is widened.
#[inline]
fn int32<T: Into<u32>>(v: T) -> i64 {
    i64::from(v.into() as i32)
}

/// Append the DELTA_BINARY_PACKED bytes of `values` (a UInt32 column) to `out`.
#[multiversion::multiversion(targets("x86_64+avx2+bmi1+bmi2+fma+lzcnt+popcnt+movbe+f16c"))]
pub fn encode<T: Copy + Into<u32>>(values: &[T], out: &mut Vec<u8>) {
    uleb128(out, BLOCK as u64);
    uleb128(out, 1);
    uleb128(out, values.len() as u64);
    let first = values.first().map_or(0, |&v| int32(v));
    zigzag(out, first);
    // kept from block to block: the padding after a short last block is the previous block's
    // deltas, as in polars
    let mut deltas = [0u64; BLOCK];
    let mut raw = [0i64; BLOCK];
    let mut prev = first;
    for block in values.get(1..).unwrap_or(&[]).chunks(BLOCK) {
        let (mut min, mut max) = (i64::MAX, i64::MIN);
        for (r, &v) in raw.iter_mut().zip(block) {
            let v = int32(v);
            let d = v.wrapping_sub(prev);
            min = min.min(d);
            max = max.max(d);
            *r = d;
            prev = v;
        }
        for (d, &r) in deltas.iter_mut().zip(&raw[..block.len()]) {
            *d = r.wrapping_sub(min) as u64;
        }
        let bits = 64 - max.abs_diff(min).leading_zeros() as usize;
        zigzag(out, min);
        out.push(bits as u8);
        if bits > 0 {
            out.reserve(BLOCK / 8 * bits);
            for pack in deltas.chunks_exact(64) {
                pack64(pack, bits, out);
            }
        }
    }
}

/// Bit-pack 64 values with `bits` (1..=64) bits each into `bits` little-endian words, least
/// significant bit first.
fn pack64(input: &[u64], bits: usize, out: &mut Vec<u8>) {
    if bits < 64 && input.iter().fold(0, |a, &x| a | x) >> bits == 0 {
        // every value fits: plain LSB-first packing, which is what polars' packer computes then
        let mut words = [0u64; 64];
        for (i, &x) in input.iter().enumerate() {
            let (w, off) = (i * bits / 64, i * bits % 64);
            words[w] |= x << off;
            if off + bits > 64 {
                words[w + 1] |= x >> (64 - off);
            }
        }
        for w in &words[..bits] {
            out.extend_from_slice(&w.to_le_bytes());
        }
    } else {
        pack64_unmasked(input, bits, out);
    }
}

/// [`pack64`] for values that may not fit in `bits` (the stale padding of a last block), with
/// the register arithmetic of polars' unrolled packer: values are OR-ed in unmasked.
fn pack64_unmasked(input: &[u64], bits: usize, out: &mut Vec<u8>) {
    let mut push = |w: u64| out.extend_from_slice(&w.to_le_bytes());
    let mut reg = input[0];
    if bits == 64 {
        push(reg);
    }
    for (i, &x) in input.iter().enumerate().take(63).skip(1) {
        let inner = (i * bits) % 64;
        let remaining = 64 - inner;
        reg = if inner > 0 { reg | (x << inner) } else { x };
        if remaining <= bits {
            push(reg);
            if remaining < bits {
                reg = x >> remaining;
            }
        }
    }
    let x = input[63];
    reg = if bits < 64 { reg | (x << (64 - bits)) } else { x };
    push(reg);
}

#[cfg(test)]
mod tests {
    use super::*;
    use polars::prelude::*;
    use polars_parquet::write::{array_to_columns, CompressionOptions, Encoding, Page, ParquetType, StatisticsOptions, Version, WriteOptions};
    use proptest::prelude::*;

    /// polars' page body for `values` (definition levels stripped); polars writes no page for
    /// no value, so neither does the table encoder: the empty slice gets our bytes back.
    fn polars_bytes(values: &[u32]) -> Vec<u8> {
        if values.is_empty() {
            return ours(values);
        }
        let schema = Schema::from_iter([Field::new("k".into(), DataType::UInt32)]);
        let parquet = polars_parquet::write::to_parquet_schema(&schema.to_arrow(CompatLevel::newest())).unwrap();
        let ParquetType::PrimitiveType(t) = parquet.fields()[0].clone() else { unreachable!() };
        let options = WriteOptions { statistics: StatisticsOptions::empty(), version: Version::V1, compression: CompressionOptions::Uncompressed, data_page_size: None };
        let ca = UInt32Chunked::from_slice(PlSmallStr::EMPTY, values);
        let mut pages = array_to_columns(&ca.chunks()[0], ParquetType::PrimitiveType(t), options, &[Encoding::DeltaBinaryPacked]).unwrap();
        let Page::Data(page) = pages.pop().unwrap().next().unwrap().unwrap() else { unreachable!() };
        let buf = page.buffer().to_vec();
        let levels = 4 + u32::from_le_bytes(buf[..4].try_into().unwrap()) as usize;
        buf[levels..].to_vec()
    }

    fn ours(values: &[u32]) -> Vec<u8> {
        let mut out = Vec::new();
        encode(values, &mut out);
        out
    }

    #[test]
    fn edge_lengths_and_widths() {
        for n in [0usize, 1, 2, 255, 256, 257, 258, 513, 600, 1000] {
            for scale in [0u32, 1, 7, 300, 1 << 20, u32::MAX] {
                let v: Vec<u32> = (0..n as u32).map(|i| i.wrapping_mul(2654435761) % scale.max(1) * u32::from(scale > 0)).collect();
                assert_eq!(ours(&v), polars_bytes(&v), "n {n} scale {scale}");
                let ramp: Vec<u32> = (0..n as u32).map(|i| i.wrapping_mul(scale)).collect();
                assert_eq!(ours(&ramp), polars_bytes(&ramp), "ramp n {n} scale {scale}");
            }
        }
    }

    #[test]
    fn every_bit_width_packs_as_polars_does() {
        // deltas of every width from 0 to 33 bits (the constant-width packers and the general one)
        for w in 0..=32u32 {
            let mask = if w == 32 { u32::MAX } else { (1u32 << w) - 1 };
            let v: Vec<u32> = (0..600u32).map(|i| i.wrapping_mul(2654435761).rotate_left(i % 7) & mask).collect();
            assert_eq!(ours(&v), polars_bytes(&v), "width {w}");
        }
    }

    proptest! {
        #[test]
        fn bytes_are_polars_bytes(v in proptest::collection::vec(0u32..40, 0..1500), big in proptest::collection::vec(any::<u32>(), 0..700)) {
            prop_assert_eq!(ours(&v), polars_bytes(&v));
            prop_assert_eq!(ours(&big), polars_bytes(&big));
            let mut mixed = big.clone();
            mixed.extend(&v);
            prop_assert_eq!(ours(&mixed), polars_bytes(&mixed));
        }
    }
}
