//! The contact law of the paper's appendix (after Matuttis & Chen 2014): area-based elastic
//! normal force, rate-of-area damping, Cundall–Strack friction.
//!
//! * [`params`]: the material parameters (Y, ρ, γ, k_T, μ) with their defaults and references.
//! * [`law`]: the normal force F_N = max(0, Y·A/l + γ√(m Y)·Ȧ/l).
//! * [`friction`]: the tangential spring F_T(t) = F_T(t−Δt) − k_T·Δt·v_T, capped at μF_N.

pub mod friction;
pub mod law;
pub mod params;

pub use friction::{cundall_strack, Tangential};
pub use law::{characteristic_length, normal_force, wall_characteristic_length, NormalForce};
pub use params::MaterialParams;
