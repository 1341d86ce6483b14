//! Same config + seed ⇒ identical analysis channels (`/particles`, `/contacts`, `/walls`) and
//! `/stats`, for 1 and 2 threads.

use std::sync::atomic::AtomicBool;

use quadron_sim::config::{validate, Preset, SimConfig};
use quadron_sim::protocol::{run_protocol, MemorySink, Silent};

fn run_cfg(cfg: &SimConfig, threads: usize) -> MemorySink {
    validate(cfg).unwrap();
    let mut sink = MemorySink::default();
    run_protocol(cfg, threads, &mut sink, &mut Silent, &AtomicBool::new(false)).expect("run");
    sink
}

fn run(threads: usize) -> MemorySink {
    run_cfg(&Preset::Tiny.config(), threads)
}

fn assert_identical(a: &MemorySink, b: &MemorySink) {
    assert!(!a.frames.is_empty());
    assert_eq!(a.frames.len(), b.frames.len());
    for (fa, fb) in a.frames.iter().zip(&b.frames) {
        assert_eq!(fa, fb, "frame {}", fa.index());
    }
    assert_eq!(a.walls, b.walls);
    assert_eq!(a.stats, b.stats);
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

/// The tiny run fits in one block of the engine's parallel loops (256 grains / pairs); this
/// one has 270 grains and ~10³ candidate pairs, so 2 threads really split the work.
#[test]
fn multi_block_run_is_thread_independent_of_the_thread_count() {
    let mut cfg = Preset::Tiny.config();
    cfg.grains.count = 270;
    cfg.domain.half_width = 0.08;
    cfg.domain.height = 0.19;
    cfg.shear.strain_max = 0.02;
    let a = run_cfg(&cfg, 1);
    assert_eq!(a.frames.len(), 4 + 20);
    assert!(a.frames.last().unwrap().contact_count() > 256, "several pair blocks");
    assert_identical(&a, &run_cfg(&cfg, 2));
}
