//! Step 5 — quadrons (Blumenfeld 2004, 2006) and the areas A_pc, A_p.
//!
//! Grain p borders cell c between two consecutive contact points P⁻ (before p on the cell's
//! counter-clockwise boundary walk) and P⁺ (after p). Its **quadron** in c is the quadrilateral
//! (P⁻, ρ_p, P⁺, ρ_c), ρ_p the grain point and ρ_c the cell centroid. Its area, by the shoelace
//! formula for a quadrilateral with diagonals P⁺ − P⁻ and ρ_c − ρ_p,
//!
//!   A_pc = ½ (P⁺ − P⁻) × (ρ_c − ρ_p)   \[m²\]
//!
//! (positive for an interior cell traced counter-clockwise). The quadrons tile the plane: the
//! quadrons of one cell add up to the area of its contact polygon plus the triangles
//! (ρ_p, P⁺, P⁻) that reach into its grains (the paper's Fig. 2: "the cell area is the sum of the
//! quadrons of the particles extending into it"), and A_p = Σ_c A_pc (paper, Sec. II.B), summed
//! over interior **and wall** cells; quadrons reaching into an outer face are undefined (that face
//! is unbounded): such grains are reported with `touches_outer`.
//!
//! Definitions used (Blumenfeld's):
//! * grain point ρ_p = mean of the grain's kept contact points (wall contacts included) —
//!   [`GrainPoint::ContactMean`], default; [`GrainPoint::CentreOfMass`] uses the recorded centre
//!   of mass instead;
//! * cell centroid ρ_c = mean of the cell's vertices (contact points, box corners in wall cells) —
//!   [`CellCentroid::VertexMean`], default; [`CellCentroid::Area`] uses the area centroid of the
//!   contact polygon.
//!
//! For a static grain the grain stress σ_p does not depend on these choices (only A_pc, A_p do):
//! the lever arms l in [`crate::stress`] start at the centre of mass, as paper Eq. 2 says.

use crate::cells::{FaceKind, Faces};
use crate::network::Network;

/// Which point of a grain a quadron uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
pub enum GrainPoint {
    /// Mean of the grain's contact points (Blumenfeld).
    #[default]
    ContactMean,
    /// Recorded centre of mass.
    CentreOfMass,
}

/// Which centroid of a cell a quadron uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
pub enum CellCentroid {
    /// Mean of the cell's contact points (Blumenfeld).
    #[default]
    VertexMean,
    /// Area centroid of the contact polygon (vertex mean if the area vanishes).
    Area,
}

/// Quadron areas of a frame.
#[derive(Clone, Debug, Default)]
pub struct Quadrons {
    /// Centroid ρ_c of each walk \[m\] (NaN for outer faces).
    pub cx: Vec<f64>,
    pub cy: Vec<f64>,
    /// A_pc per walk position, aligned with [`Faces::he`]: position i of walk c is grain
    /// `from[he[i]]` between the points of he[i−1] and he\[i\] (0 for wall visits, outer faces).
    pub a_pc: Vec<f64>,
    /// A_p = Σ_c A_pc per grain \[m²\] (0 for rattlers).
    pub a_p: Vec<f64>,
    /// Grain borders an outer face (its A_p is incomplete).
    pub touches_outer: Vec<bool>,
    /// Σ over wall visits of wall cells of the triangle ½ (P⁺ − P⁻) × (ρ_c − P⁻) \[m²\]: the part
    /// of a wall cell that no grain's quadron covers (the wall's own "quadrons"). Σ_p A_p + this
    /// = the area tiled by all interior and wall cells and grains, the box area for a packing that
    /// fills its box (see `frame_analysis`).
    pub wall_area: f64,
    /// Grain point ρ_p per grain \[m\].
    pub gx: Vec<f64>,
    pub gy: Vec<f64>,
}

/// Compute ρ_p, ρ_c, A_pc and A_p. `com` = centre of mass columns.
#[multiversion::multiversion(targets("x86_64+avx2+bmi1+bmi2+fma+lzcnt+popcnt+movbe+f16c"))]
pub fn quadrons(
    net: &Network,
    faces: &Faces,
    com: (&[f32], &[f32]),
    grain_point: GrainPoint,
    centroid: CellCentroid,
) -> Quadrons {
    let n = net.n;
    let mut gx = vec![0.0; n];
    let mut gy = vec![0.0; n];
    {
        // each grain's half-edges are a range of the points: read as slices, not point by point
        let (off, px, py) = (&net.off[..n + 1], &net.px[..], &net.py[..]);
        let (gxs, gys, comx, comy) = (&mut gx[..n], &mut gy[..n], &com.0[..n], &com.1[..n]);
        for g in 0..n {
            let r = off[g] as usize..off[g + 1] as usize;
            match grain_point {
                GrainPoint::ContactMean if !r.is_empty() => {
                    let len = r.len() as f64;
                    let (mut sx, mut sy) = (0.0, 0.0);
                    for (&x, &y) in px[r.clone()].iter().zip(&py[r]) {
                        sx += x;
                        sy += y;
                    }
                    gxs[g] = sx / len;
                    gys[g] = sy / len;
                }
                _ => {
                    gxs[g] = comx[g] as f64;
                    gys[g] = comy[g] as f64;
                }
            }
        }
    }
    let nw = faces.len();
    let mut cx = vec![f64::NAN; nw];
    let mut cy = vec![f64::NAN; nw];
    let mut a_pc = vec![0.0; faces.he.len()];
    let mut a_p = vec![0.0; n];
    let mut touches_outer = vec![false; n];
    let mut wall_area = 0.0;
    {
        // the grain columns resliced to n: one bounds check of an index serves them all; the
        // walks' points and origins are read in walk order ([`Faces::x`])
        let (gx, gy, a_p, touches_outer) = (&gx[..n], &gy[..n], &mut a_p[..n], &mut touches_outer[..n]);
        for w in 0..nw {
            let r = faces.range(w);
            let origin = &faces.origin[r.clone()];
            if faces.kind[w] == FaceKind::Outer {
                for &u in origin {
                    if (u as usize) < n {
                        touches_outer[u as usize] = true;
                    }
                }
                continue;
            }
            let k = origin.len();
            let (wx, wy) = (&faces.x[r.clone()][..k], &faces.y[r.clone()][..k]);
            let (x, y) = centroid_of(wx, wy, centroid, faces.signed_area[w], faces.mean[w]);
            cx[w] = x;
            cy[w] = y;
            let a_pc_w = &mut a_pc[r][..k];
            // the point of the previous half-edge, carried over (each point is loaded once)
            let (mut xp, mut yp) = (wx[k - 1], wy[k - 1]);
            for i in 0..k {
                let g = origin[i] as usize;
                let (xe, ye) = (wx[i], wy[i]);
                let (dx, dy) = (xe - xp, ye - yp);
                if g >= n {
                    wall_area += 0.5 * (dx * (y - yp) - dy * (x - xp));
                } else {
                    let a = 0.5 * (dx * (y - gy[g]) - dy * (x - gx[g]));
                    a_pc_w[i] = a;
                    a_p[g] += a;
                }
                (xp, yp) = (xe, ye);
            }
        }
    }
    Quadrons { cx, cy, a_pc, a_p, touches_outer, wall_area, gx, gy }
}

/// The cell centroid of the walk with points (`x`, `y`); `mean` is its vertex mean from
/// [`Faces::mean`].
fn centroid_of(x: &[f64], y: &[f64], how: CellCentroid, signed_area: f64, mean: [f64; 2]) -> (f64, f64) {
    let mean = (mean[0], mean[1]);
    if how == CellCentroid::VertexMean || signed_area.abs() < 1e-300 {
        return mean;
    }
    // Area centroid relative to the vertex mean (conditioning).
    let (mut ax, mut ay) = (0.0, 0.0);
    let len = x.len();
    for i in 0..len {
        let j = (i + 1) % len;
        let (x0, y0) = (x[i] - mean.0, y[i] - mean.1);
        let (x1, y1) = (x[j] - mean.0, y[j] - mean.1);
        let c = x0 * y1 - x1 * y0;
        ax += (x0 + x1) * c;
        ay += (y0 + y1) * c;
    }
    (mean.0 + ax / (6.0 * signed_area), mean.1 + ay / (6.0 * signed_area))
}
