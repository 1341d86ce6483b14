//! Narrow-phase micro-benchmark on a relaxed benchmark pile: the funnel of the Verlet pairs
//! (circle reject, separating axis, clipping) and the time per pair evaluation.
//! Run: `cargo run --release -p quadron-sim --example narrow -- SCENE SIDES [REPS]`; the relaxed
//! state is cached next to /tmp so that repeated runs skip the ~10 s preparation.

use quadron_sim::bench::{bench_world, load_scene, BENCH_RELAX_MAX_STEPS, BENCH_RELAX_TARGET};
use quadron_sim::geometry::overlap::{select_chain, Chain};
use quadron_sim::geometry::separation::facing_edges_separate;
use quadron_sim::geometry::{polygon_overlap, Scratch};
use quadron_sim::world::grains::Grains;
use quadron_sim::world::neighbors::NeighborList;
use quadron_sim::world::pairs::{compute_pair, compute_pair_certified};
use quadron_sim::world::{GrainInit, MaterialParams};
use std::time::Instant;

/// CPU time of this thread [s] (`/proc/thread-self/schedstat`, ns; wall time elsewhere): the
/// machine is shared, so wall time overstates the cost.
fn cpu_now() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map(|ns| ns * 1e-9)
        .unwrap_or(0.0)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene = &args[0];
    let sides: u32 = args[1].parse().unwrap();
    let reps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(200);
    let cache = format!("/tmp/relaxed_N{sides}.txt");
    let relaxed: Vec<(f64, f64, f64, f64)> = match load_scene(&cache) {
        Ok(s) => s,
        Err(_) => {
            let s = load_scene(scene).unwrap();
            let mut w = bench_world(&s, sides, 1).unwrap();
            w.relax_overlaps(BENCH_RELAX_TARGET, BENCH_RELAX_MAX_STEPS).unwrap();
            let g = w.grains();
            let out: Vec<_> = (0..g.len())
                .map(|k| (g.pos[k][0], g.pos[k][1], g.radius[k], g.theta[k]))
                .collect();
            let text: String = out
                .iter()
                .map(|p| format!("{:e} {:e} {:e} {:e}\n", p.0, p.1, p.2, p.3))
                .collect();
            std::fs::write(&cache, text).unwrap();
            out
        }
    };
    let init: Vec<GrainInit> = relaxed
        .iter()
        .map(|&(x, y, radius, angle)| GrainInit { sides, radius, x, y, angle })
        .collect();
    let params = MaterialParams::table_i(0.5);
    let g = Grains::new(&init, &params);
    let mut nl = NeighborList::new(0.2 * g.min_radius());
    nl.rebuild(&g);
    let (mut circle, mut sat, mut empty, mut hit, mut edge_sat) = (0, 0, 0, 0, 0);
    let (mut full, mut range_edges) = (0, 0);
    let mut s = Scratch::default();
    for p in &nl.pairs {
        let (i, j) = (p.i as usize, p.j as usize);
        let (a, b) = (g.polygon(i), g.polygon(j));
        let (dx, dy) = (b.c[0] - a.c[0], b.c[1] - a.c[1]);
        let d = (dx * dx + dy * dy).sqrt();
        if d >= a.r + b.r {
            circle += 1;
            continue;
        }
        let fa = select_chain(&a, [dx, dy], d, b.r);
        let fb = select_chain(&b, [-dx, -dy], d, a.r);
        if fa.support + fb.support <= d {
            sat += 1;
            continue;
        }
        for f in [&fa, &fb] {
            match f.chain {
                Chain::Full => full += 1,
                Chain::Range { edges, .. } => range_edges += edges,
            }
        }
        if fa.has_edge && fb.has_edge && facing_edges_separate(&a, &fa, &b, &fb) {
            edge_sat += 1;
        }
        match polygon_overlap(&a, &b, &mut s) {
            Some(_) => hit += 1,
            None => empty += 1,
        }
    }
    println!(
        "pairs {} circle-reject {circle} sat-reject {sat} clip-empty {empty} (edge-SAT rejects {edge_sat}) overlap {hit}",
        nl.pairs.len()
    );
    println!("chains past the centre-line test: {full} full, {range_edges} edges in ranges");
    // separation certificates: how many pairs found apart get one, and their budgets
    {
        let mut slots = nl.pairs.clone();
        let travel = vec![0.0; g.len()];
        let mut out = [0.0; 4];
        let mut budgets: Vec<f64> = Vec::new();
        for slot in slots.iter_mut() {
            compute_pair_certified(slot, &mut out, &g, &travel, &params, 2e-6, &mut s);
            if slot.clear_until > 0.0 {
                budgets.push(slot.clear_until / g.min_radius());
            }
        }
        budgets.sort_by(f64::total_cmp);
        let q = |f: f64| budgets.get((f * budgets.len() as f64) as usize).copied().unwrap_or(0.0);
        println!(
            "certified apart: {} pairs, budget / r_min: 10 % {:.2e}, median {:.2e}, 90 % {:.2e}",
            budgets.len(),
            q(0.1),
            q(0.5),
            q(0.9)
        );
    }
    // time polygon_overlap per class
    let classes: Vec<u8> = nl
        .pairs
        .iter()
        .map(|p| {
            let (i, j) = (p.i as usize, p.j as usize);
            let (a, b) = (g.polygon(i), g.polygon(j));
            let (dx, dy) = (b.c[0] - a.c[0], b.c[1] - a.c[1]);
            let d = (dx * dx + dy * dy).sqrt();
            if d >= a.r + b.r {
                return 0;
            }
            let fa = select_chain(&a, [dx, dy], d, b.r);
            let fb = select_chain(&b, [-dx, -dy], d, a.r);
            if fa.support + fb.support <= d {
                return 1;
            }
            match polygon_overlap(&a, &b, &mut Scratch::default()) {
                Some(_) => 3,
                None => 2,
            }
        })
        .collect();
    let classes_wanted = args.get(3).is_some_and(|a| a == "classes");
    for class in (0..4u8).filter(|_| classes_wanted) {
        let sel: Vec<_> = nl
            .pairs
            .iter()
            .zip(&classes)
            .filter(|(_, &c)| c == class)
            .map(|(p, _)| (p.i as usize, p.j as usize))
            .collect();
        let t = Instant::now();
        let c0 = cpu_now();
        let mut hits = 0usize;
        for _ in 0..reps {
            for &(i, j) in &sel {
                hits += polygon_overlap(&g.polygon(i), &g.polygon(j), &mut s).is_some() as usize;
            }
        }
        let _wall = t.elapsed().as_secs_f64();
        let sec = cpu_now() - c0;
        println!(
            "class {class}: {} pairs, {:.1} ns each, {:.1} us per sweep ({hits})",
            sel.len(),
            sec * 1e9 / (reps * sel.len().max(1)) as f64,
            sec * 1e6 / reps as f64
        );
    }
    let mut out = vec![[0.0; 4]; nl.pairs.len()];
    let t = Instant::now();
    let c0 = cpu_now();
    let mut acc = 0.0;
    for _ in 0..reps {
        for (slot, o) in nl.pairs.iter_mut().zip(out.iter_mut()) {
            acc += compute_pair(slot, o, &g, &params, 2e-6, &mut s);
        }
    }
    // fingerprint of the results: equal bits <=> bit-identical narrow phase
    let mut h: u64 = 0xcbf29ce484222325;
    for (slot, o) in nl.pairs.iter().zip(&out) {
        for v in o.iter().chain(&[slot.ft, slot.area, slot.p[0], slot.p[1], slot.n[0], slot.n[1]]) {
            h = (h ^ v.to_bits()).wrapping_mul(0x100000001b3);
        }
    }
    println!("fingerprint {h:016x}");
    let wall = t.elapsed().as_secs_f64();
    let sec = cpu_now() - c0;
    println!("(wall {wall:.3} s, cpu {sec:.3} s)");
    println!(
        "compute_pair: {:.1} ns per pair, {:.1} us per sweep ({acc:.3e})",
        sec * 1e9 / (reps * nl.pairs.len()) as f64,
        sec * 1e6 / reps as f64
    );
}
