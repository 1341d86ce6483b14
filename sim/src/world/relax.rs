//! Removal of initial overlaps by capped steepest descent (an untimed preparation step).
//!
//! Scenes produced by other codes can contain overlaps far beyond what the contact law holds at
//! the configured Y (e.g. the shared benchmark piles, whose overlaps reach 96 % of a small
//! grain's area: with Y = 1e9 N/m that is ~1e7 times the grain's weight). Integrating such a
//! state as it is blows it apart. [`World::relax_overlaps`] instead minimises the overlaps with
//! FIRE (Bitzek et al., PRL 97, 170201, 2006) on top of the normal step: after each step the
//! velocities are mixed towards the force direction, v ← (1 − α)v + α|v|·â, and zeroed whenever
//! the power P = Σ m a·v turns negative; the step grows by 1.1 after 5 downhill steps (up to
//! [`RELAX_MAX_DT_FACTOR`]·Δt) and halves on every uphill one; every grain's speed is capped so that it moves at most
//! [`RELAX_STEP_FRACTION`] of the smallest radius per step. Gravity, damping and friction act
//! as configured, so the result is a pile at rest under its own weight.

use super::{SimError, StabilityLimits, World};

/// Largest displacement per relaxation step, as a fraction of the smallest circum-radius.
pub const RELAX_STEP_FRACTION: f64 = 0.002;
/// FIRE grows the step up to this multiple of the configured Δt (its stability is kept by the
/// displacement cap; the usual FIRE choice is 10).
pub const RELAX_MAX_DT_FACTOR: f64 = 2.0;
/// Largest rotation per relaxation step \[rad\].
pub const RELAX_MAX_ROTATION: f64 = 0.002;

impl World {
    /// Relax until the largest overlap (A / area of the smaller grain) is below
    /// `target_fraction`, for at most `max_steps` steps; returns the steps taken. Velocities and
    /// contact histories are zero afterwards; the clock is reset to t = 0, step 0.
    pub fn relax_overlaps(
        &mut self,
        target_fraction: f64,
        max_steps: usize,
    ) -> Result<usize, SimError> {
        let limits = self.limits;
        self.limits = StabilityLimits {
            max_overlap_fraction: f64::INFINITY,
            max_step_fraction: f64::INFINITY,
        };
        let dt0 = self.dt;
        let step_cap = RELAX_STEP_FRACTION * self.grains.min_radius();
        let (alpha0, f_alpha, n_min, f_inc, f_dec) = (0.1, 0.99, 5, 1.1, 0.5);
        let mut alpha = alpha0;
        let mut positive = 0;
        let mut taken = 0;
        for v in &mut self.grains.vel {
            *v = [0.0; 3];
        }
        let result = loop {
            if self.contact_stats().max_overlap <= target_fraction || taken >= max_steps {
                break Ok(taken);
            }
            let g = &mut self.grains;
            let (mut p, mut vn, mut an) = (0.0, 0.0, 0.0);
            for k in 0..g.len() {
                let (v, a) = (g.vel[k], g.acc[k]);
                p += g.mass[k] * (a[0] * v[0] + a[1] * v[1]) + g.inertia[k] * a[2] * v[2];
                vn += v[0] * v[0] + v[1] * v[1];
                an += a[0] * a[0] + a[1] * a[1];
            }
            if p > 0.0 {
                positive += 1;
                if positive > n_min {
                    alpha *= f_alpha;
                    self.dt = (self.dt * f_inc).min(RELAX_MAX_DT_FACTOR * dt0);
                }
                let mix = if an > 0.0 {
                    alpha * (vn / an).sqrt()
                } else {
                    0.0
                };
                for k in 0..g.len() {
                    let a = g.acc[k];
                    let v = &mut g.vel[k];
                    v[0] = (1.0 - alpha) * v[0] + mix * a[0];
                    v[1] = (1.0 - alpha) * v[1] + mix * a[1];
                }
            } else {
                positive = 0;
                alpha = alpha0;
                self.dt = (self.dt * f_dec).max(0.1 * dt0);
                for v in &mut g.vel {
                    *v = [0.0; 3];
                }
            }
            let vcap = step_cap / self.dt;
            let wcap = RELAX_MAX_ROTATION / self.dt;
            for v in &mut g.vel {
                let s = (v[0] * v[0] + v[1] * v[1]).sqrt();
                if s > vcap {
                    v[0] *= vcap / s;
                    v[1] *= vcap / s;
                }
                v[2] = v[2].clamp(-wcap, wcap);
            }
            if let Err(e) = self.step() {
                break Err(e);
            }
            taken += 1;
        };
        self.dt = dt0;
        self.limits = limits;
        for v in &mut self.grains.vel {
            *v = [0.0; 3];
        }
        for p in &mut self.nl.pairs {
            p.ft = 0.0;
            p.a_prev = -1.0;
        }
        for ws in &mut self.wall_slots {
            for s in ws.iter_mut() {
                s.a_prev = -1.0;
            }
        }
        self.wall_held.fill(super::ALL_WALLS_HELD);
        self.time = 0.0;
        self.steps = 0;
        self.compute_forces(0.0);
        result
    }
}
