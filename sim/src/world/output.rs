//! What the world reports: contact statistics and the `/particles` and `/contacts` columns.

use super::walls::WALLS;
use super::World;
use crate::geometry::angle::wrap_angle;
use quadron::{Contacts, Particles};

/// Summary of the contacts of the last step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactStats {
    /// Grain–grain contacts (A > 0).
    pub contacts: u32,
    /// Grain–wall contacts.
    pub wall_contacts: u32,
    /// Mean of A / area of the smaller grain over grain–grain contacts (0 if none).
    pub mean_overlap: f64,
    /// Maximum of A / area of the smaller grain (the grain's own area for wall contacts).
    pub max_overlap: f64,
    /// Coordination number 2·(grain–grain contacts)/grains.
    pub coordination: f64,
}

impl World {
    /// Contact statistics of the last step.
    pub fn contact_stats(&self) -> ContactStats {
        let g = &self.grains;
        let mut s = ContactStats::default();
        let mut sum = 0.0;
        for p in self.nl.pairs.iter().filter(|p| p.active) {
            let f = p.area / g.area[p.i as usize].min(g.area[p.j as usize]);
            s.contacts += 1;
            sum += f;
            s.max_overlap = s.max_overlap.max(f);
        }
        for (k, ws) in self.wall_slots.iter().enumerate() {
            for w in ws.iter().filter(|w| w.area > 0.0) {
                s.wall_contacts += 1;
                s.max_overlap = s.max_overlap.max(w.area / g.area[k]);
            }
        }
        if s.contacts > 0 {
            s.mean_overlap = sum / s.contacts as f64;
        }
        if !g.is_empty() {
            s.coordination = 2.0 * s.contacts as f64 / g.len() as f64;
        }
        s
    }

    /// Fill the per-grain columns of `/particles` (f32); header fields are the caller's.
    pub fn fill_particles(&self, out: &mut Particles) {
        let g = &self.grains;
        let n = g.len();
        out.id.clear();
        out.id.extend(0..n as u32);
        out.sides.clear();
        out.sides.extend_from_slice(&g.sides);
        let f32s = |v: &mut Vec<f32>, it: &mut dyn Iterator<Item = f64>| {
            v.clear();
            v.extend(it.map(|x| x as f32));
        };
        f32s(&mut out.radius, &mut g.radius.iter().copied());
        f32s(&mut out.x, &mut g.pos.iter().map(|p| p[0]));
        f32s(&mut out.y, &mut g.pos.iter().map(|p| p[1]));
        f32s(&mut out.angle, &mut g.theta.iter().map(|&t| wrap_angle(t)));
        f32s(&mut out.vx, &mut g.vel.iter().map(|v| v[0]));
        f32s(&mut out.vy, &mut g.vel.iter().map(|v| v[1]));
        f32s(&mut out.omega, &mut g.vel.iter().map(|v| v[2]));
        f32s(&mut out.mass, &mut g.mass.iter().copied());
        f32s(&mut out.inertia, &mut g.inertia.iter().copied());
    }

    /// Fill the per-contact columns of `/contacts`, sorted by (i, j); wall contacts have
    /// j = the wall id (> every grain id, so they follow the grain contacts of i). Convention:
    /// n from i to j, t = (−n_y, n_x), force by i on j = F_N n + F_T t.
    pub fn fill_contacts(&self, out: &mut Contacts) {
        out.i.clear();
        out.j.clear();
        out.x.clear();
        out.y.clear();
        out.nx.clear();
        out.ny.clear();
        out.normal_force.clear();
        out.tangential_force.clear();
        out.overlap_area.clear();
        out.sliding.clear();
        let mut push =
            |i: u32, j: u32, p: [f64; 2], n: [f64; 2], fnorm: f64, ft: f64, a: f64, sl: bool| {
                out.i.push(i);
                out.j.push(j);
                out.x.push(p[0] as f32);
                out.y.push(p[1] as f32);
                out.nx.push(n[0] as f32);
                out.ny.push(n[1] as f32);
                out.normal_force.push(fnorm as f32);
                out.tangential_force.push(ft as f32);
                out.overlap_area.push(a as f32);
                out.sliding.push(sl);
            };
        // wall ids in increasing order
        let mut wall_order: Vec<(u32, usize)> = WALLS
            .iter()
            .map(|w| (w.id(), super::walls::index(*w)))
            .collect();
        wall_order.sort_unstable();
        let pairs = &self.nl.pairs;
        let mut k = 0;
        for i in 0..self.grains.len() {
            while k < pairs.len() && pairs[k].i as usize == i {
                let p = &pairs[k];
                if p.active {
                    push(p.i, p.j, p.p, p.n, p.fnorm, p.ft, p.area, p.sliding);
                }
                k += 1;
            }
            for &(id, w) in &wall_order {
                let s = &self.wall_slots[i][w];
                if s.area > 0.0 {
                    let (n, _) = super::walls::normal(w);
                    push(i as u32, id, s.p, n, s.fnorm, 0.0, s.area, false);
                }
            }
        }
    }
}
