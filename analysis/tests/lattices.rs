//! Hand-built lattices: cell orders, quadron areas and stresses against analytic values.

mod common;

use common::*;
use quadron_analysis::cells::{FaceKind, Faces, INCOMPLETE_AREA};
use quadron_analysis::frame_analysis::{analyze_frame, Options, StageTimes};
use quadron_analysis::load::FrameView;
use quadron_analysis::network::Network;
use quadron_analysis::rattlers::{find_rattlers, RattlerOptions};
use quadron_analysis::stress::{stress_identity, CellWeight};

fn run(f: &quadron::model::Frame, opts: Options) -> quadron_analysis::frame_analysis::FrameResult {
    analyze_frame(f, &opts, &mut StageTimes::default()).unwrap()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

#[test]
fn triangular_packing_has_only_k3_cells_and_analytic_stress() {
    let (a, force) = (0.01, 2.0);
    let (f, centres) = triangular(12, 10, a, force);
    let r = run(&f, Options::default());
    assert!(r.row.euler_ok);
    assert!(r.cells.len() > 150, "{}", r.cells.len());
    assert!(r.cells.k.iter().all(|&k| k == 3), "{:?}", r.cells.k);
    assert_eq!(r.row.k_counts[0] as usize, r.cells.len());
    // interior grains: A_p = hexagon area √3/2 a², σ_p = √3 F / a · I
    let sig = 3f64.sqrt() * force / a;
    let mut checked = 0;
    for g in 0..centres.len() {
        if r.grains.contacts[g] == 6 && !r.grains.touches_outer[g] {
            assert!(close(r.grains.a_p[g], 3f64.sqrt() / 2.0 * a * a, 1e-5), "{}", r.grains.a_p[g]);
            assert!(close(r.grains.sxx[g], sig, 1e-5) && close(r.grains.syy[g], sig, 1e-5));
            assert!(r.grains.sxy[g].abs() < 1e-5 * sig);
            checked += 1;
        }
    }
    assert!(checked > 60, "{checked}");
    // cells away from the boundary: σ_c = σ_p, h = 0
    let mut cells = 0;
    for c in 0..r.cells.len() {
        if r.cells.flags[c] & INCOMPLETE_AREA == 0 {
            assert!(close(r.cells.sxx[c], sig, 1e-5) && close(r.cells.syy[c], sig, 1e-5));
            assert!(r.cells.h[c].abs() < 1e-5);
            // the cell's quadron area: medial triangle plus three kites' grain parts = 6 × a²/(4√3) / 2
            assert!(close(r.cells.area[c], 3.0 * a * a / (4.0 * 3f64.sqrt()), 1e-5), "{}", r.cells.area[c]);
            assert!(r.cells.alpha[c].is_nan());
            cells += 1;
        }
    }
    assert!(cells > 100);
}

#[test]
fn square_packing_with_walls_has_k4_cells_and_exact_stresses() {
    let (fx, fy) = (3.0, 1.0);
    let f = square(8, 6, fx, fy, true);
    for weight in [CellWeight::Quadron, CellWeight::Grain] {
        let r = run(&f, Options { weight, ..Default::default() });
        assert!(r.row.euler_ok);
        assert_eq!(r.row.rattlers, 0);
        assert_eq!(r.cells.len(), 7 * 5);
        assert!(r.cells.k.iter().all(|&k| k == 4));
        // wall cells: 7 per long side ×2 + 5 per short side ×2 + 4 corners
        assert_eq!(r.row.wall_cells, 2 * 7 + 2 * 5 + 4);
        assert_eq!(r.row.outer_faces, 1);
        // quadrons tile the box exactly, and the boundary identity is exact
        assert!(close(r.row.area_total, 48.0, 1e-12), "{}", r.row.area_total);
        assert!(r.row.identity_residual < 1e-13);
        assert!(close(r.row.mean_stress[0], fx, 1e-12) && close(r.row.mean_stress[2], fy, 1e-12));
        assert!(r.row.mean_stress[1].abs() < 1e-12);
        assert_eq!(r.row.boundary_stress, [fx, 0.0, fy]);
        for g in 0..48 {
            let (c, rw) = (g % 8, g / 8);
            if c > 0 && c < 7 && rw > 0 && rw < 5 {
                assert_eq!(r.grains.a_p[g], 1.0);
                assert_eq!([r.grains.sxx[g], r.grains.sxy[g], r.grains.syy[g]], [fx, 0.0, fy]);
            }
        }
        // interior cells whose four grains are all away from the walls: σ_c exact
        let mut n = 0;
        for c in 0..r.cells.len() {
            let (x, y) = (r.cells.cx[c], r.cells.cy[c]);
            if x > 1.5 && x < 6.5 && y > 1.5 && y < 4.5 {
                assert_eq!([r.cells.sxx[c], r.cells.sxy[c], r.cells.syy[c]], [fx, 0.0, fy]);
                assert_eq!((r.cells.s1[c], r.cells.s2[c], r.cells.p[c]), (fx, fy, 2.0));
                assert_eq!((r.cells.h[c], r.cells.ratio[c], r.cells.theta_s[c]), (0.5, 3.0, 0.0));
                assert!((r.cells.alpha[c] - 1.0).abs() < 1e-12, "square cell → circle");
                assert_eq!(r.cells.area[c], 1.0);
                n += 1;
            }
        }
        assert_eq!(n, 15, "cells checked");
    }
}

#[test]
fn square_packing_without_walls_reports_the_outer_face() {
    let f = square(5, 4, 1.0, 1.0, false);
    let r = run(&f, Options::default());
    assert_eq!(r.cells.len(), 4 * 3);
    assert!(r.row.euler_ok);
    // the lattice's outer boundary + the inner and outer side of the (contact-free) wall ring
    assert_eq!(r.row.outer_faces, 3);
    assert_eq!(r.row.wall_cells, 0);
    assert!(r.cells.flags.iter().any(|&fl| fl & INCOMPLETE_AREA != 0));
}

#[test]
fn ring_of_eight_is_one_k8_cell() {
    let r0 = 1.0f64;
    let big = r0 / (std::f64::consts::PI / 8.0).sin();
    let centres: Vec<[f64; 2]> = (0..8)
        .map(|i| {
            let t = std::f64::consts::TAU * i as f64 / 8.0;
            [big * t.cos(), big * t.sin()]
        })
        .collect();
    let mut cs = Vec::new();
    for i in 0..8u32 {
        let j = (i + 1) % 8;
        let (a, b) = (centres[i as usize], centres[j as usize]);
        let d = ((b[0] - a[0]).hypot(b[1] - a[1])).max(1e-300);
        let n = [(b[0] - a[0]) / d, (b[1] - a[1]) / d];
        let (lo, hi, n) = if i < j { (i, j, n) } else { (j, i, [-n[0], -n[1]]) };
        cs.push(C { i: lo, j: hi, p: [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0], n, fnn: 1.0, ft: 0.0 });
    }
    let f = frame(&centres, r0, 64, cs, Some([-10.0, 10.0, -10.0, 10.0]));
    let r = run(&f, Options::default());
    assert_eq!(r.cells.k, vec![8]);
    assert_eq!(r.row.k_counts[5], 1);
    assert!(r.row.euler_ok);
    assert_eq!((r.row.euler.vertices, r.row.euler.edges, r.row.euler.walks, r.row.euler.components), (12, 12, 4, 2));
    assert!((r.cells.alpha[0] - 1.0).abs() < 1e-6, "regular octagon → circle: {}", r.cells.alpha[0]);
    assert!(r.cells.cx[0].abs() < 1e-6 && r.cells.cy[0].abs() < 1e-6);
    // a single-contact tail on the ring is a rattler and does not change the cell
    let v = FrameView::new(&f).unwrap();
    let rat = find_rattlers(v.n, &v.ci, &v.cj, RattlerOptions::default());
    assert_eq!(rat.rattlers, 0);
}

#[test]
fn frame_without_cells_is_reported() {
    let f = frame(&[[0.0, 0.0], [5.0, 0.0]], 1.0, 6, vec![], Some([-10.0, 10.0, -10.0, 10.0]));
    let r = run(&f, Options::default());
    assert!(r.cells.is_empty());
    assert_eq!(r.row.rattlers, 2);
    assert!(r.warnings.iter().any(|w| w.contains("no interior cells")), "{:?}", r.warnings);
}

#[test]
fn stress_identity_is_exact_with_unbalanced_forces_and_friction() {
    // a jittered lattice with random tangential forces: Σ M_p = B + Σ r ⊗ F_net exactly
    let f = quadron_analysis::bench::jittered_lattice(600, 1.0, 0.02, 0.05, 7);
    let v = FrameView::new(&f).unwrap();
    let rat = find_rattlers(v.n, &v.ci, &v.cj, RattlerOptions::default());
    let id = stress_identity(&v, &rat.active_grain, &rat.active_contact);
    assert!(id.residual() < 1e-12, "{}", id.residual());
    // and the faces of that frame satisfy Euler and the ⟨k⟩ relation exactly
    let net = Network::build(&v, &rat.active_contact);
    let faces = Faces::trace(&net);
    assert!(faces.euler(&net).holds());
    let kr = faces.k_relation(&net, &rat.active_grain);
    assert!(kr.exact(), "{kr:?}");
    assert!((kr.mean_k() - kr.predicted()).abs() < 1e-12);
    assert!(faces.kind.iter().filter(|&&k| k == FaceKind::Interior).count() > 300);
}
