//! The four frictionless walls: positions, controls (fixed, prescribed velocity, pressure
//! servo), the grain–wall contact law and the wall forces and pressures.
//!
//! A wall is the half-plane beyond its line; its unit normal n points from the grains into the
//! wall and it is always the `j` side of a contact. The grain–wall force is the grain–grain law
//! with |r_B| → ∞ (l = 4|r_A|), m_eff = m_grain, and no friction. The force the grain exerts on
//! the wall is F_N n; the wall pushes the grain with −F_N n and, since walls do not rotate, damps
//! the grain's spin with the rolling dashpot τ_visc = −β_T·γ√(m Y)·(w/l)·|r_A|²·ω (the rotational
//! part of the grain–grain tangential dashpot, r_A from the centre to the force point; see
//! [`crate::contact::params::DEFAULT_TANGENTIAL_DAMPING_RATIO`]). It is a pure torque: the walls
//! stay frictionless (no tangential force, so a grain spun by the area law's non-conservative
//! torque does not push the pile along the wall, and the wall pressures are unchanged); it
//! vanishes at rest and removes the rotational energy that the area law pumps into grains
//! resting on a wall.

use super::config::{BoxWalls, MaterialParams, ServoParams, WallControl};
use crate::contact::{normal_force, wall_characteristic_length};
use crate::geometry::{halfplane_overlap, UnitPolygon};
use quadron::model::Wall;
use std::f64::consts::PI;

/// Walls in storage order (= `Wall::ALL`: bottom, right, top, left).
pub const WALLS: [Wall; 4] = Wall::ALL;

/// Storage index of a wall.
#[inline]
pub fn index(w: Wall) -> usize {
    match w {
        Wall::Bottom => 0,
        Wall::Right => 1,
        Wall::Top => 2,
        Wall::Left => 3,
    }
}

/// Unit normal n (into the wall) and its angle φ_n for wall index k.
#[inline]
pub fn normal(k: usize) -> ([f64; 2], f64) {
    match k {
        0 => ([0.0, -1.0], -0.5 * PI),
        1 => ([1.0, 0.0], 0.0),
        2 => ([0.0, 1.0], 0.5 * PI),
        _ => ([-1.0, 0.0], PI),
    }
}

/// Positions, velocities, controls and last forces of the four walls.
#[derive(Clone, Debug)]
pub struct WallState {
    /// Position \[m\]: y for bottom/top, x for left/right.
    pub pos: [f64; 4],
    /// Velocity [m/s] along the same axis.
    pub vel: [f64; 4],
    pub control: [WallControl; 4],
    /// Total normal force of the grains on each wall in the last step \[N\].
    pub force: [f64; 4],
    /// Total grain–wall contact stiffness Σ Y·w/l in the last step [N/m].
    pub stiffness: [f64; 4],
    /// Number of grain–wall contacts in the last step.
    pub contacts: [u32; 4],
}

impl WallState {
    pub fn new(b: &BoxWalls) -> WallState {
        WallState {
            pos: [b.bottom, b.right, b.top, b.left],
            vel: [0.0; 4],
            control: [WallControl::Fixed; 4],
            force: [0.0; 4],
            stiffness: [0.0; 4],
            contacts: [0; 4],
        }
    }

    /// s_w of wall k: the wall is {x : x·n ≥ s_w}.
    #[inline]
    pub fn offset(&self, k: usize) -> f64 {
        match k {
            0 => -self.pos[0],
            1 => self.pos[1],
            2 => self.pos[2],
            _ => -self.pos[3],
        }
    }

    /// Current length of wall k \[m\]: box width for bottom/top, height for left/right.
    #[inline]
    pub fn length(&self, k: usize) -> f64 {
        match k {
            0 | 2 => self.pos[1] - self.pos[3],
            _ => self.pos[2] - self.pos[0],
        }
    }

    /// Pressure on wall k = force / length [N/m].
    #[inline]
    pub fn pressure(&self, k: usize) -> f64 {
        let l = self.length(k);
        if l > 0.0 {
            self.force[k] / l
        } else {
            0.0
        }
    }

    /// Set the velocities from the controls (the servo uses the last step's force and
    /// stiffness, see [`ServoParams`]) and advance the positions by Δt.
    pub fn advance(&mut self, dt: f64, servo: &ServoParams) {
        for k in 1..4 {
            let v = match self.control[k] {
                WallControl::Fixed => 0.0,
                WallControl::Velocity(v) => v,
                WallControl::Servo { pressure } => {
                    let err = self.pressure(k) - pressure;
                    let vmax = servo.max_velocity;
                    let v_out = if self.stiffness[k] > 0.0 {
                        (servo.relaxation * err * self.length(k) / (self.stiffness[k] * dt))
                            .clamp(-vmax, vmax)
                    } else if err < 0.0 {
                        -vmax
                    } else {
                        0.0
                    };
                    // outward is +x for the right wall, +y for the top, −x for the left
                    if k == 3 {
                        -v_out
                    } else {
                        v_out
                    }
                }
            };
            self.vel[k] = v;
            self.pos[k] += v * dt;
        }
        self.vel[0] = 0.0;
    }
}

/// One grain's contact with one wall in the last step (area 0: none).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WallSlot {
    /// Previous area (history for Ȧ; < 0 = unknown, use Ȧ = 0).
    pub a_prev: f64,
    pub area: f64,
    pub p: [f64; 2],
    pub fnorm: f64,
    /// Contact stiffness Y·w/l [N/m].
    pub stiffness: f64,
}

/// Force \[N\] and torque [N m] on a grain (frame `pos`, half-step velocity `vel` = (v_x, v_y, ω))
/// from wall k, updating its slot.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn wall_contact(
    slot: &mut WallSlot,
    k: usize,
    s_w: f64,
    unit: &UnitPolygon,
    pos: [f64; 4],
    vel: [f64; 3],
    theta: f64,
    r: f64,
    mass: f64,
    params: &MaterialParams,
    dt: f64,
) -> ([f64; 2], f64) {
    let (n, phi) = normal(k);
    let c = [pos[0], pos[1]];
    let Some(o) = halfplane_overlap(unit, c, r, theta, [pos[2], pos[3]], n, phi, s_w) else {
        if slot.area != 0.0 || slot.a_prev != 0.0 {
            *slot = WallSlot::default();
        }
        return ([0.0; 2], 0.0);
    };
    let ra = [o.centroid[0] - c[0], o.centroid[1] - c[1]];
    let l = wall_characteristic_length((ra[0] * ra[0] + ra[1] * ra[1]).sqrt());
    let rate = if slot.a_prev < 0.0 {
        0.0
    } else {
        (o.area - slot.a_prev) / dt
    };
    let fn_ = normal_force(params.youngs_modulus, params.damping, mass, o.area, rate, l).total;
    // rolling dashpot: τ_visc = −β_T·γ√(m Y)·(w/l)·|r_A|²·ω (no force, module docs)
    let la2 = ra[0] * ra[0] + ra[1] * ra[1];
    let tau_visc = if l > 0.0 {
        -super::pairs::TANGENTIAL_DAMPING_RATIO
            * params.damping
            * (mass * params.youngs_modulus).sqrt()
            * o.width
            / l
            * la2
            * vel[2]
    } else {
        0.0
    };
    let f = [-fn_ * n[0], -fn_ * n[1]];
    *slot = WallSlot {
        a_prev: o.area,
        area: o.area,
        p: o.centroid,
        fnorm: fn_,
        stiffness: if l > 0.0 {
            params.youngs_modulus * o.width / l
        } else {
            0.0
        },
    };
    (f, ra[0] * f[1] - ra[1] * f[0] + tau_visc)
}

/// Grains per block of the wall-force sums (fixed: it fixes the reduction order, see
/// [`wall_sums`]).
pub const GRAIN_BLOCK: usize = 256;

/// Total normal force Σ F_n \[N\], stiffness Σ Y·w/l [N/m] and contact count on each wall, from
/// the wall slots after the force loop, over the grains in contact with a wall (`touching`,
/// ascending: the force loop lists them). The sums run over blocks of [`GRAIN_BLOCK`] grains,
/// each summed in grain order from 0 and added in block order: a fixed order, whatever the
/// threads of the loop, and the order in which the gather loop summed them per block until
/// session 8, so the bits
/// did not change (a block without a contact would add +0 to a sum of non-negative terms, which
/// leaves it as it is). Reading only the listed grains keeps the serial part of the step short:
/// scanning every grain's `wall_held` byte instead took ~2 % of the step on two threads (perf),
/// most of it fetching the bytes the other core had written.
pub fn wall_sums<'a>(
    slots: &[[WallSlot; 4]],
    touching: impl IntoIterator<Item = &'a u32>,
) -> ([f64; 4], [f64; 4], [u32; 4]) {
    let (mut force, mut stiff, mut count) = ([0.0; 4], [0.0; 4], [0u32; 4]);
    let (mut bf, mut bk) = ([0.0; 4], [0.0; 4]);
    let mut block = usize::MAX;
    for &k in touching {
        let k = k as usize;
        if k / GRAIN_BLOCK != block {
            for w in 0..4 {
                force[w] += bf[w];
                stiff[w] += bk[w];
            }
            (bf, bk) = ([0.0; 4], [0.0; 4]);
            block = k / GRAIN_BLOCK;
        }
        let s = &slots[k];
        for w in 0..4 {
            if s[w].area > 0.0 {
                bf[w] += s[w].fnorm;
                bk[w] += s[w].stiffness;
                count[w] += 1;
            }
        }
    }
    for w in 0..4 {
        force[w] += bf[w];
        stiff[w] += bk[w];
    }
    (force, stiff, count)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometry_of_the_box() {
        let w = WallState::new(&BoxWalls {
            left: -0.2,
            right: 0.2,
            bottom: 0.0,
            top: 1.0,
        });
        assert!((w.length(0) - 0.4).abs() < 1e-15);
        assert!((w.length(1) - 1.0).abs() < 1e-15);
        // a point inside the box is outside every wall half-plane
        for k in 0..4 {
            let (n, _) = normal(k);
            assert!(0.0 * n[0] + 0.5 * n[1] < w.offset(k), "wall {k}");
        }
        for wall in WALLS {
            assert_eq!(normal(index(wall)).0, wall.normal());
        }
    }

    #[test]
    fn servo_moves_towards_target() {
        let mut w = WallState::new(&BoxWalls {
            left: -0.2,
            right: 0.2,
            bottom: 0.0,
            top: 1.0,
        });
        w.control[2] = WallControl::Servo { pressure: 100.0 };
        w.control[3] = WallControl::Servo { pressure: 100.0 };
        let sp = ServoParams::default();
        w.advance(1e-6, &sp); // no contacts: move in at v_max
        assert_eq!(w.vel[2], -sp.max_velocity);
        assert_eq!(w.vel[3], sp.max_velocity);
        w.force[2] = 2.0 * 100.0 * w.length(2);
        w.stiffness[2] = 1e9;
        w.advance(1e-6, &sp); // over-pressure: move out
        assert!(w.vel[2] > 0.0);
    }
}
