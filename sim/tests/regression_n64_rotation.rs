//! Regression: a frictionless pile of 64-gons gained rotational energy instead of settling.
//!
//! The torque of the area law (F_N = Y·A/l along the chord normal, applied at the overlap
//! centroid) is not −∂U/∂θ of a potential: turning one grain through a pitch 2π/N against a
//! fixed neighbour does net work (`area_law_torque_is_not_conservative`). At μ = 0 nothing but
//! the tangential contact dashpot (`contact::params::DEFAULT_TANGENTIAL_DAMPING_RATIO`) opposes
//! spin, and near-circular grains have no rotational barrier, so before the dashpot the
//! rotational energy of the `tiny` deposition grew ≈ 1e-5 → 5e-5 J per grain between 0.6 s and
//! 1.8 s for any Δt and γ, and deposition never reached its kinetic-energy threshold.

use quadron_sim::config::Preset;
use quadron_sim::geometry::Scratch;
use quadron_sim::protocol::{generate::generate_grains, world_config};
use quadron_sim::world::{grains::Grains, neighbors::PairSlot, pairs::compute_pair};
use quadron_sim::world::{GrainInit, MaterialParams, World};
use std::f64::consts::PI;

/// (translational, rotational) kinetic energy per grain [J].
fn ke_split(w: &World) -> (f64, f64) {
    let g = w.grains();
    let (mut t, mut r) = (0.0, 0.0);
    for k in 0..g.len() {
        let v = g.vel[k];
        t += 0.5 * g.mass[k] * (v[0] * v[0] + v[1] * v[1]);
        r += 0.5 * g.inertia[k] * v[2] * v[2];
    }
    let n = g.len() as f64;
    (t / n, r / n)
}

/// The deposition of the `tiny` preset with 64-gons (80 grains, μ = 0, gravity, γ = 1): after
/// the pile has formed (0.6 s) its rotational energy must decay by an order of magnitude over
/// the next 0.6 s and end below the deposition threshold.
#[test]
fn regression_n64_rotational_energy_growth() {
    let mut cfg = Preset::Tiny.config();
    cfg.grains.sides = 64;
    let grains = generate_grains(&cfg);
    let mut w = World::new(world_config(&cfg, 1), &grains).unwrap();
    let steps = |t: f64, w: &World| (t / w.dt()).round() as u64;
    let (n1, n2) = (steps(0.6, &w), steps(1.2, &w));
    while w.step_count() < n1 {
        w.step().unwrap();
    }
    let (t1, r1) = ke_split(&w);
    while w.step_count() < n2 {
        w.step().unwrap();
    }
    let (t2, r2) = ke_split(&w);
    eprintln!("KE per grain at 0.6 s: trans {t1:.3e} rot {r1:.3e}; at 1.2 s: trans {t2:.3e} rot {r2:.3e} J");
    assert!(
        r2 < 0.1 * r1,
        "rotational energy did not decay: {r1:.3e} -> {r2:.3e} J per grain"
    );
    let threshold = cfg.deposit.kinetic_energy_per_grain;
    assert!(
        t2 + r2 < threshold,
        "KE {:.3e} J per grain above the deposit threshold {threshold:.1e}",
        t2 + r2
    );
}

/// The mechanism: with both centres and grain i fixed (γ = 0, μ = 0, static overlap), the work
/// ∮τ_j dθ_j of the contact torque over one pitch of grain j vanishes when grain i is in a
/// mirror-symmetric orientation, but not otherwise: the torque has no potential. (The dashpot is
/// absent here: the grains do not move, so v_T = 0.)
#[test]
fn area_law_torque_is_not_conservative() {
    let r = 0.0025;
    let p = MaterialParams {
        damping: 0.0,
        ..MaterialParams::table_i(0.0)
    };
    let n = 64u32;
    let pitch = 2.0 * PI / n as f64;
    let d = 2.0 * r * (PI / n as f64).cos() * (1.0 - 3e-3);
    let loop_work = |theta_i: f64| {
        let init = [
            GrainInit {
                sides: n,
                radius: r,
                x: 0.0,
                y: 0.0,
                angle: theta_i,
            },
            GrainInit {
                sides: n,
                radius: r,
                x: d,
                y: 0.0,
                angle: 0.0,
            },
        ];
        let mut g = Grains::new(&init, &p);
        let mut s = Scratch::default();
        let m = 4000;
        let (mut work, mut fsum, mut prev) = (0.0, 0.0, None);
        for k in 0..=m {
            let th = pitch * k as f64 / m as f64;
            g.theta[1] = th;
            g.pos[1][2] = th.cos();
            g.pos[1][3] = th.sin();
            let mut slot = PairSlot {
                i: 0,
                j: 1,
                a_prev: -1.0,
                ..Default::default()
            };
            let mut out = [0.0; 4];
            compute_pair(&mut slot, &mut out, &g, &p, 1e-6, &mut s);
            if let Some(tp) = prev {
                work += 0.5 * (out[3] + tp) * pitch / m as f64;
            }
            prev = Some(out[3]);
            fsum += slot.fnorm / (m + 1) as f64;
        }
        work / (fsum * r * pitch)
    };
    let symmetric = loop_work(0.0);
    let skew = loop_work(0.25 * pitch);
    eprintln!("loop work / (F_N r 2π/N): symmetric {symmetric:.2e}, skew {skew:.2e}");
    assert!(symmetric.abs() < 1e-9, "{symmetric}");
    assert!(skew.abs() > 1e-4, "{skew}");
}
