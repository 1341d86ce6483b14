//! Normal contact force (paper, Appendix; Matuttis & Chen 2014, ch. 7).
//!
//! * Elastic: F_el = Y·A/l, with the overlap area A \[m²\] and the characteristic length
//!   l = 4|r_A||r_B|/(|r_A| + |r_B|), r_A, r_B the vectors from the centres of mass to the force
//!   point P (the centroid of the overlap).
//! * Dissipative: F_diss = γ·√(m Y)·Ȧ/l with the reduced mass 1/m = 1/m_A + 1/m_B and the rate
//!   of change of the overlap area Ȧ [m²/s].
//! * Total: F_N = max(0, F_el + F_diss): on separation (Ȧ < 0) the damping may cancel the elastic
//!   force but never produces a net attraction.
//!
//! Walls: a wall is a body of infinite extent and mass, so |r_B| → ∞ gives l = 4|r_A|
//! ([`wall_characteristic_length`]) and m = m_grain.

/// l = 4|r_A||r_B|/(|r_A| + |r_B|) \[m\]; the harmonic-mean-like length of the contact.
#[inline]
pub fn characteristic_length(ra: f64, rb: f64) -> f64 {
    let s = ra + rb;
    if s > 0.0 {
        4.0 * ra * rb / s
    } else {
        0.0
    }
}

/// The limit |r_B| → ∞ of [`characteristic_length`]: l = 4|r_A| \[m\] for a grain on a wall.
#[inline]
pub fn wall_characteristic_length(ra: f64) -> f64 {
    4.0 * ra
}

/// The parts of the normal force \[N\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalForce {
    /// F_el = Y·A/l.
    pub elastic: f64,
    /// F_diss = γ√(m Y)·Ȧ/l.
    pub dissipative: f64,
    /// F_N = max(0, F_el + F_diss).
    pub total: f64,
}

/// Normal force for Young's modulus `y` [N/m], damping γ, reduced mass `m_eff` \[kg\], overlap
/// `area` A \[m²\], its rate `area_rate` Ȧ [m²/s] and characteristic length `l` \[m\].
#[inline]
pub fn normal_force(
    y: f64,
    gamma: f64,
    m_eff: f64,
    area: f64,
    area_rate: f64,
    l: f64,
) -> NormalForce {
    if l <= 0.0 {
        return NormalForce {
            elastic: 0.0,
            dissipative: 0.0,
            total: 0.0,
        };
    }
    let inv_l = 1.0 / l;
    let elastic = y * area * inv_l;
    let dissipative = gamma * (m_eff * y).sqrt() * area_rate * inv_l;
    NormalForce {
        elastic,
        dissipative,
        total: (elastic + dissipative).max(0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn length_limits() {
        assert_eq!(characteristic_length(1.0, 1.0), 2.0);
        let big = characteristic_length(0.5, 1e12);
        assert!((big - wall_characteristic_length(0.5)).abs() < 1e-9);
        assert_eq!(characteristic_length(0.0, 0.0), 0.0);
    }

    #[test]
    fn no_attraction_and_linear_in_area() {
        let f = normal_force(1e9, 0.3, 0.02, 1e-9, 0.0, 0.005);
        assert!((f.elastic - 200.0).abs() < 1e-9);
        assert_eq!(f.total, f.elastic);
        let g = normal_force(1e9, 0.3, 0.02, 1e-9, -1.0, 0.005);
        assert!(g.dissipative < -g.elastic);
        assert_eq!(g.total, 0.0);
        let h = normal_force(1e9, 0.3, 0.02, 1e-9, 1e-6, 0.005);
        assert!((h.dissipative - 0.3 * (0.02f64 * 1e9).sqrt() * 1e-6 / 0.005).abs() < 1e-12);
    }
}
