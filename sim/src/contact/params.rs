//! Material parameters of the contact law, with Table I of the paper as the default.
//!
//! Units are those of a 2D DEM: a "Young's modulus" Y in N/m (force per unit length: the
//! elastic force is Y·A/l with the overlap *area* A [m²] and a length l [m]), a 2D density
//! ρ in kg/m² (mass per unit area), stiffnesses in N/m.

/// Default damping constant γ [-] of F_diss = γ√(m Y)·Ȧ/l.
///
/// For a contact of width w whose area grows as A ≈ w·δ, the law is a spring k = Y·w/l with a
/// dashpot c = γ√(mY)·w/l, i.e. a damping ratio ζ = c/(2√(k m)) = (γ/2)·√(w/l). Typical polygon
/// contacts have w/l ≈ 0.1–0.6, so γ = 0.3 gives ζ ≈ 0.05–0.12 (normal restitution ≈ 0.7–0.85),
/// in the range Matuttis & Chen (2014, ch. 7) use for quasi-static packings; the value is not
/// given in the paper and is a configurable choice.
pub const DEFAULT_DAMPING: f64 = 0.3;

/// Default ratio k_T / Y of the Cundall–Strack tangential stiffness to Y.
///
/// The tangential spring acts on both translation and rotation; for two equal grains of mass m
/// with disc-like inertia its frequency is ω_T² ≈ 6 k_T/m, while the book's time-step bound
/// Δt ≤ 0.1π√(m_min/Y) resolves a spring of stiffness Y on a mass m_min with 20 steps per period.
/// k_T = Y/6 resolves the tangential mode equally well, and is of the order of the normal contact
/// stiffness k_N = Y·w/l ≈ (0.1–0.6)·Y, i.e. k_T/k_N ≈ 0.3–1.5, the usual Cundall–Strack range
/// (Cundall & Strack 1979 use k_T ≈ k_N). Not given in the paper; configurable.
pub const DEFAULT_TANGENTIAL_STIFFNESS_RATIO: f64 = 1.0 / 6.0;

/// Material parameters of the grains and of the contact law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaterialParams {
    /// 2D Young's modulus Y [N/m] (Table I: 1e9).
    pub youngs_modulus: f64,
    /// 2D density ρ [kg/m²] (Table I: 2830).
    pub density: f64,
    /// Damping constant γ [-] (default [`DEFAULT_DAMPING`]).
    pub damping: f64,
    /// Tangential stiffness k_T [N/m] (default Y·[`DEFAULT_TANGENTIAL_STIFFNESS_RATIO`]).
    pub tangential_stiffness: f64,
    /// Inter-particle friction coefficient μ [-] (Table I: 0.01–10; 0 during deposition).
    pub friction: f64,
}

impl MaterialParams {
    /// Table I values (Y = 1e9 N/m, ρ = 2830 kg/m²) with the default γ and k_T and friction μ.
    pub fn table_i(friction: f64) -> MaterialParams {
        let y = 1e9;
        MaterialParams {
            youngs_modulus: y,
            density: 2830.0,
            damping: DEFAULT_DAMPING,
            tangential_stiffness: y * DEFAULT_TANGENTIAL_STIFFNESS_RATIO,
            friction,
        }
    }
}

impl Default for MaterialParams {
    /// [`MaterialParams::table_i`] with μ = 0.5.
    fn default() -> Self {
        MaterialParams::table_i(0.5)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_i_defaults() {
        let p = MaterialParams::table_i(0.1);
        assert_eq!(p.youngs_modulus, 1e9);
        assert_eq!(p.density, 2830.0);
        assert_eq!(p.friction, 0.1);
        assert!((p.tangential_stiffness - 1e9 / 6.0).abs() < 1e-3);
        assert_eq!(MaterialParams::default().friction, 0.5);
    }
}
