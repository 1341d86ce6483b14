//! Building the effective config: preset → TOML file merged over it → command-line overrides
//! → validation.

use std::path::{Path, PathBuf};

use super::{validate, InvalidConfig, Preset, SimConfig};

/// Command-line overrides; `None` leaves the value of the preset/file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    /// `--sides N` → `grains.sides`.
    pub sides: Option<u32>,
    /// `--mu M` → `material.friction`.
    pub friction: Option<f64>,
    /// `--seed S` → `seed`.
    pub seed: Option<u64>,
    /// `--particles P` → `grains.count`.
    pub particles: Option<u32>,
}

impl Overrides {
    /// Apply the overrides to `cfg`.
    pub fn apply(&self, cfg: &mut SimConfig) {
        if let Some(n) = self.sides {
            cfg.grains.sides = n;
        }
        if let Some(mu) = self.friction {
            cfg.material.friction = mu;
        }
        if let Some(s) = self.seed {
            cfg.seed = s;
        }
        if let Some(p) = self.particles {
            cfg.grains.count = p;
        }
    }
}

/// Why no effective config could be built.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("cannot read config {path}: {source}")]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("config {path} is not valid TOML for sim: {message}")]
    Parse { path: PathBuf, message: String },
    #[error(transparent)]
    Invalid(#[from] InvalidConfig),
}

/// Recursively merge `over` into `base`: tables merge key by key, everything else replaces.
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// Merge the TOML `text` (from `path`, used in messages) over `preset`. Keys the file leaves
/// out keep the preset's values; unknown keys and wrong types are rejected with their path.
pub fn merge_toml(preset: Preset, text: &str, path: &Path) -> Result<SimConfig, ConfigError> {
    let parse_err = |message: String| ConfigError::Parse { path: path.to_path_buf(), message };
    let over: toml::Table = toml::from_str(text).map_err(|e| parse_err(e.to_string()))?;
    let mut base: toml::Table =
        toml::Table::try_from(preset.config()).expect("a preset serialises to a TOML table");
    merge(&mut base, over);
    let merged = toml::to_string(&base).expect("merged table serialises");
    SimConfig::from_toml(&merged).map_err(|e| parse_err(e.to_string()))
}

/// The validated effective config: `preset`, then the file at `config` (if any), then
/// `overrides`.
pub fn resolve(
    preset: Preset,
    config: Option<&Path>,
    overrides: &Overrides,
) -> Result<SimConfig, ConfigError> {
    let mut cfg = match config {
        None => preset.config(),
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|source| ConfigError::Read { path: path.to_path_buf(), source })?;
            merge_toml(preset, &text, path)?
        }
    };
    overrides.apply(&mut cfg);
    validate(&cfg)?;
    Ok(cfg)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> &'static Path {
        Path::new("test.toml")
    }

    #[test]
    fn flags_override_preset_and_file() {
        let file = "seed = 7\n[grains]\nsides = 5\n[material]\nfriction = 0.1\n";
        let mut cfg = merge_toml(Preset::Tiny, file, p()).unwrap();
        assert_eq!((cfg.seed, cfg.grains.sides, cfg.material.friction), (7, 5, 0.1));
        assert_eq!(cfg.grains.count, Preset::Tiny.config().grains.count, "untouched key kept");
        let o = Overrides { sides: Some(64), friction: Some(10.0), seed: Some(9), particles: Some(50) };
        o.apply(&mut cfg);
        assert_eq!((cfg.seed, cfg.grains.sides, cfg.material.friction, cfg.grains.count), (9, 64, 10.0, 50));
        validate(&cfg).unwrap();
    }

    #[test]
    fn unknown_keys_are_rejected() {
        for text in ["colour = 1\n", "[grains]\nside = 6\n", "[nonsense]\na = 1\n"] {
            let err = merge_toml(Preset::Tiny, text, p()).unwrap_err().to_string();
            assert!(err.contains("unknown"), "{text:?}: {err}");
        }
    }

    #[test]
    fn wrong_type_is_rejected_with_the_key() {
        let err = merge_toml(Preset::Tiny, "[time]\ndt = \"fast\"\n", p()).unwrap_err().to_string();
        assert!(err.contains("dt"), "{err}");
    }

    #[test]
    fn toml_round_trip_of_the_effective_config() {
        for preset in Preset::ALL {
            let mut cfg = preset.config();
            Overrides { sides: Some(13), friction: Some(0.01), seed: Some(i64::MAX as u64), particles: None }
                .apply(&mut cfg);
            let text = cfg.to_toml();
            assert_eq!(SimConfig::from_toml(&text).unwrap(), cfg, "{text}");
            // A recorded config, used as a config file, reproduces itself under any preset.
            assert_eq!(merge_toml(Preset::Paper, &text, p()).unwrap(), cfg);
        }
    }

    #[test]
    fn resolve_validates_after_overrides() {
        let o = Overrides { sides: Some(2), ..Default::default() };
        match resolve(Preset::Tiny, None, &o) {
            Err(ConfigError::Invalid(e)) => assert!(e.names("grains.sides")),
            other => panic!("{other:?}"),
        }
        assert!(resolve(Preset::Tiny, None, &Overrides::default()).is_ok());
    }

    #[test]
    fn missing_file_is_a_read_error() {
        let err = resolve(Preset::Tiny, Some(Path::new("/nonexistent/x.toml")), &Overrides::default());
        assert!(matches!(err, Err(ConfigError::Read { .. })));
    }
}
