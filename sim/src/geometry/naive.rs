//! Reference geometry for the tests: full-polygon Sutherland–Hodgman clipping, O(N·M), and the
//! brute-force list of all edge–edge intersection points. Deliberately independent of
//! [`super::clip`] and [`super::overlap`]; never used by the engine.

/// Area and centroid of a polygon (counter-clockwise) by the shoelace formula.
pub fn area_centroid(p: &[[f64; 2]]) -> (f64, [f64; 2]) {
    if p.len() < 3 {
        return (0.0, [0.0; 2]);
    }
    let o = p[0];
    let (mut a2, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for k in 1..p.len() - 1 {
        let u = [p[k][0] - o[0], p[k][1] - o[1]];
        let v = [p[k + 1][0] - o[0], p[k + 1][1] - o[1]];
        let cr = u[0] * v[1] - u[1] * v[0];
        a2 += cr;
        cx += cr * (u[0] + v[0]);
        cy += cr * (u[1] + v[1]);
    }
    if a2 == 0.0 {
        return (0.0, o);
    }
    (0.5 * a2, [o[0] + cx / (3.0 * a2), o[1] + cy / (3.0 * a2)])
}

/// Intersection of two convex counter-clockwise polygons by clipping `subject` with every edge
/// of `clip`.
pub fn clip_polygons(subject: &[[f64; 2]], clip: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut out = subject.to_vec();
    for k in 0..clip.len() {
        let a = clip[k];
        let b = clip[(k + 1) % clip.len()];
        let side = |p: [f64; 2]| (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        let input = std::mem::take(&mut out);
        for i in 0..input.len() {
            let p = input[i];
            let q = input[(i + 1) % input.len()];
            let (sp, sq) = (side(p), side(q));
            if sp >= 0.0 {
                out.push(p);
            }
            if (sp >= 0.0) != (sq >= 0.0) {
                let f = sp / (sp - sq);
                out.push([p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1])]);
            }
        }
        if out.is_empty() {
            break;
        }
    }
    out
}

/// All proper intersection points of the boundaries of two polygons (every edge pair).
pub fn boundary_intersections(a: &[[f64; 2]], b: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut pts = Vec::new();
    for i in 0..a.len() {
        let (p, p2) = (a[i], a[(i + 1) % a.len()]);
        let r = [p2[0] - p[0], p2[1] - p[1]];
        for j in 0..b.len() {
            let (q, q2) = (b[j], b[(j + 1) % b.len()]);
            let s = [q2[0] - q[0], q2[1] - q[1]];
            let den = r[0] * s[1] - r[1] * s[0];
            if den == 0.0 {
                continue;
            }
            let qp = [q[0] - p[0], q[1] - p[1]];
            let t = (qp[0] * s[1] - qp[1] * s[0]) / den;
            let u = (qp[0] * r[1] - qp[1] * r[0]) / den;
            if (0.0..1.0).contains(&t) && (0.0..1.0).contains(&u) {
                pts.push([p[0] + t * r[0], p[1] + t * r[1]]);
            }
        }
    }
    pts
}
