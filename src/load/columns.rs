//! Decoding the column messages (`/particles`, `/contacts`) with their packed columns copied in
//! bulk.
//!
//! Almost all of a frame's bytes are packed repeated fields: `float` columns (4 bytes a value)
//! and `uint32` / `bool` columns (varints). prost decodes a packed column value by value through
//! a generic merge loop; here a packed column is decoded in one tight loop over its bytes
//! ([`decode_columns`]), and every other field — and any column whose bytes are not what a
//! well-formed packed column holds (length not a multiple of 4, an overlong or cut varint) —
//! goes through prost's own `merge_field`, so the decoded message, and the error on a malformed
//! one, are exactly what `Message::decode` gives.

use prost::encoding::{decode_key, decode_varint, DecodeContext, WireType};
use prost::{DecodeError, Message};

use crate::schema::{Contacts, Particles};

/// A packed column of a message, to append decoded values to.
pub(crate) enum Column<'m> {
    F32(&'m mut Vec<f32>),
    U32(&'m mut Vec<u32>),
    Bool(&'m mut Vec<bool>),
}

impl Column<'_> {
    /// Append the values of a packed column's payload; false (nothing appended) if the payload
    /// is not a well-formed packed column (the caller then leaves it to prost).
    fn extend(self, body: &[u8]) -> bool {
        match self {
            Column::F32(v) => {
                if !body.len().is_multiple_of(4) {
                    return false;
                }
                extend_f32(v, body);
                true
            }
            Column::U32(v) => varints(body, v, |x| x as u32),
            Column::Bool(v) => varints(body, v, |x| x != 0),
        }
    }
}

/// Append the little-endian `f32`s of `body` (a multiple of 4 bytes long).
///
/// On a little-endian target the bytes are the values' memory image, so they are copied in one
/// `memcpy` instead of value by value.
fn extend_f32(v: &mut Vec<f32>, body: &[u8]) {
    let n = body.len() / 4;
    #[cfg(target_endian = "little")]
    {
        let start = v.len();
        v.reserve(n);
        // SAFETY: `reserve` made room for `n` more values after `start`; the `4 n` bytes copied
        // there initialise exactly those values (any bit pattern is a valid f32, and the
        // target's f32 layout is little-endian like the protobuf encoding); the source is a
        // separate borrowed slice, so the regions do not overlap.
        unsafe {
            std::ptr::copy_nonoverlapping(body.as_ptr(), v.as_mut_ptr().add(start).cast::<u8>(), body.len());
            v.set_len(start + n);
        }
    }
    #[cfg(not(target_endian = "little"))]
    v.extend(body.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])));
}

/// Append the varints of `body` (at most 5 bytes each: a uint32 or bool as protobuf writes it),
/// converted by `f` as prost converts the u64 it reads; on anything else, append nothing.
///
/// Varints of one and two bytes (every grain index below 16384, every bool) are read without
/// the general loop. `body.len()` values, an upper bound on the count, are reserved up front and
/// written by index into that spare capacity (not pushed: a push checks the capacity and stores
/// the length every value); the length is set once at the end.
fn varints<T>(body: &[u8], v: &mut Vec<T>, f: impl Fn(u64) -> T) -> bool {
    let start = v.len();
    v.reserve(body.len());
    let out = &mut v.spare_capacity_mut()[..body.len()];
    let mut n = 0;
    let mut i = 0;
    while i < body.len() {
        let b0 = body[i];
        if b0 < 0x80 {
            out[n].write(f(u64::from(b0)));
            n += 1;
            i += 1;
            continue;
        }
        if let Some(&b1) = body.get(i + 1) {
            if b1 < 0x80 {
                out[n].write(f(u64::from(b0 & 0x7f) | u64::from(b1) << 7));
                n += 1;
                i += 2;
                continue;
            }
        }
        let mut x = 0u64;
        let mut shift = 0;
        loop {
            // a cut or overlong varint: nothing appended (the length is still `start`)
            let Some(&b) = body.get(i) else { return false };
            i += 1;
            x |= u64::from(b & 0x7f) << shift;
            if b < 0x80 {
                break;
            }
            shift += 7;
            if shift == 35 {
                return false;
            }
        }
        out[n].write(f(x));
        n += 1;
    }
    // SAFETY: the loop wrote out[0..n], the n slots right after the old length, each once
    // (n ≤ body.len(), as every value takes at least one byte), so the first start + n values
    // are initialised. (On the early returns above nothing is claimed: values written into
    // spare capacity are simply not part of the Vec.)
    unsafe { v.set_len(start + n) };
    true
}

/// Decode a message whose packed columns are named by `column` (field number → column).
pub(crate) fn decode_columns<M: Message + Default>(mut buf: &[u8], column: for<'m> fn(&'m mut M, u32) -> Option<Column<'m>>) -> Result<M, DecodeError> {
    let mut m = M::default();
    let ctx = DecodeContext::default();
    while !buf.is_empty() {
        let (tag, wire_type) = decode_key(&mut buf)?;
        if wire_type == WireType::LengthDelimited {
            if let Some(col) = column(&mut m, tag) {
                let mut b = buf;
                if let Ok(len) = decode_varint(&mut b) {
                    if len <= b.len() as u64 {
                        let (body, rest) = b.split_at(len as usize);
                        if col.extend(body) {
                            buf = rest;
                            continue;
                        }
                    }
                }
            }
        }
        m.merge_field(tag, wire_type, &mut buf, ctx.clone())?;
    }
    Ok(m)
}

/// The packed columns of `/particles` (field numbers of `schemas/quadron/particles.proto`).
pub(crate) fn particles_column(m: &mut Particles, tag: u32) -> Option<Column<'_>> {
    Some(match tag {
        10 => Column::U32(&mut m.id),
        11 => Column::U32(&mut m.sides),
        12 => Column::F32(&mut m.radius),
        13 => Column::F32(&mut m.x),
        14 => Column::F32(&mut m.y),
        15 => Column::F32(&mut m.angle),
        16 => Column::F32(&mut m.vx),
        17 => Column::F32(&mut m.vy),
        18 => Column::F32(&mut m.omega),
        19 => Column::F32(&mut m.mass),
        20 => Column::F32(&mut m.inertia),
        _ => return None,
    })
}

/// The packed columns of `/contacts` (field numbers of `schemas/quadron/contacts.proto`).
pub(crate) fn contacts_column(m: &mut Contacts, tag: u32) -> Option<Column<'_>> {
    Some(match tag {
        10 => Column::U32(&mut m.i),
        11 => Column::U32(&mut m.j),
        12 => Column::F32(&mut m.x),
        13 => Column::F32(&mut m.y),
        14 => Column::F32(&mut m.nx),
        15 => Column::F32(&mut m.ny),
        16 => Column::F32(&mut m.normal_force),
        17 => Column::F32(&mut m.tangential_force),
        18 => Column::F32(&mut m.overlap_area),
        19 => Column::Bool(&mut m.sliding),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn contacts(n: usize, seed: u32) -> Contacts {
        let f = |k: usize| ((k as u32).wrapping_mul(2654435761) ^ seed) as f32 * 1e-7;
        Contacts {
            schema_version: 1,
            frame: 7,
            time: 0.25,
            i: (0..n as u32).map(|k| k * 37).collect(),
            j: (0..n as u32).map(|k| if k % 5 == 0 { u32::MAX - 3 } else { k + 1 }).collect(),
            x: (0..n).map(f).collect(),
            y: (0..n).map(|k| -f(k)).collect(),
            nx: (0..n).map(|k| f(k + 1)).collect(),
            ny: vec![f32::NAN; n],
            normal_force: vec![-0.0; n],
            tangential_force: (0..n).map(|k| f(k) * 3.0).collect(),
            overlap_area: vec![1e-30; n],
            sliding: (0..n).map(|k| k % 3 == 0).collect(),
        }
    }

    fn same(a: &Contacts, b: &Contacts) -> bool {
        // bitwise on the floats (NaN columns)
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        a.i == b.i && a.j == b.j && a.frame == b.frame && a.time == b.time && a.sliding == b.sliding
            && [(&a.x, &b.x), (&a.y, &b.y), (&a.nx, &b.nx), (&a.ny, &b.ny), (&a.normal_force, &b.normal_force), (&a.tangential_force, &b.tangential_force), (&a.overlap_area, &b.overlap_area)]
                .iter()
                .all(|(p, q)| bits(p) == bits(q))
    }

    #[test]
    fn columns_decode_as_prost_decodes_them() {
        for n in [0, 1, 300] {
            let c = contacts(n, 9);
            let bytes = c.encode_to_vec();
            let fast = decode_columns(&bytes, contacts_column).unwrap();
            assert!(same(&fast, &Contacts::decode(&bytes[..]).unwrap()));
            assert!(same(&fast, &c));
        }
        let p = Particles { id: vec![0, 1, 200_000], x: vec![0.5, 1.5, 2.5], phase: 3, ..Default::default() };
        let bytes = p.encode_to_vec();
        assert_eq!(decode_columns(&bytes, particles_column).unwrap(), p);
    }

    proptest! {
        #[test]
        fn damaged_messages_decode_or_fail_as_with_prost(cut in 0usize..2000, flip in 0usize..2000, bit in 0u8..8) {
            let mut bytes = contacts(60, 3).encode_to_vec();
            let k = flip % bytes.len();
            bytes[k] ^= 1 << bit;
            bytes.truncate(cut.min(bytes.len()));
            let fast = decode_columns(&bytes, contacts_column);
            let slow = Contacts::decode(&bytes[..]);
            match (fast, slow) {
                (Ok(a), Ok(b)) => prop_assert!(same(&a, &b)),
                (Err(a), Err(b)) => prop_assert_eq!(a.to_string(), b.to_string()),
                (a, b) => prop_assert!(false, "fast {:?} vs prost {:?}", a.is_ok(), b.is_ok()),
            }
        }
    }
}
