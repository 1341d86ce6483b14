//! The reference workload of `../shared/bench/README.md`: a settled pile in a box (floor y = 0,
//! side walls x = ±0.20 m, lid at 1.2 m), gravity 9.81 m/s², ρ = 2830 kg/m², μ = 0.5,
//! Y = 1e9 N/m, Δt = 2e-6 s, timed after load, reported as particle-steps per second.
//!
//! The shared "settled" scenes are not at rest under this contact law: their grains overlap by
//! up to 96 % (N = 6) / 66 % (N = 64) of the smaller grain's area, i.e. contact forces of ~1e7
//! grain weights at Y = 1e9 N/m, and integrating them as given blows the pile apart in the first
//! step. Loading therefore includes an untimed preparation, [`World::relax_overlaps`] (FIRE
//! minimisation under gravity until every overlap is below [`BENCH_RELAX_TARGET`] of the smaller
//! grain, the overlap level of a settled pile at Y = 1e9 N/m; ~5000 steps, ~10 s), which leaves
//! the pile in place and at rest; the timed steps then integrate a settled pile.

use crate::world::{BoxWalls, GrainInit, MaterialParams, SimError, World, WorldConfig};
use std::path::Path;
use std::time::Instant;

/// Errors of scene loading and benchmarking.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error("cannot read scene {path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("scene {path}, line {line}: expected `x y R theta` (4 numbers), got {text:?}")]
    Parse {
        path: String,
        line: usize,
        text: String,
    },
    #[error(transparent)]
    Sim(#[from] SimError),
}

/// Load a scene file: one grain a line, `x y R theta` (SI units); blank lines and lines starting
/// with `#` are skipped.
pub fn load_scene(path: impl AsRef<Path>) -> Result<Vec<(f64, f64, f64, f64)>, BenchError> {
    let path = path.as_ref();
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| BenchError::Io {
        path: name.clone(),
        source,
    })?;
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let v: Vec<f64> = t
            .split_whitespace()
            .filter_map(|w| w.parse().ok())
            .collect();
        if v.len() != 4 || t.split_whitespace().count() != 4 {
            return Err(BenchError::Parse {
                path: name,
                line: k + 1,
                text: t.to_string(),
            });
        }
        out.push((v[0], v[1], v[2], v[3]));
    }
    Ok(out)
}

/// Largest overlap (fraction of the smaller grain's area) left by the bench preparation.
pub const BENCH_RELAX_TARGET: f64 = 1e-4;
/// Maximum number of preparation steps.
pub const BENCH_RELAX_MAX_STEPS: usize = 20_000;

/// Result of [`run_bench`].
#[derive(Clone, Debug, PartialEq)]
pub struct BenchReport {
    pub grains: usize,
    pub steps: usize,
    /// Wall-clock seconds of the stepping (after load and world construction).
    pub seconds: f64,
    /// grains × steps / seconds.
    pub particle_steps_per_s: f64,
    /// Contacts (grain–grain + grain–wall) after the last step.
    pub contacts: usize,
    /// CPU seconds of the process (all threads) during the stepping, where the OS reports it
    /// (Linux `/proc/self/stat`); on a machine shared with other jobs `particle_steps_per_s`
    /// understates the engine, and grains × steps / cpu_seconds × threads bounds it.
    pub cpu_seconds: Option<f64>,
    /// Untimed preparation steps (see the module docs).
    pub relax_steps: usize,
    /// Wall-clock seconds of the preparation.
    pub relax_seconds: f64,
}

/// The world of the reference workload for a scene as `sides`-gons.
pub fn bench_world(
    scene: &[(f64, f64, f64, f64)],
    sides: u32,
    threads: usize,
) -> Result<World, SimError> {
    let grains: Vec<GrainInit> = scene
        .iter()
        .map(|&(x, y, r, a)| GrainInit {
            sides,
            radius: r,
            x,
            y,
            angle: a,
        })
        .collect();
    let cfg = WorldConfig {
        params: MaterialParams::table_i(0.5),
        dt: 2e-6,
        gravity: 9.81,
        walls: BoxWalls {
            left: -0.20,
            right: 0.20,
            bottom: 0.0,
            top: 1.2,
        },
        threads,
    };
    World::new(cfg, &grains)
}

/// The world of the scene file as `sides`-gons on `threads` threads after the untimed
/// preparation (see the module docs), with the preparation's steps and wall-clock seconds.
fn prepared_world(scene: &Path, sides: u32, threads: usize) -> Result<(World, usize, f64), BenchError> {
    let s = load_scene(scene)?;
    let mut w = bench_world(&s, sides, threads)?;
    let t_relax = Instant::now();
    let relax_steps = w.relax_overlaps(BENCH_RELAX_TARGET, BENCH_RELAX_MAX_STEPS)?;
    Ok((w, relax_steps, t_relax.elapsed().as_secs_f64()))
}

/// Contacts (grain–grain + grain–wall) of `w` now.
fn contact_count(w: &World) -> usize {
    let st = w.contact_stats();
    (st.contacts + st.wall_contacts) as usize
}

/// Run the reference workload: `steps` steps of the scene as `sides`-gons on `threads` threads.
pub fn run_bench(
    scene: &Path,
    sides: u32,
    steps: usize,
    threads: usize,
) -> Result<BenchReport, BenchError> {
    let (mut w, relax_steps, relax_seconds) = prepared_world(scene, sides, threads)?;
    let c0 = process_cpu_seconds();
    let t0 = Instant::now();
    w.run_steps(steps)?;
    let seconds = t0.elapsed().as_secs_f64();
    let cpu_seconds = match (c0, process_cpu_seconds()) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    Ok(BenchReport {
        grains: w.grain_count(),
        steps,
        seconds,
        particle_steps_per_s: (w.grain_count() * steps) as f64 / seconds,
        contacts: contact_count(&w),
        cpu_seconds,
        relax_steps,
        relax_seconds,
    })
}

/// The timed runs of one thread count in [`run_scaling`].
#[derive(Clone, Debug, PartialEq)]
pub struct ThreadRuns {
    pub threads: usize,
    /// Wall-clock seconds of the `steps` steps, one per round.
    pub seconds: Vec<f64>,
    /// Contacts (grain–grain + grain–wall) after the last step (the same for every thread
    /// count: the engine's results do not depend on it).
    pub contacts: usize,
}

impl ThreadRuns {
    /// Median of [`ThreadRuns::seconds`] (the mean of the middle two for an even count).
    pub fn median_seconds(&self) -> f64 {
        let mut v = self.seconds.clone();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        match n {
            0 => f64::NAN,
            _ if n % 2 == 1 => v[n / 2],
            _ => 0.5 * (v[n / 2 - 1] + v[n / 2]),
        }
    }
}

/// Result of [`run_scaling`].
#[derive(Clone, Debug, PartialEq)]
pub struct ScalingReport {
    pub grains: usize,
    pub steps: usize,
    pub rounds: usize,
    /// Untimed preparation steps and their wall-clock seconds (see the module docs).
    pub relax_steps: usize,
    pub relax_seconds: f64,
    /// One entry per thread count, in the order asked for.
    pub runs: Vec<ThreadRuns>,
}

/// Compare thread counts on the reference workload: relax the scene once (untimed), then, in
/// each of `rounds` rounds, time `steps` steps of a fresh world built from the relaxed pile (at
/// rest) with each thread count of `threads`, the order rotated by one from round to round.
///
/// On a shared machine the speed of a core drifts by tens of per cent over seconds to minutes;
/// runs of the thread counts taken in turn see the same drift, so the ratio of their medians
/// is the scaling, where separate runs minutes apart are not comparable (`BENCHMARKS.md`,
/// session 9). Every run starts from the same state, so all runs of all thread counts
/// integrate the same steps to the bit.
pub fn run_scaling(
    scene: &Path,
    sides: u32,
    steps: usize,
    threads: &[usize],
    rounds: usize,
) -> Result<ScalingReport, BenchError> {
    let (w, relax_steps, relax_seconds) = prepared_world(scene, sides, 1)?;
    let g = w.grains();
    let relaxed: Vec<(f64, f64, f64, f64)> =
        (0..g.len()).map(|k| (g.pos[k][0], g.pos[k][1], g.radius[k], g.theta[k])).collect();
    let mut runs: Vec<ThreadRuns> =
        threads.iter().map(|&t| ThreadRuns { threads: t, seconds: Vec::new(), contacts: 0 }).collect();
    for round in 0..rounds {
        for k in 0..runs.len() {
            let run = &mut runs[(k + round) % threads.len()];
            let mut w = bench_world(&relaxed, sides, run.threads)?;
            let t0 = Instant::now();
            w.run_steps(steps)?;
            run.seconds.push(t0.elapsed().as_secs_f64());
            run.contacts = contact_count(&w);
        }
    }
    Ok(ScalingReport { grains: relaxed.len(), steps, rounds, relax_steps, relax_seconds, runs })
}

/// User + system CPU time of this process \[s\] from `/proc/self/stat` (fields 14 and 15, in
/// clock ticks of USER_HZ = 100 on Linux); `None` where unavailable.
pub fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // the command name (field 2) is parenthesised and may contain spaces
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = f.get(11)?.parse().ok()?;
    let stime: f64 = f.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scene_parsing() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.txt");
        std::fs::write(&p, "# header\n0.1 0.2 0.0025 1.0\n\n-0.1 0.05 0.005 -2\n").unwrap();
        let s = load_scene(&p).unwrap();
        assert_eq!(s, vec![(0.1, 0.2, 0.0025, 1.0), (-0.1, 0.05, 0.005, -2.0)]);
        std::fs::write(&p, "0.1 0.2 x 1.0\n").unwrap();
        assert!(matches!(
            load_scene(&p),
            Err(BenchError::Parse { line: 1, .. })
        ));
    }

    #[test]
    fn median_of_odd_and_even_counts() {
        let r = |seconds: Vec<f64>| ThreadRuns { threads: 1, seconds, contacts: 0 };
        assert_eq!(r(vec![3.0, 1.0, 2.0]).median_seconds(), 2.0);
        assert_eq!(r(vec![4.0, 1.0, 3.0, 2.0]).median_seconds(), 2.5);
        assert!(r(vec![]).median_seconds().is_nan());
    }

    #[test]
    fn scaling_runs_every_thread_count_every_round_on_the_same_state() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.txt");
        // a short row of hexagons pressed into the floor, a little apart
        let text: String = (0..12).map(|k| format!("{} 0.0020 0.0025 0.1\n", -0.1 + 0.0052 * k as f64)).collect();
        std::fs::write(&p, text).unwrap();
        let r = run_scaling(&p, 6, 20, &[1, 2], 3).unwrap();
        assert_eq!((r.grains, r.steps, r.rounds), (12, 20, 3));
        assert_eq!(r.runs.iter().map(|t| t.threads).collect::<Vec<_>>(), vec![1, 2]);
        for t in &r.runs {
            assert_eq!(t.seconds.len(), 3);
            assert!(t.seconds.iter().all(|&s| s > 0.0));
        }
        // every grain rests on the floor: one wall contact each, whatever the thread count
        assert_eq!(r.runs[0].contacts, r.runs[1].contacts);
        assert_eq!(r.runs[0].contacts, 12, "{:?}", r.runs);
    }

    #[test]
    fn cpu_time_is_readable_and_grows() {
        if let Some(a) = process_cpu_seconds() {
            let mut x = 0u64;
            let t = Instant::now();
            while t.elapsed().as_secs_f64() < 0.05 {
                x = x.wrapping_add(std::hint::black_box(1));
            }
            let b = process_cpu_seconds().unwrap();
            assert!(b >= a && x > 0);
        }
    }
}
