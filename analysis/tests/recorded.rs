//! Exact checks on a real recording: `tests/data/tiny_n6.mcap`, a `tiny` run of the simulator
//! (80 hexagons, μ = 0.5, seed 1; regenerate with `scripts/make-fixtures.sh`).
//!
//! - Euler's relation on every frame (outer face and excluded wall cells counted) and the
//!   ⟨k⟩–z relation with its boundary terms, exactly;
//! - the stress identity Σ_p A_p σ_p = boundary term, to rounding, on every frame;
//! - on the relaxed packing (the last frame of the relaxation phase, before shear) the
//!   area-weighted mean stress matches the wall pressures within 1 %.

use quadron::load::RecordReader;
use quadron::Phase;
use quadron_analysis::frame_analysis::{analyze_frame, Options, StageTimes};
use quadron_analysis::rattlers::RattlerOptions;
use quadron_analysis::stress::frame_identity;

const FIXTURE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/data/tiny_n6.mcap");

fn frames() -> Vec<quadron::model::Frame> {
    let r = RecordReader::open(FIXTURE).expect("fixture (scripts/make-fixtures.sh)");
    assert_eq!(r.run().sides, 6);
    let mut it = r.frames().unwrap();
    let f: Vec<_> = it.by_ref().map(|f| f.unwrap()).collect();
    assert!(it.damage().is_empty());
    f
}

#[test]
fn euler_and_k_relation_hold_exactly_on_every_recorded_frame() {
    let frames = frames();
    assert!(frames.len() >= 30, "{} frames", frames.len());
    let mut with_cells = 0;
    for f in &frames {
        let r = analyze_frame(f, &Options::default(), &mut StageTimes::default()).unwrap();
        assert!(r.row.euler_ok, "frame {}: {:?}", f.index(), r.row.euler);
        assert!(r.row.k_relation.exact(), "frame {}: {:?}", f.index(), r.row.k_relation);
        if r.row.cells > 0 {
            with_cells += 1;
            assert!((r.row.mean_k - r.row.k_predicted).abs() <= 1e-9 * r.row.mean_k, "frame {}", f.index());
        }
    }
    assert!(with_cells >= frames.len() - 4, "only {with_cells} frames have cells");
}

#[test]
fn stress_identity_holds_to_rounding_on_every_recorded_frame() {
    for f in frames() {
        let (id, box_area) = frame_identity(&f, RattlerOptions::default()).unwrap();
        assert!(box_area > 0.0);
        assert!(id.residual() < 1e-9, "frame {}: residual {:e}", f.index(), id.residual());
    }
}

#[test]
fn area_weighted_mean_stress_matches_the_wall_pressures_on_the_relaxed_packing() {
    let frames = frames();
    let relaxed = frames
        .iter()
        .filter(|f| f.walls.phase == Phase::Relax as i32)
        .last()
        .expect("a frame of the relaxation phase");
    assert_eq!(relaxed.walls.strain, 0.0);
    let r = analyze_frame(relaxed, &Options::default(), &mut StageTimes::default()).unwrap();
    let w = &relaxed.walls;
    let p_side = 0.5 * (w.pressure_left + w.pressure_right);
    let p_vert = 0.5 * (w.pressure_top + w.pressure_bottom);
    let [sxx, sxy, syy] = r.row.mean_stress;
    assert!((sxx / p_side - 1.0).abs() < 0.01, "σxx = {sxx} vs side walls {p_side}");
    assert!((syy / p_vert - 1.0).abs() < 0.01, "σyy = {syy} vs top/bottom {p_vert}");
    // σxy need not vanish: with frictionless walls the mean shear stress is the first moment
    // of the wall loads, (X_top − X_bottom)·F_v / A, non-zero when the top load sits off the
    // bottom one (torque balance makes it symmetric). It must equal the boundary term's.
    let [bxx, bxy, byy] = r.row.boundary_stress;
    let scale = r.row.box_area / r.row.area_total;
    assert!((sxy - bxy * scale).abs() < 1e-3 * p_side, "σxy = {sxy} vs boundary {}", bxy * scale);
    // The boundary term over the box area is the wall pressure (static equilibrium).
    assert!((bxx / p_side - 1.0).abs() < 0.01 && (byy / p_vert - 1.0).abs() < 0.01, "{bxx} {byy}");
    // And the walls hold P0.
    let p0 = RecordReader::open(FIXTURE).unwrap().run().pressure;
    assert!((p_side / p0 - 1.0).abs() < 0.02, "{p_side} vs P0 = {p0}");
}
