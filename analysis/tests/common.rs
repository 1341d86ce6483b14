//! Hand-built frames shared by the integration tests.
#![allow(dead_code)]

use quadron::model::{Frame, WALL_BOTTOM, WALL_LEFT, WALL_RIGHT, WALL_TOP};

/// A contact to add: i, j (grain or wall id), point, unit normal i→j, F_N, F_T.
pub struct C {
    pub i: u32,
    pub j: u32,
    pub p: [f64; 2],
    pub n: [f64; 2],
    pub fnn: f64,
    pub ft: f64,
}

/// Build a frame from grain centres (equal radius, N sides), contacts and optional walls.
pub fn frame(centres: &[[f64; 2]], radius: f64, sides: u32, mut contacts: Vec<C>, walls: Option<[f64; 4]>) -> Frame {
    let mut f = Frame::default();
    let n = centres.len();
    let p = &mut f.particles;
    p.schema_version = quadron::SCHEMA_VERSION;
    p.id = (0..n as u32).collect();
    p.sides = vec![sides; n];
    p.radius = vec![radius as f32; n];
    p.x = centres.iter().map(|c| c[0] as f32).collect();
    p.y = centres.iter().map(|c| c[1] as f32).collect();
    p.angle = vec![0.0; n];
    p.mass = vec![1.0; n];
    p.inertia = vec![1.0; n];
    contacts.sort_by_key(|c| (c.i, c.j));
    let c = &mut f.contacts;
    c.schema_version = quadron::SCHEMA_VERSION;
    for k in &contacts {
        c.i.push(k.i);
        c.j.push(k.j);
        c.x.push(k.p[0] as f32);
        c.y.push(k.p[1] as f32);
        c.nx.push(k.n[0] as f32);
        c.ny.push(k.n[1] as f32);
        c.normal_force.push(k.fnn as f32);
        c.tangential_force.push(k.ft as f32);
        c.overlap_area.push(0.0);
        c.sliding.push(false);
    }
    f.walls.schema_version = quadron::SCHEMA_VERSION;
    if let Some([l, r, b, t]) = walls {
        f.walls.left = l;
        f.walls.right = r;
        f.walls.bottom = b;
        f.walls.top = t;
    }
    f
}

/// Square lattice `cols × rows` of spacing 1 (centres at half-integers, exact in f32) in the
/// box [0, cols] × [0, rows]; horizontal contacts carry F_N = fx, vertical ones fy, wall contacts
/// the same, so every grain is in equilibrium.
pub fn square(cols: usize, rows: usize, fx: f64, fy: f64, with_walls: bool) -> Frame {
    let id = |c: usize, r: usize| (r * cols + c) as u32;
    let mut centres = Vec::new();
    for r in 0..rows {
        for c in 0..cols {
            centres.push([c as f64 + 0.5, r as f64 + 0.5]);
        }
    }
    let mut cs = Vec::new();
    for r in 0..rows {
        for c in 0..cols {
            let (x, y) = (c as f64 + 0.5, r as f64 + 0.5);
            if c + 1 < cols {
                cs.push(C { i: id(c, r), j: id(c + 1, r), p: [x + 0.5, y], n: [1.0, 0.0], fnn: fx, ft: 0.0 });
            }
            if r + 1 < rows {
                cs.push(C { i: id(c, r), j: id(c, r + 1), p: [x, y + 0.5], n: [0.0, 1.0], fnn: fy, ft: 0.0 });
            }
            if with_walls {
                if r == 0 {
                    cs.push(C { i: id(c, r), j: WALL_BOTTOM, p: [x, 0.0], n: [0.0, -1.0], fnn: fy, ft: 0.0 });
                }
                if r + 1 == rows {
                    cs.push(C { i: id(c, r), j: WALL_TOP, p: [x, rows as f64], n: [0.0, 1.0], fnn: fy, ft: 0.0 });
                }
                if c == 0 {
                    cs.push(C { i: id(c, r), j: WALL_LEFT, p: [0.0, y], n: [-1.0, 0.0], fnn: fx, ft: 0.0 });
                }
                if c + 1 == cols {
                    cs.push(C { i: id(c, r), j: WALL_RIGHT, p: [cols as f64, y], n: [1.0, 0.0], fnn: fx, ft: 0.0 });
                }
            }
        }
    }
    let walls = if with_walls { Some([0.0, cols as f64, 0.0, rows as f64]) } else { Some([-5.0, cols as f64 + 5.0, -5.0, rows as f64 + 5.0]) };
    frame(&centres, 0.5, 64, cs, walls)
}

/// Triangular lattice of spacing `a`, `cols × rows`, every nearest-neighbour pair in contact
/// with normal force `f`; walls far away (no wall contacts).
pub fn triangular(cols: usize, rows: usize, a: f64, f: f64) -> (Frame, Vec<[f64; 2]>) {
    let h = a * 3f64.sqrt() / 2.0;
    let mut centres = Vec::new();
    for r in 0..rows {
        for c in 0..cols {
            centres.push([c as f64 * a + if r % 2 == 1 { a / 2.0 } else { 0.0 }, r as f64 * h]);
        }
    }
    // use the f32-rounded centres so contacts are exactly midway
    let centres: Vec<[f64; 2]> = centres.iter().map(|c| [c[0] as f32 as f64, c[1] as f32 as f64]).collect();
    let mut cs = Vec::new();
    for i in 0..centres.len() {
        for j in i + 1..centres.len() {
            let (dx, dy) = (centres[j][0] - centres[i][0], centres[j][1] - centres[i][1]);
            let d = dx.hypot(dy);
            if (d - a).abs() < 1e-3 * a {
                cs.push(C {
                    i: i as u32,
                    j: j as u32,
                    p: [centres[i][0] + dx / 2.0, centres[i][1] + dy / 2.0],
                    n: [dx / d, dy / d],
                    fnn: f,
                    ft: 0.0,
                });
            }
        }
    }
    let w = cols as f64 * a + 10.0 * a;
    (frame(&centres, a / 2.0, 64, cs, Some([-w, w, -w, w])), centres)
}
