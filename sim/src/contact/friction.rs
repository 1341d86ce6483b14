//! Cundall–Strack tangential force (Cundall & Strack 1979; paper, Appendix).
//!
//! F_T(t) = F_T(t−Δt) − k_T·Δt·v_T while |F_T(t)| ≤ μF_N, else F_T(t) = sgn·μF_N ("sliding"),
//! with v_T = (v_j − v_i)·t the relative tangential velocity of grain j with respect to grain i
//! at the force point, so F_T is the tangential force exerted by i on j along t. The paper writes
//! the sign of the capped value as sgn(F_T(t−Δt)); we use the sign of the trial value, which is
//! the same whenever the increment does not reverse the spring past the cap in one step, and the
//! physically right one (slip opposing the current motion) when it does.
//!
//! The history value F_T(t−Δt) is stored per contact as a scalar along t: when the contact line
//! turns, the spring turns with it (its magnitude is kept and it is carried onto the new t).

/// Result of one Cundall–Strack update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tangential {
    /// F_T(t) \[N\] along t (force by i on j).
    pub force: f64,
    /// True if the Coulomb cap |F_T| = μF_N was reached this step.
    pub sliding: bool,
}

/// One update: previous value `ft_prev` \[N\], stiffness `kt` [N/m], step `dt` \[s\], relative
/// tangential velocity `vt` [m/s], friction μ, normal force `fn_` \[N\].
#[inline]
pub fn cundall_strack(ft_prev: f64, kt: f64, dt: f64, vt: f64, mu: f64, fn_: f64) -> Tangential {
    let trial = ft_prev - kt * dt * vt;
    let cap = mu * fn_;
    let sliding = trial.abs() > cap;
    // min(|trial|, cap) with the sign of the trial value: cap·sgn when sliding, the trial value
    // itself otherwise (to the bit, ±0 included), computed without a branch: whether a contact
    // slides this step is data, and the branch on it was mispredicted often enough to show
    let force = trial.abs().min(cap).copysign(trial);
    Tangential { force, sliding }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spring_then_cap() {
        let t = cundall_strack(0.0, 1e8, 1e-6, 1e-3, 0.5, 10.0);
        assert!((t.force + 0.1).abs() < 1e-12 && !t.sliding);
        let s = cundall_strack(-4.9, 1e8, 1e-6, 1.0, 0.5, 10.0);
        assert_eq!(s.force, -5.0);
        assert!(s.sliding);
        let z = cundall_strack(0.3, 1e8, 1e-6, 0.0, 0.0, 10.0);
        assert_eq!(z.force, 0.0);
        assert!(z.sliding);
    }
}
