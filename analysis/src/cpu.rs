//! Which code the frame pipeline runs on this CPU.
//!
//! The hot functions of the pipeline are compiled twice (the `multiversion` crate): for the
//! baseline x86-64 that every build targets, and for the x86-64-v3 instruction set ([`TARGET`]:
//! AVX2, BMI1/2, LZCNT, POPCNT, MOVBE, F16C, FMA; Intel Haswell and AMD Excavator onwards). On
//! first use each of them checks the CPU once and then calls the copy the CPU can run, so the
//! binary stays portable (no "illegal instruction" on an older CPU) and is 3–4 % faster where
//! the extensions are present (BENCHMARKS.md, session 16). The copies are:
//! the contact indices of [`crate::load::FrameView::new`], the peeling of
//! [`crate::rattlers::find_rattlers`], [`crate::network::Network::build`],
//! [`crate::cells::Faces::trace`], [`crate::quadrons::quadrons`],
//! [`crate::stress::contact_sums`], [`crate::frame_analysis::analyze_frame`] (the cell loops:
//! stresses, principal axes, ellipses, orientations) and the page encoders
//! [`crate::float_nulls::encode`] and [`crate::delta_packed::encode`].
//!
//! **Same numbers on every CPU.** Rust gives every floating-point operation its IEEE result
//! whatever the target features: it never fuses a·b + c into an FMA on its own, and nothing here
//! asks for one. The v3 copies only use wider or shorter instruction encodings (three-operand
//! AVX forms, BMI bit operations, vector loops), so they return the same bits; the tables of
//! the bench files were compared byte for byte against a baseline build.
//!
//! The functions the copies call are inlined into both (`#[inline(always)]` where a single
//! caller used to inline them and two copies of the caller no longer do); a function that is
//! not inlined runs its baseline code.

/// The target of the second copy, as `multiversion` spells it. Every `#[multiversion]` in this
/// crate uses this string (a test below checks the sources).
pub const TARGET: &str = "x86_64+avx2+bmi1+bmi2+fma+lzcnt+popcnt+movbe+f16c";

/// The instruction set the multiversioned functions run on this CPU: `"x86-64-v3"` or
/// `"x86-64"` (reported by `cells bench`).
pub fn level() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        let v3 = std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("bmi1")
            && std::arch::is_x86_feature_detected!("bmi2")
            && std::arch::is_x86_feature_detected!("fma")
            && std::arch::is_x86_feature_detected!("lzcnt")
            && std::arch::is_x86_feature_detected!("popcnt")
            && std::arch::is_x86_feature_detected!("movbe")
            && std::arch::is_x86_feature_detected!("f16c");
        if v3 {
            return "x86-64-v3";
        }
        "x86-64"
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        std::env::consts::ARCH
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every multiversioned function of the crate names [`TARGET`], and [`level`] checks the
    /// features [`TARGET`] lists.
    #[test]
    fn every_multiversioned_function_uses_the_one_target() {
        let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let mut found = 0;
        let mut stack = vec![src];
        while let Some(dir) = stack.pop() {
            for entry in std::fs::read_dir(&dir).unwrap() {
                let p = entry.unwrap().path();
                if p.is_dir() {
                    stack.push(p);
                    continue;
                }
                if p.file_name().is_some_and(|n| n == "cpu.rs") {
                    continue;
                }
                let text = std::fs::read_to_string(&p).unwrap();
                for (i, _) in text.match_indices("#[multiversion::multiversion(") {
                    let line = text[i..].lines().next().unwrap();
                    assert_eq!(line, format!("#[multiversion::multiversion(targets(\"{TARGET}\"))]"), "{}", p.display());
                    found += 1;
                }
            }
        }
        assert_eq!(found, 9, "the functions listed in the module docs");
        let me = include_str!("cpu.rs");
        for feature in TARGET.split('+').skip(1) {
            assert!(me.contains(&format!("is_x86_feature_detected!(\"{feature}\")")), "{feature}");
        }
    }
}
