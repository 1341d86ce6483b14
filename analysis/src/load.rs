//! Step 1 — load: a recorded [`Frame`] as validated column slices for the hot path, and as Polars
//! DataFrames for inspection.
//!
//! The hot path never builds row objects: [`FrameView`] borrows the packed `f32` columns of the
//! `/particles` and `/contacts` messages as they were decoded and adds two index columns,
//! `ci` (grain index of `i`) and `cj` (grain index of `j`, or `n + w` for wall `w`, with
//! `w = j − WALL_BOTTOM`: 0 bottom, 1 right, 2 top, 3 left). Grain index = row in `/particles`.

use polars::prelude::*;
use quadron::model::{is_wall, Frame, WALL_BOTTOM};

use crate::{Error, Result};

/// Number of wall vertices appended after the grains.
pub const WALLS: usize = 4;

/// Borrowed, validated columns of one frame. Units SI (m, N), see `schemas/quadron/*.proto`.
#[derive(Clone, Debug)]
pub struct FrameView<'a> {
    pub frame: &'a Frame,
    /// Number of grains n.
    pub n: usize,
    /// Grain centre of mass x, y \[m\].
    pub x: &'a [f32],
    pub y: &'a [f32],
    /// Circum-radius \[m\].
    pub radius: &'a [f32],
    /// Contact endpoint indices: `ci` < n always, `cj` < n for grains, `n + w` for wall w.
    pub ci: Vec<u32>,
    pub cj: Vec<u32>,
    /// Contact point \[m\], unit normal i→j, normal and tangential force by i on j \[N\].
    pub px: &'a [f32],
    pub py: &'a [f32],
    pub nx: &'a [f32],
    pub ny: &'a [f32],
    pub fnorm: &'a [f32],
    pub ftan: &'a [f32],
    /// Box bounds \[m\] (left, right, bottom, top): from `/walls` when it describes a box, else
    /// the grains' bounding box grown by their radii.
    pub bounds: [f64; 4],
}

impl<'a> FrameView<'a> {
    /// Validate a frame and build the index columns.
    pub fn new(frame: &'a Frame) -> Result<Self> {
        let p = &frame.particles;
        let c = &frame.contacts;
        let f = p.frame;
        if c.frame != p.frame && !(c.i.is_empty() && c.frame == 0) {
            return Err(Error::FrameMismatch { particles: p.frame, contacts: c.frame, tp: p.time, tc: c.time });
        }
        let n = p.id.len();
        for (name, len) in [("x", p.x.len()), ("y", p.y.len()), ("radius", p.radius.len())] {
            if len != n {
                return Err(Error::ColumnLength { frame: f, channel: "/particles", column: name, len, expected: n });
            }
        }
        let m = c.i.len();
        for (name, len) in [
            ("j", c.j.len()),
            ("x", c.x.len()),
            ("y", c.y.len()),
            ("nx", c.nx.len()),
            ("ny", c.ny.len()),
            ("normal_force", c.normal_force.len()),
            ("tangential_force", c.tangential_force.len()),
        ] {
            if len != m {
                return Err(Error::ColumnLength { frame: f, channel: "/contacts", column: name, len, expected: m });
            }
        }
        for (name, col) in [("x", &p.x), ("y", &p.y)] {
            if let Some(row) = first_non_finite(col) {
                return Err(Error::NonFinite { frame: f, channel: "/particles", column: name, row });
            }
        }
        for (name, col) in [("x", &c.x), ("y", &c.y), ("nx", &c.nx), ("ny", &c.ny), ("normal_force", &c.normal_force), ("tangential_force", &c.tangential_force)] {
            if let Some(row) = first_non_finite(col) {
                return Err(Error::NonFinite { frame: f, channel: "/contacts", column: name, row });
            }
        }
        // Id → index. Fast path: ids are 0..n in order (what the schema promises).
        let dense = p.id.iter().enumerate().all(|(k, &id)| id as usize == k);
        let map: Option<Vec<u32>> = if dense {
            None
        } else {
            let max = p.id.iter().copied().max().unwrap_or(0) as usize;
            let mut v = vec![u32::MAX; max + 1];
            for (k, &id) in p.id.iter().enumerate() {
                if v[id as usize] != u32::MAX {
                    return Err(Error::DuplicateGrain { frame: f, id });
                }
                v[id as usize] = k as u32;
            }
            Some(v)
        };
        let index = |id: u32| -> Option<u32> {
            match &map {
                None => ((id as usize) < n).then_some(id),
                Some(v) => v.get(id as usize).copied().filter(|&k| k != u32::MAX),
            }
        };
        let fast = if dense { dense_indices(&c.i, &c.j, n) } else { None };
        let (mut ci, mut cj) = fast.unwrap_or_else(|| (Vec::with_capacity(m), Vec::with_capacity(m)));
        // the general path (not dense, or a contact breaks a rule: the loop finds which)
        for k in ci.len()..m {
            let (i, j) = (c.i[k], c.j[k]);
            if is_wall(i) {
                return Err(Error::WallAsI { frame: f, contact: k });
            }
            let a = index(i).ok_or_else(|| Error::UnknownGrain { frame: f, contact: k, id: i })?;
            let b = if is_wall(j) {
                wall_vertex(n as u32, j)
            } else {
                index(j).ok_or_else(|| Error::UnknownGrain { frame: f, contact: k, id: j })?
            };
            if a == b {
                return Err(Error::SelfContact { frame: f, contact: k, id: i });
            }
            ci.push(a);
            cj.push(b);
        }
        let w = &frame.walls;
        let bounds = if w.right > w.left && w.top > w.bottom {
            [w.left, w.right, w.bottom, w.top]
        } else {
            let mut b = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
            for k in 0..n {
                let (x, y, r) = (p.x[k] as f64, p.y[k] as f64, p.radius[k] as f64);
                b = [b[0].min(x - r), b[1].max(x + r), b[2].min(y - r), b[3].max(y + r)];
            }
            if n == 0 { [0.0, 0.0, 0.0, 0.0] } else { b }
        };
        Ok(FrameView {
            frame,
            n,
            x: &p.x,
            y: &p.y,
            radius: &p.radius,
            ci,
            cj,
            px: &c.x,
            py: &c.y,
            nx: &c.nx,
            ny: &c.ny,
            fnorm: &c.normal_force,
            ftan: &c.tangential_force,
            bounds,
        })
    }

    /// Number of contacts m.
    pub fn m(&self) -> usize {
        self.ci.len()
    }

    /// True if contact k is a grain–wall contact.
    #[inline]
    pub fn is_wall_contact(&self, k: usize) -> bool {
        self.cj[k] as usize >= self.n
    }

    /// Force exerted BY i ON j at contact k \[N\]: F = F_N n + F_T t with t = (−n_y, n_x).
    #[inline]
    pub fn force(&self, k: usize) -> [f64; 2] {
        contact_force(self.fnorm[k], self.ftan[k], self.nx[k], self.ny[k])
    }

    /// Contact point P \[m\].
    #[inline]
    pub fn point(&self, k: usize) -> [f64; 2] {
        [self.px[k] as f64, self.py[k] as f64]
    }

    /// Grain centre of mass \[m\].
    #[inline]
    pub fn centre(&self, g: usize) -> [f64; 2] {
        [self.x[g] as f64, self.y[g] as f64]
    }
}

/// Force by i on j \[N\] from the recorded F_N, F_T and unit normal n: F = F_N n + F_T t with
/// t = (−n_y, n_x) (what [`FrameView::force`] gives for a contact).
#[inline]
pub fn contact_force(fnorm: f32, ftan: f32, nx: f32, ny: f32) -> [f64; 2] {
    let (nx, ny) = (nx as f64, ny as f64);
    let (fnn, ft) = (fnorm as f64, ftan as f64);
    [fnn * nx - ft * ny, fnn * ny + ft * nx]
}

/// The contacts' vertex indices when grain ids are 0..n in order (the schema's promise):
/// ci = i, cj = j, or n + w for wall w. `None` if any contact breaks a rule [`FrameView::new`]
/// checks (an i that is a wall or not below n, a j neither below n nor a wall, i = j); the
/// general loop then finds the contact and reports it. Two passes without branches (a check,
/// then the copies): they vectorise, where the general loop's early exits do not.
#[multiversion::multiversion(targets("x86_64+avx2+bmi1+bmi2+fma+lzcnt+popcnt+movbe+f16c"))]
fn dense_indices(i: &[u32], j: &[u32], n: usize) -> Option<(Vec<u32>, Vec<u32>)> {
    let n32 = u32::try_from(n).ok()?;
    let j = &j[..i.len()];
    let ok = i.iter().zip(j).fold(true, |ok, (&a, &b)| ok & !is_wall(a) & (a < n32) & ((b < n32) | is_wall(b)) & (a != b));
    if !ok {
        return None;
    }
    let cj = j.iter().map(|&b| if is_wall(b) { wall_vertex(n32, b) } else { b }).collect();
    Some((i.to_vec(), cj))
}

/// The network vertex of wall id `j` (`is_wall(j)`) in a frame of `n` grains: n + w, w = j −
/// [`WALL_BOTTOM`].
#[inline]
fn wall_vertex(n: u32, j: u32) -> u32 {
    n.wrapping_add(j - WALL_BOTTOM)
}

/// Row of the first value of `col` that is NaN or infinite. The column is first tested whole
/// without an early exit, which vectorises (a search for the position does not, and every
/// value of eight columns is tested per frame); the search runs only on a bad column.
fn first_non_finite(col: &[f32]) -> Option<usize> {
    if col.iter().fold(true, |ok, v| ok & v.is_finite()) {
        return None;
    }
    col.iter().position(|v| !v.is_finite())
}

fn polars_err(table: &'static str) -> impl Fn(PolarsError) -> Error {
    move |source| Error::Polars { table, source }
}

/// `/particles` of a frame as a DataFrame (columns straight from the packed fields).
pub fn particles_df(frame: &Frame) -> Result<DataFrame> {
    let p = &frame.particles;
    let cols = vec![
        Column::new("id".into(), p.id.as_slice()),
        Column::new("sides".into(), p.sides.as_slice()),
        Column::new("radius".into(), p.radius.as_slice()),
        Column::new("x".into(), p.x.as_slice()),
        Column::new("y".into(), p.y.as_slice()),
        Column::new("angle".into(), p.angle.as_slice()),
    ];
    let h = p.id.len();
    let cols = cols.into_iter().filter(|c| c.len() == h).collect();
    DataFrame::new(h, cols).map_err(polars_err("particles"))
}

/// `/contacts` of a frame as a DataFrame (columns straight from the packed fields).
pub fn contacts_df(frame: &Frame) -> Result<DataFrame> {
    let c = &frame.contacts;
    let h = c.i.len();
    let cols = vec![
        Column::new("i".into(), c.i.as_slice()),
        Column::new("j".into(), c.j.as_slice()),
        Column::new("x".into(), c.x.as_slice()),
        Column::new("y".into(), c.y.as_slice()),
        Column::new("nx".into(), c.nx.as_slice()),
        Column::new("ny".into(), c.ny.as_slice()),
        Column::new("normal_force".into(), c.normal_force.as_slice()),
        Column::new("tangential_force".into(), c.tangential_force.as_slice()),
    ];
    let cols = cols.into_iter().filter(|c| c.len() == h).collect();
    DataFrame::new(h, cols).map_err(polars_err("contacts"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadron::model::WALL_TOP;

    fn frame() -> Frame {
        let mut f = Frame::default();
        f.particles.id = vec![0, 1];
        f.particles.x = vec![0.0, 1.0];
        f.particles.y = vec![0.0, 0.0];
        f.particles.radius = vec![0.5, 0.5];
        f.contacts.i = vec![0, 1];
        f.contacts.j = vec![1, WALL_TOP];
        f.contacts.x = vec![0.5, 1.0];
        f.contacts.y = vec![0.0, 0.5];
        f.contacts.nx = vec![1.0, 0.0];
        f.contacts.ny = vec![0.0, 1.0];
        f.contacts.normal_force = vec![2.0, 3.0];
        f.contacts.tangential_force = vec![0.5, 0.0];
        f
    }

    #[test]
    fn indices_and_forces() {
        let f = frame();
        let v = FrameView::new(&f).unwrap();
        assert_eq!(v.ci, vec![0, 1]);
        assert_eq!(v.cj, vec![1, 2 + 2]);
        assert!(v.is_wall_contact(1) && !v.is_wall_contact(0));
        // F = 2 n + 0.5 t, t = (0, 1)
        assert_eq!(v.force(0), [2.0, 0.5]);
        assert_eq!(particles_df(&f).unwrap().height(), 2);
        assert_eq!(contacts_df(&f).unwrap().width(), 8);
    }

    #[test]
    fn bad_columns_are_reported() {
        let mut f = frame();
        f.contacts.ny.pop();
        assert!(matches!(FrameView::new(&f), Err(Error::ColumnLength { column: "ny", .. })));
        let mut f = frame();
        f.contacts.j[0] = 7;
        let e = FrameView::new(&f).unwrap_err();
        assert!(e.to_string().contains("grain id 7"), "{e}");
        let mut f = frame();
        f.contacts.i[0] = WALL_TOP;
        assert!(matches!(FrameView::new(&f), Err(Error::WallAsI { .. })));
    }

    #[test]
    fn dense_fast_path_indexes_as_the_id_map_does() {
        // 50 grains, contacts between pseudo-random pairs and with all four walls; the same
        // frame with every grain id shifted by 1000 goes through the id map instead
        let n = 50u32;
        let mut f = frame();
        f.particles.id = (0..n).collect();
        f.particles.x = (0..n).map(|k| k as f32).collect();
        f.particles.y = vec![0.0; n as usize];
        f.particles.radius = vec![0.5; n as usize];
        let pairs: Vec<(u32, u32)> = (0..200u32).map(|k| ((k * 7) % n, if k % 9 == 0 { WALL_BOTTOM + k % 4 } else { (k * 13 + 1 + k % n) % n })).filter(|(a, b)| a != b).collect();
        f.contacts.i = pairs.iter().map(|p| p.0).collect();
        f.contacts.j = pairs.iter().map(|p| p.1).collect();
        let m = pairs.len();
        for col in [&mut f.contacts.x, &mut f.contacts.y, &mut f.contacts.nx, &mut f.contacts.ny, &mut f.contacts.normal_force, &mut f.contacts.tangential_force] {
            *col = vec![0.5; m];
        }
        let dense = FrameView::new(&f).unwrap();
        let mut g = f.clone();
        g.particles.id.iter_mut().for_each(|id| *id += 1000);
        g.contacts.i.iter_mut().for_each(|id| *id += 1000);
        g.contacts.j.iter_mut().filter(|id| !is_wall(**id)).for_each(|id| *id += 1000);
        let mapped = FrameView::new(&g).unwrap();
        assert_eq!((&dense.ci, &dense.cj), (&mapped.ci, &mapped.cj));
        assert!(dense.cj.iter().any(|&b| b >= n) && dense.cj.iter().all(|&b| b < n + 4));
        // a rule broken in a dense frame is reported by the general loop, at its contact
        let mut bad = f.clone();
        bad.contacts.j[5] = bad.contacts.i[5];
        assert!(matches!(FrameView::new(&bad), Err(Error::SelfContact { contact: 5, .. })));
        let mut bad = f.clone();
        bad.contacts.i[7] = n;
        assert!(matches!(FrameView::new(&bad), Err(Error::UnknownGrain { contact: 7, .. })));
    }

    #[test]
    fn sparse_ids_are_mapped() {
        let mut f = frame();
        f.particles.id = vec![10, 3];
        f.contacts.i = vec![10, 3];
        f.contacts.j = vec![3, WALL_TOP];
        let v = FrameView::new(&f).unwrap();
        assert_eq!(v.ci, vec![0, 1]);
        assert_eq!(v.cj[0], 1);
    }
}
