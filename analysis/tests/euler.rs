//! Euler's relation, the ⟨k⟩–z relation and the stress identity on random disordered packings.

use proptest::prelude::*;
use quadron_analysis::bench::jittered_lattice;
use quadron_analysis::cells::Faces;
use quadron_analysis::frame_analysis::{analyze_frame, Options, StageTimes};
use quadron_analysis::load::FrameView;
use quadron_analysis::network::Network;
use quadron_analysis::rattlers::{find_rattlers, RattlerOptions};

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn euler_and_k_relation_hold_on_random_packings(
        seed in 0u64..1_000_000,
        n in 30usize..600,
        jitter in 0.0f64..0.03,
        vacancy in 0.0f64..0.2,
        min_contacts in 0u32..4,
    ) {
        let f = jittered_lattice(n, 1e-3, jitter, vacancy, seed);
        let v = FrameView::new(&f).unwrap();
        let rat = find_rattlers(v.n, &v.ci, &v.cj, RattlerOptions { min_contacts });
        let net = Network::build(&v, &rat.active_contact);
        let faces = Faces::trace(&net);
        let e = faces.euler(&net);
        prop_assert!(e.holds(), "{e:?}");
        prop_assert_eq!(e.walks, e.interior + e.wall + e.outer);
        let kr = faces.k_relation(&net, &rat.active_grain);
        // (isolated kept grains add 1 to N and to C: the relation still holds)
        prop_assert!(kr.exact(), "{kr:?}");
        if kr.cells > 0 {
            prop_assert!((kr.mean_k() - kr.predicted()).abs() < 1e-9 * kr.mean_k());
        }
        let r = analyze_frame(&f, &Options { rattlers: RattlerOptions { min_contacts }, ..Default::default() }, &mut StageTimes::default()).unwrap();
        prop_assert!(r.row.euler_ok);
        prop_assert!(r.row.identity_residual < 1e-9, "{}", r.row.identity_residual);
        for c in 0..r.cells.len() {
            prop_assert!(r.cells.k[c] >= 3);
            prop_assert!(r.cells.area[c] > 0.0);
            if r.cells.alpha[c].is_finite() {
                prop_assert!(r.cells.alpha[c] >= 1.0);
                prop_assert!(r.cells.theta_c[c] > -90.0 && r.cells.theta_c[c] <= 90.0);
            }
            if r.cells.s1[c].is_finite() {
                prop_assert!(r.cells.s1[c] >= r.cells.s2[c]);
                prop_assert!(r.cells.dtheta[c].is_nan() || (r.cells.dtheta[c] > -90.0 && r.cells.dtheta[c] <= 90.0));
            }
        }
    }
}

#[test]
fn bulk_k_is_approached_for_large_packings() {
    // the boundary terms shrink like N^(-1/2): ⟨k⟩ → 2z/(z−2)
    let mut gaps = Vec::new();
    for n in [400usize, 6400] {
        let f = jittered_lattice(n, 1e-3, 0.012, 0.03, 3);
        let r = analyze_frame(&f, &Options::default(), &mut StageTimes::default()).unwrap();
        assert!((r.row.mean_k - r.row.k_predicted).abs() < 1e-9);
        gaps.push((r.row.mean_k - r.row.k_bulk).abs() / r.row.k_bulk);
    }
    assert!(gaps[1] < 0.6 * gaps[0], "{gaps:?}");
}
