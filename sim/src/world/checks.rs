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
        let mut overlap: f64 = 0.0;
        let mut step_frac: f64 = 0.0;
        for p in &self.grain_partials {
            bad |= p.bad;
            overlap = overlap.max(p.max_overlap);
            step_frac = step_frac.max(p.max_step_frac);
        }
        for p in &self.pair_partials {
            overlap = overlap.max(p.max_overlap);
        }
        if bad || !overlap.is_finite() || !step_frac.is_finite() {
            return Err(self.unstable(Instability::NonFinite));
        }
        let lim = self.limits;
        if overlap > lim.max_overlap_fraction {
            return Err(self.unstable(Instability::Overlap {
                fraction: overlap,
                limit: lim.max_overlap_fraction,
            }));
        }
        if step_frac > lim.max_step_fraction {
            return Err(self.unstable(Instability::Runaway {
                fraction: step_frac,
                limit: lim.max_step_fraction,
            }));
        }
        Ok(())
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
                    let v = g.vel[k];
                    if beyond(
                        (v[0] * v[0] + v[1] * v[1]).sqrt() * self.dt / g.radius[k],
                        *limit,
                    ) {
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
