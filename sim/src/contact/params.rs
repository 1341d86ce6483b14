//! Material parameters of the contact law, with Table I of the paper as the default.
//!
//! Units are those of a 2D DEM: a "Young's modulus" Y in N/m (force per unit length: the
//! elastic force is Y·A/l with the overlap *area* A \[m²\] and a length l \[m\]), a 2D density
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

/// Ratio β_T = c_T/c_N of the tangential contact dashpot to the normal one [-].
///
/// The tangential dashpot is F_T,visc = −β_T·γ·√(m Y)·(w/l)·v_T, with the contact width w, the
/// characteristic length l, the reduced mass m and the relative tangential velocity v_T of the
/// force point; for A ≈ w·δ the normal damping γ√(mY)·Ȧ/l is the dashpot c_N = γ√(mY)·w/l on
/// the normal velocity, so β_T = 1 makes the contact dashpot isotropic (the same damping ratio
/// for normal and tangential relative motion, as in the dashpot pair of Cundall & Strack 1979).
/// It acts *outside* the Coulomb cap (it is viscous, not frictional) and therefore also at
/// μ = 0; it vanishes at rest, so static forces and packings are unchanged, and it scales with
/// γ, so the protocol's `deposit.damping` strengthens it during deposition.
///
/// Why it is needed: the torque of the area law (F_N = Y·A/l along the chord normal n, applied at
/// the overlap centroid) is not −∂U/∂θ of any potential. With both centres and one grain fixed,
/// turning the other grain through one pitch 2π/N does net work ≈ 1e-3·F_N·r·(2π/N) for
/// 64-gons (≈ 3e-2 for hexagons), of a sign set by the grains' relative orientation (test
/// `area_law_torque_is_not_conservative` in `sim/tests/regression_n64_rotation.rs`): the contact
/// is a weak motor. Near-circular grains (N = 64) have almost no rotational barrier and, at
/// μ = 0 (deposition, isotropic compression), nothing else opposes spin, so the pile's
/// rotational energy grew without bound (≈ 1e-5 → 5e-5 J per grain from 0.6 s to 1.8 s in the
/// `tiny` deposition, the same for Δt/2 and for γ = 0.3, 1, 2). Damping the relative tangential
/// motion of the contact point removes that energy as fast as the motor supplies it. Walls get
/// only the rotational part (a rolling torque, see `crate::world::walls`), so they stay
/// frictionless. Not in the paper; grains rolling on each other without slip (v_T = 0) are not
/// damped.
pub const DEFAULT_TANGENTIAL_DAMPING_RATIO: f64 = 1.0;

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
