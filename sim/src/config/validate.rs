//! Validation of a [`SimConfig`] before anything runs: every field is checked against its
//! allowed range and every violation is reported with the field's TOML path and the range.

use std::fmt;

use super::SimConfig;
use crate::protocol::generate::Lattice;

/// Largest supported number of polygon sides (a sanity cap of the config, not of the engine).
pub const MAX_SIDES: u32 = 4096;

/// One field out of its allowed range.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldError {
    /// TOML path of the field, e.g. `time.dt`.
    pub field: &'static str,
    /// The offending value as written.
    pub value: String,
    /// The allowed range, with units, and why where it is derived.
    pub allowed: String,
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}` = {}: allowed {}", self.field, self.value, self.allowed)
    }
}

/// A config with one or more fields out of range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub struct InvalidConfig(pub Vec<FieldError>);

impl fmt::Display for InvalidConfig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "invalid config ({} field(s) out of range):", self.0.len())?;
        for e in &self.0 {
            write!(f, "\n  - {e}")?;
        }
        Ok(())
    }
}

impl InvalidConfig {
    /// True if `field` is among the rejected fields.
    pub fn names(&self, field: &str) -> bool {
        self.0.iter().any(|e| e.field == field)
    }
}

/// Area of a regular N-gon of circum-radius r: A = (N/2)·r²·sin(2π/N) \[m²\].
pub fn polygon_area(sides: u32, radius: f64) -> f64 {
    let n = sides as f64;
    0.5 * n * radius * radius * (2.0 * std::f64::consts::PI / n).sin()
}

/// A number for a message: plain in [1e-3, 1e4), scientific otherwise (2e-6, 1e15).
fn num(x: f64) -> String {
    if x == 0.0 || (x.abs() >= 1e-3 && x.abs() < 1e4) || !x.is_finite() {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

struct Checker {
    errors: Vec<FieldError>,
}

impl Checker {
    fn fail(&mut self, field: &'static str, value: impl fmt::Display, allowed: impl Into<String>) {
        self.errors.push(FieldError { field, value: value.to_string(), allowed: allowed.into() });
    }

    /// lo < x ≤ hi (and finite).
    fn open_closed(&mut self, field: &'static str, x: f64, lo: f64, hi: f64, unit: &str) {
        if !(x > lo && x <= hi) {
            self.fail(field, num(x), format!("({}, {}] {unit}", num(lo), num(hi)));
        }
    }

    /// lo ≤ x ≤ hi (and finite).
    fn closed(&mut self, field: &'static str, x: f64, lo: f64, hi: f64, unit: &str) {
        if !(x >= lo && x <= hi) {
            self.fail(field, num(x), format!("[{}, {}] {unit}", num(lo), num(hi)));
        }
    }

    fn at_least(&mut self, field: &'static str, x: u64, lo: u64, unit: &str) {
        if x < lo {
            self.fail(field, x, format!("≥ {lo} {unit}"));
        }
    }
}

/// Check every field of `cfg`; `Err` lists all fields out of range.
pub fn validate(cfg: &SimConfig) -> Result<(), InvalidConfig> {
    let mut c = Checker { errors: Vec::new() };
    if cfg.seed > i64::MAX as u64 {
        c.fail("seed", cfg.seed, format!("0 ..= {} (TOML integers are 64-bit signed)", i64::MAX));
    }
    let g = &cfg.grains;
    if !(3..=MAX_SIDES).contains(&g.sides) {
        c.fail("grains.sides", g.sides, format!("3 ..= {MAX_SIDES} (regular N-gons)"));
    }
    c.open_closed("grains.radius_small", g.radius_small, 0.0, 0.1, "m");
    let large_ok = g.radius_large >= g.radius_small && g.radius_large <= 0.1;
    if !large_ok {
        c.fail("grains.radius_large", g.radius_large, format!("[radius_small = {}, 0.1] m", num(g.radius_small)));
    }
    c.closed("grains.fraction_small", g.fraction_small, 0.0, 1.0, "(number fraction)");

    let m = &cfg.material;
    c.open_closed("material.youngs_modulus", m.youngs_modulus, 0.0, 1e15, "N/m");
    c.open_closed("material.density", m.density, 0.0, 1e7, "kg/m²");
    c.closed("material.damping", m.damping, 0.0, 100.0, "(γ, dimensionless)");
    c.closed("material.tangential_stiffness", m.tangential_stiffness, 0.0, 1e15, "N/m");
    c.closed("material.friction", m.friction, 0.0, 100.0, "(μ)");

    let d = &cfg.domain;
    let geometry_ok = g.radius_small > 0.0 && large_ok && g.radius_large.is_finite();
    if geometry_ok {
        let cell = Lattice::spacing_for(g.radius_large);
        c.open_closed("domain.half_width", d.half_width, cell / 2.0 - 1e-15, 100.0, "m (≥ one lattice cell 2·r_l·(1+gap)/2)");
        c.open_closed("domain.height", d.height, cell - 1e-15, 100.0, "m (≥ one lattice cell 2·r_l·(1+gap))");
        if d.half_width > 0.0 && d.height > 0.0 && d.half_width.is_finite() && d.height.is_finite() {
            let cap = Lattice::of(cfg).capacity();
            if g.count == 0 || g.count as u64 > cap {
                c.fail("grains.count", g.count, format!("1 ..= {cap} (what the initial domain's lattice holds)"));
            }
        }
    } else if g.count == 0 {
        c.fail("grains.count", g.count, "≥ 1");
    }

    let dt = cfg.time.dt;
    let material_ok = m.youngs_modulus > 0.0 && m.youngs_modulus.is_finite() && m.density > 0.0 && m.density.is_finite();
    if geometry_ok && material_ok && (3..=MAX_SIDES).contains(&g.sides) {
        let m_min = cfg.min_mass();
        let bound = crate::world::stable_dt_bound(m_min, m.youngs_modulus);
        if !(dt > 0.0 && dt <= bound) {
            c.fail(
                "time.dt",
                num(dt),
                format!(
                    "(0, {bound:.4e}] s: the stability bound stable_dt_bound(m_min = {m_min:.4e} kg, Y = {:e} N/m) = {bound:.4e} s",
                    m.youngs_modulus
                ),
            );
        }
    } else if !(dt > 0.0 && dt.is_finite()) {
        c.fail("time.dt", num(dt), "(0, stability bound] s");
    }

    let p = &cfg.deposit;
    c.open_closed("deposit.gravity", p.gravity, 0.0, 1e3, "m/s²");
    c.closed("deposit.damping", p.damping, 0.0, 100.0, "(γ during deposition)");
    c.open_closed("deposit.kinetic_energy_per_grain", p.kinetic_energy_per_grain, 0.0, 1e3, "J");
    c.at_least("deposit.max_steps", p.max_steps, 1, "steps");

    let i = &cfg.isotropic;
    c.open_closed("isotropic.pressure", i.pressure, 0.0, 1e12, "N/m");
    c.open_closed("isotropic.pressure_tolerance", i.pressure_tolerance, 0.0, 0.5, "(relative to P0)");
    c.open_closed("isotropic.fluctuation_tolerance", i.fluctuation_tolerance, 0.0, 1.0, "(relative to P0)");
    c.at_least("isotropic.fluctuation_window", i.fluctuation_window, 2, "steps");
    c.at_least("isotropic.compress_max_steps", i.compress_max_steps, 1, "steps");
    if i.relax_max_steps < i.fluctuation_window.max(1) {
        c.fail("isotropic.relax_max_steps", i.relax_max_steps, format!("≥ fluctuation_window = {} steps", i.fluctuation_window));
    }

    let s = &cfg.shear;
    c.open_closed("shear.top_velocity", s.top_velocity, 0.0, 100.0, "m/s (downwards)");
    c.open_closed("shear.strain_max", s.strain_max, 0.0, 0.9, "(ε)");
    c.at_least("shear.max_steps", s.max_steps, 1, "steps");

    let v = &cfg.servo;
    c.open_closed("servo.relaxation", v.relaxation, 0.0, 1.0, "(α)");
    c.open_closed("servo.compress_max_velocity", v.compress_max_velocity, 0.0, 100.0, "m/s");
    if !(v.shear_max_velocity >= s.top_velocity && v.shear_max_velocity <= 100.0) {
        c.fail("servo.shear_max_velocity", v.shear_max_velocity, format!("[shear.top_velocity = {}, 100] m/s", num(s.top_velocity)));
    }

    let tau_lo = 10.0 * if dt > 0.0 && dt.is_finite() { dt } else { 0.0 };
    c.open_closed("servo.integral_time", v.integral_time, tau_lo, 1e3, "s (at least 10 Δt)");

    let r = &cfg.recording;
    let emax = if s.strain_max > 0.0 && s.strain_max <= 0.9 { s.strain_max } else { 0.9 };
    c.open_closed("recording.frame_strain_step", r.frame_strain_step, 0.0, emax, "(Δε, at most shear.strain_max)");
    c.open_closed("recording.stats_interval", r.stats_interval, 0.0, 1e6, "s");
    c.open_closed("recording.scene_interval", r.scene_interval, 0.0, 1e6, "s");

    if c.errors.is_empty() {
        Ok(())
    } else {
        Err(InvalidConfig(c.errors))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Preset;

    /// Apply `edit` to the tiny preset and assert exactly `field` is rejected, with its range.
    fn rejects(field: &str, edit: impl FnOnce(&mut SimConfig)) {
        let mut cfg = Preset::Tiny.config();
        edit(&mut cfg);
        let err = validate(&cfg).expect_err(field);
        assert!(err.names(field), "{field} not named in: {err}");
        let text = err.to_string();
        assert!(text.contains(&format!("`{field}`")) && text.contains("allowed"), "{text}");
    }

    #[test]
    fn each_invalid_field_is_named_with_its_range() {
        rejects("seed", |c| c.seed = u64::MAX);
        rejects("grains.sides", |c| c.grains.sides = 2);
        rejects("grains.sides", |c| c.grains.sides = MAX_SIDES + 1);
        rejects("grains.count", |c| c.grains.count = 0);
        rejects("grains.count", |c| c.grains.count = 1_000_000);
        rejects("grains.radius_small", |c| c.grains.radius_small = -1.0);
        rejects("grains.radius_large", |c| c.grains.radius_large = 1e-3);
        rejects("grains.fraction_small", |c| c.grains.fraction_small = 1.5);
        rejects("material.youngs_modulus", |c| c.material.youngs_modulus = 0.0);
        rejects("material.density", |c| c.material.density = f64::NAN);
        rejects("material.damping", |c| c.material.damping = -0.1);
        rejects("material.tangential_stiffness", |c| c.material.tangential_stiffness = -1.0);
        rejects("material.friction", |c| c.material.friction = -0.5);
        rejects("domain.half_width", |c| c.domain.half_width = 1e-3);
        rejects("domain.height", |c| c.domain.height = f64::INFINITY);
        rejects("time.dt", |c| c.time.dt = 0.0);
        rejects("time.dt", |c| c.time.dt = 1e-3);
        rejects("deposit.gravity", |c| c.deposit.gravity = 0.0);
        rejects("deposit.damping", |c| c.deposit.damping = -1.0);
        rejects("deposit.kinetic_energy_per_grain", |c| c.deposit.kinetic_energy_per_grain = 0.0);
        rejects("deposit.max_steps", |c| c.deposit.max_steps = 0);
        rejects("isotropic.pressure", |c| c.isotropic.pressure = -2e4);
        rejects("isotropic.pressure_tolerance", |c| c.isotropic.pressure_tolerance = 0.0);
        rejects("isotropic.fluctuation_tolerance", |c| c.isotropic.fluctuation_tolerance = 2.0);
        rejects("isotropic.fluctuation_window", |c| c.isotropic.fluctuation_window = 1);
        rejects("isotropic.compress_max_steps", |c| c.isotropic.compress_max_steps = 0);
        rejects("isotropic.relax_max_steps", |c| c.isotropic.relax_max_steps = 10);
        rejects("shear.top_velocity", |c| c.shear.top_velocity = 0.0);
        rejects("shear.strain_max", |c| c.shear.strain_max = 1.0);
        rejects("shear.max_steps", |c| c.shear.max_steps = 0);
        rejects("servo.relaxation", |c| c.servo.relaxation = 0.0);
        rejects("servo.compress_max_velocity", |c| c.servo.compress_max_velocity = -1.0);
        rejects("servo.shear_max_velocity", |c| c.servo.shear_max_velocity = 0.0);
        rejects("servo.integral_time", |c| c.servo.integral_time = 1e-9);
        rejects("recording.frame_strain_step", |c| c.recording.frame_strain_step = 0.5);
        rejects("recording.stats_interval", |c| c.recording.stats_interval = 0.0);
        rejects("recording.scene_interval", |c| c.recording.scene_interval = -1.0);
    }

    #[test]
    fn dt_above_bound_prints_the_bound() {
        let mut cfg = Preset::Paper.config();
        let bound = crate::world::stable_dt_bound(cfg.min_mass(), cfg.material.youngs_modulus);
        cfg.time.dt = bound * 1.01;
        let text = validate(&cfg).unwrap_err().to_string();
        assert!(text.contains(&format!("{bound:.4e}")), "{text}");
        cfg.time.dt = bound;
        assert!(validate(&cfg).is_ok());
    }

    #[test]
    fn all_errors_are_collected() {
        let mut cfg = Preset::Tiny.config();
        cfg.grains.sides = 1;
        cfg.shear.top_velocity = -1.0;
        let err = validate(&cfg).unwrap_err();
        assert!(err.names("grains.sides") && err.names("shear.top_velocity"));
    }

    #[test]
    fn numbers_read_well() {
        assert_eq!((num(0.0), num(2e-6), num(0.5), num(100.0), num(1e15)), ("0".into(), "2e-6".into(), "0.5".into(), "100".into(), "1e15".into()));
    }

    #[test]
    fn polygon_area_limits() {
        let r: f64 = 2.0;
        assert!((polygon_area(4, r) - 2.0 * r * r).abs() < 1e-12);
        assert!((polygon_area(100_000, r) - std::f64::consts::PI * r * r).abs() < 1e-6);
    }
}
