//! Overlap geometry against exact results and against the naive O(N·M) clipping reference.

use proptest::prelude::*;
use quadron_sim::geometry::naive::{area_centroid, boundary_intersections, clip_polygons};
use quadron_sim::geometry::{polygon_area, polygon_overlap, PolygonRef, Scratch, UnitPolygon};
use std::f64::consts::PI;

fn naive(
    ua: &UnitPolygon,
    a: &PolygonRef,
    ub: &UnitPolygon,
    b: &PolygonRef,
) -> (f64, [f64; 2], Vec<[f64; 2]>) {
    let va = ua.vertices(a.c, a.r, a.theta);
    let vb = ub.vertices(b.c, b.r, b.theta);
    let poly = clip_polygons(&va, &vb);
    let (area, c) = area_centroid(&poly);
    (area, c, boundary_intersections(&va, &vb))
}

#[test]
fn offset_squares_area_is_product_of_overlaps() {
    let u = UnitPolygon::new(4);
    let r = 0.005;
    let h = r / 2f64.sqrt(); // half side of the axis-aligned square (θ = π/4)
    let (ox, oy) = (1.3e-3, 0.4e-3);
    let a = PolygonRef::new(&u, [0.1, 0.2], r, PI / 4.0);
    let b = PolygonRef::new(&u, [0.1 + 2.0 * h - ox, 0.2 + 2.0 * h - oy], r, PI / 4.0);
    let o = polygon_overlap(&a, &b, &mut Scratch::default()).unwrap();
    assert!(
        (o.area - ox * oy).abs() < 1e-12 * ox * oy,
        "{} vs {}",
        o.area,
        ox * oy
    );
    let cx = 0.1 + h - ox / 2.0;
    let cy = 0.2 + h - oy / 2.0;
    assert!((o.centroid[0] - cx).abs() < 1e-15 && (o.centroid[1] - cy).abs() < 1e-15);
    assert_eq!(o.points, 2);
}

#[test]
fn triangle_inside_hexagon() {
    let (u3, u6) = (UnitPolygon::new(3), UnitPolygon::new(6));
    let hex = PolygonRef::new(&u6, [0.0, 0.0], 0.005, 0.3);
    let tri = PolygonRef::new(&u3, [0.0004, -0.0003], 0.002, 1.1);
    for (a, b) in [(&hex, &tri), (&tri, &hex)] {
        let o = polygon_overlap(a, b, &mut Scratch::default()).unwrap();
        let exact = polygon_area(3, 0.002);
        assert!((o.area - exact).abs() < 1e-13 * exact);
        assert!((o.centroid[0] - 0.0004).abs() < 1e-15 && (o.centroid[1] + 0.0003).abs() < 1e-15);
        assert_eq!(o.points, 0);
        assert!(o.tangent.is_none());
    }
}

/// Area of the lens of two circles of radii r1, r2 at distance d.
fn lens_area(r1: f64, r2: f64, d: f64) -> f64 {
    let a1 = ((d * d + r1 * r1 - r2 * r2) / (2.0 * d * r1)).acos();
    let a2 = ((d * d + r2 * r2 - r1 * r1) / (2.0 * d * r2)).acos();
    r1 * r1 * (a1 - a1.sin() * a1.cos()) + r2 * r2 * (a2 - a2.sin() * a2.cos())
}

/// Rotated 64-gons against the lens of their circumcircles and of their incircles: the polygon
/// lies between its incircle (radius r cos(π/N)) and its circumcircle, so for a shallow overlap
/// A_lens(inner) ≤ A ≤ A_lens(outer); the band is the polygonal discretisation error.
#[test]
fn rotated_64gons_between_incircle_and_circumcircle_lenses() {
    let u = UnitPolygon::new(64);
    let (r1, r2) = (0.005, 0.0025);
    let ci = (PI / 64.0).cos();
    for k in 0..50 {
        let phi = 0.37 * k as f64;
        let d = (r1 + r2) * ci - 1e-5 * (1.0 + (k % 7) as f64);
        let a = PolygonRef::new(&u, [0.0, 0.0], r1, 0.1 * k as f64);
        let b = PolygonRef::new(&u, [d * phi.cos(), d * phi.sin()], r2, -0.23 * k as f64);
        let o = polygon_overlap(&a, &b, &mut Scratch::default()).unwrap();
        let hi = lens_area(r1, r2, d);
        let lo = lens_area(r1 * ci, r2 * ci, d);
        assert!(
            o.area <= hi && o.area >= lo,
            "k={k}: {} not in [{lo}, {hi}]",
            o.area
        );
        // normal along the line of centres to within the facet angle 2π/64
        let t = o.tangent.unwrap();
        let n = [t[1], -t[0]];
        let cosang = n[0] * phi.cos() + n[1] * phi.sin();
        assert!(cosang > (2.0 * PI / 64.0).cos(), "k={k}: n = {n:?}");
    }
    // deep overlaps: exact circle-circle lens of the circumcircles minus at most the area
    // between circle and polygon of both grains
    let a = PolygonRef::new(&u, [0.0, 0.0], r1, 0.2);
    let b = PolygonRef::new(&u, [0.004, 0.001], r1, 1.0);
    let o = polygon_overlap(&a, &b, &mut Scratch::default()).unwrap();
    let d = (0.004f64.powi(2) + 0.001f64.powi(2)).sqrt();
    let gap = PI * r1 * r1 - polygon_area(64, r1);
    assert!(o.area <= lens_area(r1, r1, d) && o.area >= lens_area(r1, r1, d) - 2.0 * gap);
}

#[allow(clippy::too_many_arguments)]
fn check_against_naive(na: u32, nb: u32, ra: f64, rb: f64, ta: f64, tb: f64, phi: f64, depth: f64) {
    let (ua, ub) = (UnitPolygon::new(na), UnitPolygon::new(nb));
    let d = (ra + rb) * depth;
    let a = PolygonRef::new(&ua, [0.01, -0.02], ra, ta);
    let b = PolygonRef::new(&ub, [0.01 + d * phi.cos(), -0.02 + d * phi.sin()], rb, tb);
    let (area, c, pts) = naive(&ua, &a, &ub, &b);
    let fast = polygon_overlap(&a, &b, &mut Scratch::default());
    let scale = ra.max(rb);
    match fast {
        None => assert!(area <= 1e-14 * scale * scale, "missed overlap {area}"),
        Some(o) => {
            assert!(
                (o.area - area).abs() <= 1e-9 * area + 1e-15 * scale * scale,
                "area {} vs {area}",
                o.area
            );
            if area > 1e-10 * scale * scale {
                let tol = 1e-7 * scale;
                assert!((o.centroid[0] - c[0]).abs() < tol && (o.centroid[1] - c[1]).abs() < tol);
            }
            if pts.len() == 2 && o.points == 2 && area > 1e-8 * scale * scale {
                let ch = [pts[1][0] - pts[0][0], pts[1][1] - pts[0][1]];
                let l = (ch[0] * ch[0] + ch[1] * ch[1]).sqrt();
                let t = o.tangent.unwrap();
                let cr = (t[0] * ch[1] - t[1] * ch[0]) / l;
                assert!(cr.abs() < 1e-6, "tangent {t:?} not along chord {ch:?}");
            }
            // symmetry: (B, A) gives the same area and centroid and the opposite normal
            let s = polygon_overlap(&b, &a, &mut Scratch::default()).unwrap();
            assert!((s.area - o.area).abs() <= 1e-9 * o.area + 1e-15 * scale * scale);
            if o.area > 1e-10 * scale * scale {
                assert!((s.centroid[0] - o.centroid[0]).abs() < 1e-7 * scale);
                if let (Some(t1), Some(t2)) = (o.tangent, s.tangent) {
                    assert!(
                        (t1[0] + t2[0]).abs() < 1e-6 && (t1[1] + t2[1]).abs() < 1e-6,
                        "{t1:?} {t2:?}"
                    );
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]
    #[test]
    fn matches_naive_clipping(
        na in prop::sample::select(vec![3u32, 4, 5, 6, 7, 13, 20, 64, 128]),
        nb in prop::sample::select(vec![3u32, 4, 5, 6, 8, 13, 64, 128]),
        ra in 0.001f64..0.006, rb in 0.001f64..0.006,
        ta in -10.0f64..10.0, tb in -10.0f64..10.0,
        phi in -PI..PI, depth in 0.2f64..1.02,
    ) {
        check_against_naive(na, nb, ra, rb, ta, tb, phi, depth);
    }

    #[test]
    fn shallow_contacts_match_naive(
        na in 3u32..140, nb in 3u32..140,
        ra in 0.002f64..0.005, rb in 0.002f64..0.005,
        ta in -4.0f64..4.0, tb in -4.0f64..4.0,
        phi in -PI..PI, depth in 0.85f64..1.0,
    ) {
        check_against_naive(na, nb, ra, rb, ta, tb, phi, depth);
    }
}
