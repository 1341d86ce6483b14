//! Step 9 — one frame through the whole pipeline, into column outputs.
//!
//! [`analyze_frame`] runs load → rattlers → network → cells → quadrons → stresses → ellipses →
//! orientations and returns a [`FrameResult`]: one [`FrameRow`], the per-cell columns
//! ([`CellColumns`], interior cells only) and the per-grain columns ([`GrainColumns`]).
//! [`StageTimes`] accumulates the time per stage (for `cells bench`).

use quadron::model::Frame;

use crate::cpu_clock::CpuClock;
use crate::cells::{Faces, FaceKind, INCOMPLETE_AREA, NON_SIMPLE, TENSILE};
use crate::ellipse;
use crate::load::FrameView;
use crate::network::Network;
use crate::orientation::orientation;
use crate::quadrons::quadrons;
use crate::rattlers::find_rattlers;
use crate::stress::{contact_sums, principal, sym_over, CellWeight};
use crate::Result;

pub use crate::frame_columns::*;


/// Analyse one frame.
#[multiversion::multiversion(targets("x86_64+avx2+bmi1+bmi2+fma+lzcnt+popcnt+movbe+f16c"))]
pub fn analyze_frame(frame: &Frame, opts: &Options, times: &mut StageTimes) -> Result<FrameResult> {
    let mut t = CpuClock::start_if(times.timed);
    let v = FrameView::new(frame)?;
    let n = v.n;
    let rat = find_rattlers(n, &v.ci, &v.cj, opts.rattlers);
    times.rattlers += t.lap();
    let net = Network::build(&v, &rat.active_contact);
    times.network += t.lap();
    let faces = Faces::trace(&net);
    times.cells += t.lap();
    let q = quadrons(&net, &faces, (v.x, v.y), opts.grain_point, opts.centroid);
    times.quadrons += t.lap();

    // grain stresses
    let sums = contact_sums(&v, &rat.active_contact);
    let m = &sums.moments;
    let mut gsig = vec![[f64::NAN; 3]; n];
    let mut sum_m = [0.0f64; 4];
    let mut sum_ap = 0.0;
    for g in 0..n {
        if rat.active_grain[g] {
            for a in 0..4 {
                sum_m[a] += m[g][a];
            }
            sum_ap += q.a_p[g];
            if q.a_p[g] > 0.0 {
                gsig[g] = sym_over(&m[g], q.a_p[g]);
            }
        }
    }
    // cell stresses: the columns are sized first (interior cells, their vertices) and written
    // by index; every column is resliced to the nc cells, so that an index below nc needs no
    // bounds check (24 columns a cell)
    let mut interior = Vec::with_capacity(faces.len());
    let mut nvert = 0usize;
    for w in 0..faces.len() {
        if faces.kind[w] == FaceKind::Interior {
            interior.push(w as u32);
            nvert += (faces.off[w + 1] - faces.off[w]) as usize;
        }
    }
    let nc = interior.len();
    let mut cells = CellColumns::for_frame(nc, nvert);
    let mut k_counts = [0u32; K_BINS];
    let mut non_simple = 0u32;
    {
        let CellColumns {
            k: k_col, area: area_col, cx, cy, sxx, sxy, syy, s1, s2, p, h, ratio, theta_s, alpha, theta_c, ell_a, ell_b,
            dtheta, tau, tau_over_p, flags: flags_col, voff, vx, vy, ..
        } = &mut cells;
        let interior = &interior[..nc];
        let (k_col, area_col, cx, cy) = (&mut k_col[..nc], &mut area_col[..nc], &mut cx[..nc], &mut cy[..nc]);
        let (sxx, sxy, syy, flags_col, voff) = (&mut sxx[..nc], &mut sxy[..nc], &mut syy[..nc], &mut flags_col[..nc], &mut voff[..nc + 1]);
        voff[0] = 0;
        let mut vo = 0;
        for c in 0..nc {
            let w = interior[c] as usize;
            // the walk's origins and points, in walk order ([`Faces::x`])
            let r = faces.range(w);
            let origin = &faces.origin[r.clone()];
            let k = origin.len();
            let (wx, wy, a_pc) = (&faces.x[r.clone()][..k], &faces.y[r.clone()][..k], &q.a_pc[r][..k]);
            let (mut ws, mut s) = (0.0, [0.0f64; 3]);
            let mut area = 0.0;
            let mut flags = faces.flags[w];
            for (&g, &apc) in origin.iter().zip(a_pc) {
                let g = g as usize;
                area += apc;
                if q.touches_outer[g] {
                    flags |= INCOMPLETE_AREA;
                }
                let wt = match opts.weight {
                    CellWeight::Quadron => apc,
                    CellWeight::Grain => q.a_p[g],
                };
                ws += wt;
                for a in 0..3 {
                    s[a] += wt * gsig[g][a];
                }
            }
            if flags & NON_SIMPLE != 0 {
                non_simple += 1;
            } else {
                k_counts[k.clamp(3, K_MAX) - 3] += 1;
            }
            k_col[c] = k as u32;
            area_col[c] = area;
            cx[c] = q.cx[w];
            cy[c] = q.cy[w];
            flags_col[c] = flags;
            // the vertices, in f32 for the table and for the ellipse fits: an interior cell
            // touches no wall, so its vertices are contact points, recorded as f32 (not box
            // corners), and the f32 copy holds them exactly
            let verts = vo..vo + k;
            for (((&x, &y), x32), y32) in wx.iter().zip(wy).zip(&mut vx[verts.clone()]).zip(&mut vy[verts]) {
                (*x32, *y32) = (x as f32, y as f32);
                debug_assert!(*x32 as f64 == x && *y32 as f64 == y, "an interior cell's vertex is an f32 contact point");
            }
            vo += k;
            voff[c + 1] = vo as u32;
            sxx[c] = s[0] / ws;
            sxy[c] = s[1] / ws;
            syy[c] = s[2] / ws;
        }
        times.stress += t.lap();
        let (s1, s2, p, h, ratio, theta_s) = (&mut s1[..nc], &mut s2[..nc], &mut p[..nc], &mut h[..nc], &mut ratio[..nc], &mut theta_s[..nc]);
        let (alpha, theta_c, ell_a, ell_b) = (&mut alpha[..nc], &mut theta_c[..nc], &mut ell_a[..nc], &mut ell_b[..nc]);
        let (dtheta, tau, tau_over_p) = (&mut dtheta[..nc], &mut tau[..nc], &mut tau_over_p[..nc]);
        for c in 0..nc {
            let pr = principal([sxx[c], sxy[c], syy[c]]);
            let r = voff[c] as usize..voff[c + 1] as usize;
            let el = ellipse::fit(&vx[r.clone()], &vy[r], cx[c], cy[c]);
            let o = orientation(el.theta_deg, &pr);
            let mut flags = flags_col[c] | el.flags;
            if !(pr.s2 > 0.0) {
                flags |= TENSILE;
            }
            flags_col[c] = flags;
            s1[c] = pr.s1;
            s2[c] = pr.s2;
            p[c] = pr.p;
            h[c] = pr.h;
            ratio[c] = pr.ratio;
            theta_s[c] = pr.theta_deg;
            alpha[c] = el.alpha;
            theta_c[c] = el.theta_deg;
            ell_a[c] = el.a;
            ell_b[c] = el.b;
            dtheta[c] = o.dtheta_deg;
            tau[c] = o.tau;
            tau_over_p[c] = o.tau_over_p;
        }
    }
    times.ellipse += t.lap();

    // frame row
    let euler = faces.euler(&net);
    let kr = faces.k_relation(&net, &rat.active_grain);
    let ident = sums.identity(&v, &rat.active_grain);
    let active = n - rat.rattlers;
    // the kept contacts are the network's edges
    let (gg, gw) = (net.grain_contacts() as u32, net.wall_contacts() as u32);
    let [l, r, b, tp] = v.bounds;
    let box_area = (r - l) * (tp - b);
    let area_total = sum_ap + q.wall_area;
    let wl = &frame.walls;
    let mut warnings = Vec::new();
    if cells.is_empty() {
        warnings.push(format!(
            "frame {} (t = {} s): no interior cells ({} grains, {} rattlers, {} kept contacts): nothing to analyse in this frame",
            frame.index(), frame.time(), n, rat.rattlers, gg + gw
        ));
    }
    if !euler.holds() {
        warnings.push(format!(
            "frame {} (t = {} s): Euler's relation fails (V={} E={} W={} C={}): the contact network is not planar",
            frame.index(), frame.time(), euler.vertices, euler.edges, euler.walks, euler.components
        ));
    }
    let row = FrameRow {
        frame: frame.index(),
        time: frame.time(),
        phase: frame.particles.phase,
        strain: wl.strain,
        walls: [wl.left, wl.right, wl.bottom, wl.top],
        pressures: [wl.pressure_left, wl.pressure_right, wl.pressure_bottom, wl.pressure_top],
        grains: n as u32,
        rattlers: rat.rattlers as u32,
        rattler_fraction: rat.fraction(),
        contacts_gg: gg,
        contacts_wall: gw,
        z: if active > 0 { (2.0 * gg as f64 + gw as f64) / active as f64 } else { f64::NAN },
        z_gg: if active > 0 { 2.0 * gg as f64 / active as f64 } else { f64::NAN },
        cells: cells.len() as u32,
        wall_cells: euler.wall as u32,
        outer_faces: euler.outer as u32,
        non_simple,
        k_counts,
        mean_k: kr.mean_k(),
        k_bulk: kr.bulk(),
        k_predicted: kr.predicted(),
        euler,
        euler_ok: euler.holds(),
        k_relation: kr,
        identity_residual: ident.residual(),
        mean_stress: sym_over(&sum_m, area_total),
        boundary_stress: sym_over(&ident.boundary, box_area),
        area_total,
        box_area,
    };
    // grains
    let mut grains = GrainColumns {
        id: frame.particles.id.clone(),
        rattler: rat.active_grain.iter().map(|&a| !a).collect(),
        contacts: rat.degree,
        touches_outer: q.touches_outer,
        a_p: q.a_p,
        ..Default::default()
    };
    grains.sxx = gsig.iter().map(|s| s[0]).collect();
    grains.sxy = gsig.iter().map(|s| s[1]).collect();
    grains.syy = gsig.iter().map(|s| s[2]).collect();
    Ok(FrameResult { row, cells, grains, warnings })
}
