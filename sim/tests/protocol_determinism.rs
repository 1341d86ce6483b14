//! Same config + seed ⇒ identical analysis channels (`/particles`, `/contacts`, `/walls`) and
//! `/stats`, for 1 and 2 threads.

use std::sync::atomic::AtomicBool;

use quadron_sim::config::Preset;
use quadron_sim::protocol::{run_protocol, MemorySink, Silent};

fn run(threads: usize) -> MemorySink {
    let cfg = Preset::Tiny.config();
    let mut sink = MemorySink::default();
    run_protocol(&cfg, threads, &mut sink, &mut Silent, &AtomicBool::new(false)).expect("tiny run");
    sink
}

#[test]
fn one_and_two_threads_record_identical_channels() {
    let a = run(1);
    let b = run(2);
    assert_eq!(a.frames.len(), b.frames.len());
    for (fa, fb) in a.frames.iter().zip(&b.frames) {
        // Bit-level comparison (f32 columns compared by bits, so -0.0 ≠ 0.0 would show).
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let (pa, pb) = (&fa.particles, &fb.particles);
        for (ca, cb) in [(&pa.x, &pb.x), (&pa.y, &pb.y), (&pa.angle, &pb.angle), (&pa.vx, &pb.vx), (&pa.omega, &pb.omega)] {
            assert_eq!(bits(ca), bits(cb), "frame {}", fa.index());
        }
        let (ca, cb) = (&fa.contacts, &fb.contacts);
        assert_eq!((&ca.i, &ca.j), (&cb.i, &cb.j), "frame {}", fa.index());
        for (xa, xb) in [(&ca.normal_force, &cb.normal_force), (&ca.tangential_force, &cb.tangential_force), (&ca.overlap_area, &cb.overlap_area), (&ca.x, &cb.x)] {
            assert_eq!(bits(xa), bits(xb), "frame {}", fa.index());
        }
        assert_eq!(fa, fb);
    }
    assert_eq!(a.walls, b.walls);
    assert_eq!(a.stats, b.stats);
    assert_eq!(a.run.as_ref().map(|r| &r.config_toml), b.run.as_ref().map(|r| &r.config_toml));
}
