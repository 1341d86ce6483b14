//! Foxglove `SceneUpdate` builders for the `/scene` channel (3D panel, top-down view).
//!
//! A scene holds three entities with stable ids, replaced on every update:
//! - `grains`: polygon outlines, one `LinePrimitive` (line list over shared vertices) per size
//!   class. Grains with more than [`SceneStyle::max_outline_vertices`] sides are drawn with that
//!   many vertices (a display simplification only; the analysis channels keep the true N).
//! - `forces`: force chains between grain centres (to the contact point for walls), as line
//!   lists binned by |F| / ⟨|F|⟩ — a `LinePrimitive` has one thickness, so each bin is one
//!   primitive with thickness ∝ its force level.
//! - `walls`: the four walls as line segments.
//!
//! Coordinates are rounded to f32 precision (~1e-8 m here): enough for display, and it lets zstd
//! compress the doubles of `foxglove.Point3`.

pub use foxglove::messages as fox;
pub use foxglove::messages::SceneUpdate;

use crate::model::{is_wall, Frame};
use crate::schema::{Contacts, Particles, Walls};

/// Display choices of the scene.
#[derive(Clone, Debug)]
pub struct SceneStyle {
    /// Most vertices drawn per outline.
    pub max_outline_vertices: u32,
    /// Force bins: upper edges in units of the mean normal force (last bin open).
    pub force_bins: Vec<f64>,
    /// Thickness of the force line of a mean force \[m\].
    pub force_thickness: f64,
}

impl Default for SceneStyle {
    fn default() -> Self {
        SceneStyle {
            max_outline_vertices: 16,
            force_bins: vec![0.5, 1.0, 2.0],
            force_thickness: 0.4e-3,
        }
    }
}

/// Round to f32 precision (display only).
#[inline]
fn r(v: f64) -> f64 {
    v as f32 as f64
}

/// A point in the z = 0 plane.
pub fn point(x: f64, y: f64) -> fox::Point3 {
    fox::Point3 { x: r(x), y: r(y), z: 0.0 }
}

/// An opaque-ish colour.
pub fn color(r: f64, g: f64, b: f64, a: f64) -> fox::Color {
    fox::Color { r, g, b, a }
}

/// Timestamp of simulation time `t` \[s\].
pub fn timestamp(t: f64) -> foxglove::messages::Timestamp {
    let ns = crate::model::time_to_ns(t);
    foxglove::messages::Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

/// An empty entity with a stable `id` in the `world` frame at time `t`.
pub fn entity(id: &str, t: f64) -> fox::SceneEntity {
    fox::SceneEntity {
        timestamp: Some(timestamp(t)),
        frame_id: "world".into(),
        id: id.into(),
        ..Default::default()
    }
}

/// A line list (pairs of points) of one colour and thickness \[m\].
pub fn line_list(points: Vec<fox::Point3>, c: fox::Color, thickness: f64) -> fox::LinePrimitive {
    fox::LinePrimitive {
        r#type: fox::line_primitive::Type::LineList as i32,
        pose: None,
        thickness,
        scale_invariant: false,
        points,
        color: Some(c),
        colors: vec![],
        indices: vec![],
    }
}

/// Outlines of all grains: one line list per size class (small / large by radius).
pub fn grain_outlines(p: &Particles, t: f64, style: &SceneStyle) -> fox::SceneEntity {
    let mut e = entity("grains", t);
    let r_split = {
        let (lo, hi) = p.radius.iter().fold((f32::MAX, f32::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        0.5 * (lo + hi) as f64
    };
    let mut classes: [Vec<fox::Point3>; 2] = [vec![], vec![]];
    for k in 0..p.id.len() {
        let n = p.sides[k].clamp(3, style.max_outline_vertices.max(3)) as usize;
        let (rad, x, y, a) = (p.radius[k] as f64, p.x[k] as f64, p.y[k] as f64, p.angle[k] as f64);
        let pts = &mut classes[(rad > r_split) as usize];
        let vert = |m: usize| {
            let phi = a + std::f64::consts::TAU * m as f64 / n as f64;
            point(x + rad * phi.cos(), y + rad * phi.sin())
        };
        for m in 0..n {
            pts.push(vert(m));
            pts.push(vert((m + 1) % n));
        }
    }
    let [small, large] = classes;
    e.lines.push(line_list(small, color(0.0, 0.45, 0.70, 1.0), 0.15e-3));
    e.lines.push(line_list(large, color(0.90, 0.62, 0.0, 1.0), 0.15e-3));
    e
}

/// Force chains, binned by |F| / ⟨|F|⟩ (normal force), thickness ∝ bin level.
pub fn force_chains(p: &Particles, c: &Contacts, t: f64, style: &SceneStyle) -> fox::SceneEntity {
    let mut e = entity("forces", t);
    let n = c.i.len();
    let mean = if n == 0 {
        1.0
    } else {
        c.normal_force.iter().map(|&f| f as f64).sum::<f64>() / n as f64
    };
    let mut bins: Vec<Vec<fox::Point3>> = vec![vec![]; style.force_bins.len() + 1];
    // Grain ids are dense and /particles is ordered by id; fall back to a search otherwise.
    let pos = |id: u32| -> Option<(f64, f64)> {
        let k = id as usize;
        if p.id.get(k) == Some(&id) {
            Some((p.x[k] as f64, p.y[k] as f64))
        } else {
            p.id.iter().position(|&q| q == id).map(|k| (p.x[k] as f64, p.y[k] as f64))
        }
    };
    for k in 0..n {
        let f = c.normal_force[k] as f64 / mean.max(f64::MIN_POSITIVE);
        let b = style.force_bins.iter().position(|&edge| f <= edge).unwrap_or(style.force_bins.len());
        let Some((xi, yi)) = pos(c.i[k]) else { continue };
        let (xj, yj) = if is_wall(c.j[k]) {
            (c.x[k] as f64, c.y[k] as f64)
        } else {
            match pos(c.j[k]) {
                Some(q) => q,
                None => continue,
            }
        };
        bins[b].push(point(xi, yi));
        bins[b].push(point(xj, yj));
    }
    let levels: Vec<f64> = style
        .force_bins
        .iter()
        .copied()
        .chain(std::iter::once(2.0 * style.force_bins.last().copied().unwrap_or(1.0)))
        .collect();
    for (b, pts) in bins.into_iter().enumerate() {
        if !pts.is_empty() {
            let w = style.force_thickness * levels[b];
            e.lines.push(line_list(pts, color(0.8, 0.1, 0.1, 0.9), w));
        }
    }
    e
}

/// The four walls as segments of the current box.
pub fn walls(w: &Walls, t: f64) -> fox::SceneEntity {
    let mut e = entity("walls", t);
    let (l, rr, b, tp) = (w.left, w.right, w.bottom, w.top);
    let pts = vec![
        point(l, b), point(rr, b), // bottom
        point(rr, b), point(rr, tp), // right
        point(rr, tp), point(l, tp), // top
        point(l, tp), point(l, b), // left
    ];
    e.lines.push(line_list(pts, color(0.2, 0.2, 0.2, 1.0), 1.0e-3));
    e
}

/// The scene of one analysis frame: grains, force chains and walls.
pub fn frame_scene(frame: &Frame, style: &SceneStyle) -> SceneUpdate {
    let t = frame.particles.time;
    SceneUpdate {
        deletions: vec![],
        entities: vec![
            grain_outlines(&frame.particles, t, style),
            force_chains(&frame.particles, &frame.contacts, t, style),
            walls(&frame.walls, t),
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outlines_have_two_points_per_edge_and_are_on_the_circumcircle() {
        let p = Particles {
            id: vec![0, 1],
            sides: vec![6, 64],
            radius: vec![0.0025, 0.005],
            x: vec![0.0, 0.1],
            y: vec![0.0, 0.0],
            angle: vec![0.0, 0.3],
            ..Default::default()
        };
        let style = SceneStyle::default();
        let e = grain_outlines(&p, 1.0, &style);
        assert_eq!(e.lines[0].points.len(), 12);
        assert_eq!(e.lines[1].points.len(), 2 * style.max_outline_vertices as usize);
        for q in &e.lines[1].points {
            let d = ((q.x - 0.1).powi(2) + q.y.powi(2)).sqrt();
            assert!((d - 0.005).abs() < 1e-8, "{d}");
        }
    }

    #[test]
    fn timestamps_split_seconds_and_nanos() {
        let ts = timestamp(2.5);
        assert_eq!((ts.sec(), ts.nsec()), (2, 500_000_000));
    }
}
