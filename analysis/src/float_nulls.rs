//! Float32 page bodies with undefined values as nulls.
//!
//! The analysis marks an undefined value with NaN: the ellipse and orientation columns (α, θc,
//! Δθ, τ, τ/p) of a k = 3 cell or of a failed fit, the stress of a rattler, and the stress of a
//! grain whose quadron area A_p is not positive and of the cells around it (61 of 172 888 cells
//! of a `paper` run). In the Parquet tables such a value is a **null**: the
//! column's definition level is 0 there and no value is stored. polars and pyarrow aggregates
//! then skip it (a NaN would make `mean()` NaN), and pandas reads it as NaN, as before.
//!
//! [`encode`] writes the body of a format-version-1 PLAIN data page of an optional Float32
//! column: the definition levels (bit width 1, RLE/bit-packed hybrid, after their 4-byte
//! length), then the defined values as little-endian f32 (rounded from f64 as `as f32` does).
//! The levels take the cheaper of two forms:
//!
//! * **no NaN, or few** (fewer than one value in [`SPARSE`]): runs of RLE, one per stretch of
//!   defined or undefined values (a run is a ULEB128 header, length·2, and one byte, the level).
//!   Without NaN this is the single run polars writes (`write_def_levels`), so such pages are
//!   byte for byte what they were before nulls (tested);
//! * **many NaN** (the ellipse columns, NaN for most cells of a packing of triangles): one
//!   bit-packed run of ⌈n/8⌉ groups of 8 levels, least significant bit first (header
//!   ULEB128(groups·2 + 1); the last group padded with 0, the page's value count says where the
//!   levels end), and the values compacted without a branch on the NaN pattern.
//!
//! Before session 10 these values were written as NaN and the NaN-heavy columns LZ4-compressed
//! (≈ 40 instructions a value); see `BENCHMARKS.md` for the cost and sizes of both.

use crate::delta_packed::uleb128;

/// A column with fewer than one NaN in `SPARSE` values gets RLE levels.
pub const SPARSE: usize = 16;

/// Append the page body of the values `v` (NaN → null) to `out`.
#[multiversion::multiversion(targets("x86_64+avx2+bmi1+bmi2+fma+lzcnt+popcnt+movbe+f16c"))]
pub fn encode(v: &[f64], out: &mut Vec<u8>) {
    let undefined: usize = v.iter().map(|x| x.is_nan() as usize).sum();
    let sparse = undefined * SPARSE < v.len();
    // room for the whole body at once (no regrowth, which copies the page): the length, at
    // most two runs of ≤ 11 bytes per NaN plus one (RLE) or ⌈n/8⌉ + 10 bytes (bit-packed), the
    // values (and compact_values' slack)
    let levels_max = if sparse { 22 * undefined + 11 } else { v.len().div_ceil(8) + 10 };
    out.reserve(4 + levels_max + 4 * (v.len() + 1));
    let len_at = out.len();
    out.extend_from_slice(&[0; 4]);
    let stretches = if sparse { rle_levels(v, undefined, out) } else { bit_packed_levels(v, out) };
    let levels = (out.len() - len_at - 4) as u32;
    out[len_at..len_at + 4].copy_from_slice(&levels.to_le_bytes());
    if sparse {
        for (a, b) in stretches {
            put_values(out, &v[a..b]);
        }
    } else {
        compact_values(v, out);
    }
}

/// The values of `v` as f32, appended to `out` (no NaN in `v`).
///
/// Written into the spare capacity, value by value as unaligned f32 stores: the compiler packs
/// the conversions and the stores (`cvtpd2ps`, two values an instruction on x86-64's baseline),
/// and the bytes are neither zero-filled first nor length-checked per value.
fn put_values(out: &mut Vec<u8>, v: &[f64]) {
    out.reserve(4 * v.len());
    let start = out.len();
    let dst = out.spare_capacity_mut()[..4 * v.len()].as_mut_ptr() as *mut f32;
    for (i, &x) in v.iter().enumerate() {
        // SAFETY: dst has room for v.len() f32 (4 · v.len() bytes, reserved above); the
        // stores are unaligned ones, as a Vec<u8> promises no alignment
        unsafe { dst.add(i).write_unaligned(x as f32) };
    }
    // SAFETY: the loop wrote the 4 · v.len() bytes after `start`
    unsafe { out.set_len(start + 4 * v.len()) };
}

/// RLE levels, one run per stretch of defined or undefined values (`undefined` NaN in all);
/// returns the stretches of defined values, [start, end).
#[inline(always)] // in both copies of `encode` (see `crate::cpu`)
fn rle_levels(v: &[f64], undefined: usize, out: &mut Vec<u8>) -> Vec<(usize, usize)> {
    let run = |out: &mut Vec<u8>, len: usize, defined: bool| {
        uleb128(out, (len as u64) << 1);
        out.push(defined as u8);
    };
    // the NaN positions: blocks of 64 values are tested whole (an OR over the block, no early
    // exit, so that it vectorises) and only a block with a NaN is searched
    let mut nan_at = Vec::with_capacity(undefined);
    if undefined > 0 {
        for (b, block) in v.chunks(64).enumerate() {
            if block.iter().fold(false, |any, x| any | x.is_nan()) {
                nan_at.extend(block.iter().enumerate().filter(|(_, x)| x.is_nan()).map(|(i, _)| 64 * b + i));
            }
        }
    }
    let mut defined = Vec::with_capacity(undefined + 1);
    let (mut start, mut k) = (0, 0);
    while k < nan_at.len() {
        let first = nan_at[k];
        let mut last = first;
        while k + 1 < nan_at.len() && nan_at[k + 1] == last + 1 {
            k += 1;
            last += 1;
        }
        k += 1;
        if first > start {
            run(out, first - start, true);
            defined.push((start, first));
        }
        run(out, last + 1 - first, false);
        start = last + 1;
    }
    if start < v.len() {
        run(out, v.len() - start, true);
        defined.push((start, v.len()));
    }
    defined
}

/// One bit-packed run of ⌈n/8⌉ groups of levels (no stretches: the values are compacted by
/// [`compact_values`]).
#[inline(always)] // in both copies of `encode` (see `crate::cpu`)
fn bit_packed_levels(v: &[f64], out: &mut Vec<u8>) -> Vec<(usize, usize)> {
    uleb128(out, (v.len().div_ceil(8) as u64) << 1 | 1);
    let bits = |c: &[f64]| c.iter().enumerate().fold(0u8, |b, (i, x)| b | (!x.is_nan() as u8) << i);
    let mut chunks = v.chunks_exact(8);
    out.extend((&mut chunks).map(|c| bits(c)));
    if !chunks.remainder().is_empty() {
        out.push(bits(chunks.remainder()));
    }
    Vec::new()
}

/// The defined values of `v`, compacted: each value is stored at the write position, which
/// moves on only past a defined one (no branch on the NaN pattern; the store after the last
/// value lands in reserved room and is not kept).
fn compact_values(v: &[f64], out: &mut Vec<u8>) {
    out.reserve(4 * (v.len() + 1));
    let start = out.len();
    let dst = out.spare_capacity_mut()[..4 * (v.len() + 1)].as_mut_ptr() as *mut f32;
    let mut w = 0usize;
    for &x in v {
        // SAFETY: w <= the values seen so far < v.len() + 1, the f32 slots reserved above
        // (unaligned stores: a Vec<u8> promises no alignment)
        unsafe { dst.add(w).write_unaligned(x as f32) };
        w += !x.is_nan() as usize;
    }
    // SAFETY: the defined values were written to the first w slots, in order
    unsafe { out.set_len(start + 4 * w) };
}

#[cfg(test)]
mod tests {
    use super::*;
    use polars_parquet::write::{write_def_levels, Version};

    /// Decode a page body back: levels (RLE/bit-packed hybrid, bit width 1) and values.
    fn decode(body: &[u8], n: usize) -> Vec<Option<f32>> {
        let len = u32::from_le_bytes(body[..4].try_into().unwrap()) as usize;
        let (mut levels, mut p) = (Vec::new(), 4);
        while p < 4 + len {
            let (mut h, mut shift) = (0u64, 0);
            loop {
                let b = body[p];
                p += 1;
                h |= ((b & 0x7f) as u64) << shift;
                shift += 7;
                if b < 0x80 {
                    break;
                }
            }
            if h & 1 == 1 {
                for g in 0..(h >> 1) as usize {
                    levels.extend((0..8).map(|i| body[p + g] >> i & 1 == 1));
                }
                p += (h >> 1) as usize;
            } else {
                levels.extend(std::iter::repeat_n(body[p] == 1, (h >> 1) as usize));
                p += 1;
            }
        }
        assert_eq!(p, 4 + len, "the levels end where their length says");
        levels.truncate(n);
        assert_eq!(levels.len(), n);
        let mut vals = body[p..].chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().unwrap()));
        let out: Vec<Option<f32>> = levels.iter().map(|&d| if d { vals.next() } else { None }).collect();
        assert!(vals.next().is_none(), "no values left over");
        out
    }

    fn want(v: &[f64]) -> Vec<Option<f32>> {
        v.iter().map(|&x| (!x.is_nan()).then_some(x as f32)).collect()
    }

    #[test]
    fn without_nan_the_body_is_what_polars_writes() {
        for n in [1, 7, 8, 9, 63, 64, 65, 1000, 5000] {
            let v: Vec<f64> = (0..n).map(|i| i as f64 * 0.25 - 3.0).collect();
            let mut mine = Vec::new();
            encode(&v, &mut mine);
            let mut polars = Vec::new();
            write_def_levels(&mut polars, true, None, n, Version::V1).unwrap();
            put_values(&mut polars, &v);
            assert_eq!(mine, polars, "{n} values");
        }
    }

    #[test]
    fn nan_becomes_null_in_place_for_sparse_and_dense_columns() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for n in [1, 2, 7, 8, 9, 15, 16, 17, 100, 513, 1030, 5000] {
            for every in [1, 2, 3, 10, 40, 1000] {
                let v: Vec<f64> = (0..n).map(|i| if next() % every == 0 { f64::NAN } else { 1e-3 * i as f64 - 0.5 }).collect();
                let mut body = Vec::new();
                encode(&v, &mut body);
                assert_eq!(decode(&body, n), want(&v), "{n} values, NaN one in {every}");
            }
            // runs at both ends, all undefined
            let mut v = vec![f64::NAN; n];
            assert_eq!(decode(&{ let mut b = Vec::new(); encode(&v, &mut b); b }, n), want(&v));
            v[n - 1] = 2.0;
            assert_eq!(decode(&{ let mut b = Vec::new(); encode(&v, &mut b); b }, n), want(&v));
        }
    }

    #[test]
    fn dense_levels_are_one_bit_packed_run() {
        let v = [1.0, f64::NAN, 2.0, 3.0, f64::NAN, 4.0, 5.0, 6.0, f64::NAN, 7.0];
        let mut b = Vec::new();
        encode(&v, &mut b);
        assert_eq!(u32::from_le_bytes(b[..4].try_into().unwrap()), 3, "header + 2 groups");
        assert_eq!(&b[4..7], &[2 << 1 | 1, 0b1110_1101, 0b0000_0010]);
        assert_eq!(decode(&b, v.len()), want(&v));
        let mut b = Vec::new();
        encode(&vec![f64::NAN; 8 * 200], &mut b);
        assert_eq!(&b[4..6], &[(401 & 0x7f) as u8 | 0x80, (401 >> 7) as u8], "ULEB128 of 200·2 + 1");
        assert_eq!(b.len(), 4 + 2 + 200);
    }

    #[test]
    fn sparse_levels_are_rle_runs() {
        let mut v = vec![0.5; 100];
        v[10] = f64::NAN;
        v[11] = f64::NAN;
        let mut b = Vec::new();
        encode(&v, &mut b);
        // 10 defined, 2 undefined, 88 defined
        assert_eq!(&b[..4], &7u32.to_le_bytes());
        assert_eq!(&b[4..11], &[20, 1, 4, 0, 0xb0, 0x01, 1], "ULEB128(176) takes two bytes");
        assert_eq!(b.len(), 4 + 7 + 4 * 98);
        assert_eq!(decode(&b, 100), want(&v));
    }
}
