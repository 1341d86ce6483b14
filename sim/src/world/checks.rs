//! Instability checks after each step, and the diagnosis naming the grains.
//!
//! * non-finite position, velocity or acceleration → [`Instability::NonFinite`];
//! * an overlap area above `max_overlap_fraction` × the area of the smaller grain (grain–grain)
//!   or of the grain (grain–wall) → [`Instability::Overlap`];
//! * a grain moving more than `max_step_fraction` × its circum-radius in one step, i.e. a kinetic
//!   energy far beyond anything the contact law can resolve at this Δt (energy blow-up) →
//!   [`Instability::Runaway`].
//!
//! The cheap per-block maxima of the force loop detect the problem; only then the grains are
//! collected by a serial scan (sorted ids).

use super::{Instability, SimError, World};

/// `x` is above `limit` or NaN.
fn beyond(x: f64, limit: f64) -> bool {
    x.is_nan() || x > limit
}

impl World {
    /// Check the block maxima of the last force evaluation.
    pub(super) fn check(&self) -> Result<(), SimError> {
        let mut bad = false;
        let mut runaway = false;
        let mut overlap: f64 = 0.0;
        for p in &self.grain_partials {
            bad |= p.bad;
            runaway |= p.runaway;
            overlap = overlap.max(p.max_overlap);
        }
        if bad || !overlap.is_finite() {
            return Err(self.unstable(Instability::NonFinite));
        }
        let lim = self.limits;
        if overlap > lim.max_overlap_fraction {
            return Err(self.unstable(Instability::Overlap {
                fraction: overlap,
                limit: lim.max_overlap_fraction,
            }));
        }
        if runaway {
            // confirmed with |v|·Δt/r itself, the quantity the diagnosis names grains by
            let fraction = self.max_step_fraction();
            if fraction > lim.max_step_fraction {
                return Err(self.unstable(Instability::Runaway { fraction, limit: lim.max_step_fraction }));
            }
        }
        Ok(())
    }

    /// |v|·Δt/r of grain `k`: how far it moves in a step, in its radii.
    fn step_fraction(&self, k: usize) -> f64 {
        let v = self.grains.vel[k];
        (v[0] * v[0] + v[1] * v[1]).sqrt() * self.dt / self.grains.radius[k]
    }

    /// The largest [`Self::step_fraction`] over the grains (the force loop only flags a block
    /// where it exceeds the limit).
    fn max_step_fraction(&self) -> f64 {
        (0..self.grains.len()).map(|k| self.step_fraction(k)).fold(0.0, f64::max)
    }

    /// Build the error for `reason`, naming the offending grains.
    pub(super) fn unstable(&self, reason: Instability) -> SimError {
        let g = &self.grains;
        let mut ids: Vec<u32> = Vec::new();
        match &reason {
            Instability::NonFinite => {
                for k in 0..g.len() {
                    let finite = g.pos[k]
                        .iter()
                        .chain(&g.vel[k])
                        .chain(&g.acc[k])
                        .all(|v| v.is_finite())
                        && g.theta[k].is_finite();
                    if !finite {
                        ids.push(k as u32);
                    }
                }
            }
            Instability::Overlap { limit, .. } => {
                for p in &self.nl.pairs {
                    let (i, j) = (p.i as usize, p.j as usize);
                    if p.active && beyond(p.area / g.area[i].min(g.area[j]), *limit) {
                        ids.push(p.i);
                        ids.push(p.j);
                    }
                }
                for (k, ws) in self.wall_slots.iter().enumerate() {
                    if ws.iter().any(|s| beyond(s.area / g.area[k], *limit)) {
                        ids.push(k as u32);
                    }
                }
            }
            Instability::Runaway { limit, .. } => {
                for k in 0..g.len() {
                    if beyond(self.step_fraction(k), *limit) {
                        ids.push(k as u32);
                    }
                }
            }
        }
        ids.sort_unstable();
        ids.dedup();
        SimError::Unstable {
            time: self.time,
            step: self.steps,
            grains: ids,
            reason,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{BoxWalls, GrainInit, MaterialParams, WorldConfig};
    use super::*;

    fn world() -> World {
        let grain = |x: f64| GrainInit { sides: 6, radius: 2.5e-3, x, y: 0.05, angle: 0.0 };
        let cfg = WorldConfig {
            params: MaterialParams::table_i(0.5),
            dt: 2e-6,
            gravity: 0.0,
            walls: BoxWalls { left: -0.05, right: 0.05, bottom: 0.0, top: 0.1 },
            threads: 1,
        };
        World::new(cfg, &[grain(-0.02), grain(0.0), grain(0.02)]).unwrap()
    }

    /// A grain moving 6 % of its radius per step (limit 5 %) stops the run, named, with the
    /// fraction |v|·Δt/r; one at 4 % does not.
    #[test]
    fn runaway_grain_is_named_with_its_step_fraction() {
        let r = 2.5e-3;
        let dt = 2e-6;
        let mut w = world();
        w.set_velocity(1, [0.04 * r / dt, 0.0, 0.0]);
        w.step().unwrap();
        let mut w = world();
        w.set_velocity(1, [0.0, -0.06 * r / dt, 0.0]);
        match w.step() {
            Err(SimError::Unstable { grains, reason: Instability::Runaway { fraction, limit }, .. }) => {
                assert_eq!(grains, vec![1]);
                assert!((fraction - 0.06).abs() < 1e-9, "{fraction}");
                assert_eq!(limit, 0.05);
            }
            other => panic!("expected a runaway, got {other:?}"),
        }
    }
}
