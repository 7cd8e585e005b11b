//! Setting a varied value in a config: by its key in the config's TOML (`x_mu`, `design.n_q`,
//! `nominal.J`, ...) or, for a bare name that is no config key, as a plant parameter.

use std::collections::BTreeMap;

use crate::config::{Config, ConfigError};

/// Why a varied value cannot be set in the base config.
#[derive(Debug, thiserror::Error)]
pub enum ApplyError {
    /// The base config has no TOML form.
    #[error("the base config as TOML")]
    BaseToml(#[source] toml::ser::Error),
    /// A part of the setting's path is a value, not a table.
    #[error("{name}: `{part}` is not a table")]
    NotATable {
        /// The varied setting.
        name: String,
        /// The part of its path.
        part: String,
    },
    /// A whole-number setting given a fraction.
    #[error("{name} is an integer setting, got {value}")]
    NotAnInteger {
        /// The varied setting.
        name: String,
        /// The value.
        value: f64,
    },
    /// A setting that is no number.
    #[error("{name} is a {kind} setting, not a number")]
    NotANumber {
        /// The varied setting.
        name: String,
        /// Its TOML type.
        kind: &'static str,
    },
    /// The config with the values set does not parse (an unknown key, ...).
    #[error("{0}")]
    Parse(String),
    /// The config with the values set is not valid.
    #[error(transparent)]
    Config(#[from] ConfigError),
}

/// Where `name` lives in the config's TOML tree.
fn path_of(base: &toml::Table, name: &str) -> Vec<String> {
    if name.contains('.') {
        return name.split('.').map(str::to_string).collect();
    }
    if base.contains_key(name) {
        return vec![name.to_string()];
    }
    crate::plant::PlantOverrides::parameter_path(name)
}

/// The unit of the varied setting `name` (SI, as FMI names units), when it has one: a plant
/// parameter's from `plant_units` (the plant's model description), a config key's from what
/// the config documents for it.
pub fn unit_of(
    base: &Config,
    name: &str,
    plant_units: &BTreeMap<String, String>,
) -> Option<String> {
    let tree = toml::Table::try_from(base).ok()?;
    let path = path_of(&tree, name);
    let parts: Vec<&str> = path.iter().map(String::as_str).collect();
    let unit = match parts.as_slice() {
        ["plant", .., last] => return plant_units.get(*last).cloned(),
        // The nominal model's J, D, K_T and R are the plant's quantities.
        ["nominal", key] => ballscrew_model::real_unit(key)?,
        ["x_mu"] | ["divergence_bound"] => "m",
        ["current_limit"] => "A",
        ["design", "ts"] => "s",
        ["design", "bandwidth_hz"] => "Hz",
        _ => return None,
    };
    Some(unit.to_string())
}

/// `base` with `values` set.
pub fn with_values(base: &Config, values: &[(String, f64)]) -> Result<Config, ApplyError> {
    let mut tree = toml::Table::try_from(base).map_err(ApplyError::BaseToml)?;
    for (name, value) in values {
        let path = path_of(&tree, name);
        let (last, parents) = path.split_last().expect("a path has a name");
        let mut table = &mut tree;
        for p in parents {
            table = table
                .entry(p.clone())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                .as_table_mut()
                .ok_or_else(|| ApplyError::NotATable {
                    name: name.clone(),
                    part: p.clone(),
                })?;
        }
        let v = match table.get(last) {
            Some(toml::Value::Integer(_)) => {
                if value.fract() != 0.0 {
                    return Err(ApplyError::NotAnInteger {
                        name: name.clone(),
                        value: *value,
                    });
                }
                toml::Value::Integer(*value as i64)
            }
            Some(toml::Value::Float(_)) | None => toml::Value::Float(*value),
            Some(other) => {
                return Err(ApplyError::NotANumber {
                    name: name.clone(),
                    kind: other.type_str(),
                })
            }
        };
        table.insert(last.clone(), v);
    }
    let config: Config = tree
        .try_into()
        .map_err(|e: toml::de::Error| ApplyError::Parse(e.message().trim_end().to_string()))?;
    config.validate()?;
    Ok(config)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_nested_keys_and_plant_parameters() {
        let base = Config::case(1).unwrap();
        let c = with_values(
            &base,
            &[
                ("x_mu".into(), 4e-6),
                ("design.n_q".into(), 8.0),
                ("nominal.J".into(), 0.02),
                ("T_c".into(), 2.5),
            ],
        )
        .unwrap();
        assert_eq!(c.x_mu, 4e-6);
        assert_eq!(c.design.n_q, 8);
        assert_eq!(c.nominal.j, 0.02);
        assert_eq!(c.plant.t_c, Some(2.5));
        let e = with_values(&base, &[("design.n_q".into(), 8.5)]).unwrap_err();
        assert!(e.to_string().contains("integer"), "{e}");
        let e = with_values(&base, &[("design.nq".into(), 8.0)]).unwrap_err();
        assert!(e.to_string().contains("nq"), "{e}");
        let e = with_values(&base, &[("x_mu".into(), -1.0)]).unwrap_err();
        assert!(e.to_string().contains("x_mu"), "{e}");
    }

    #[test]
    fn units_of_config_keys_and_plant_parameters() {
        let base = Config::case(1).unwrap();
        let plant = BTreeMap::from([("T_c".to_string(), "N.m".to_string())]);
        let unit = |name| unit_of(&base, name, &plant);
        assert_eq!(unit("T_c").as_deref(), Some("N.m"));
        assert_eq!(unit("plant.T_c").as_deref(), Some("N.m"));
        assert_eq!(
            unit("x_region"),
            None,
            "what the plant does not declare has none"
        );
        assert_eq!(unit("nominal.J").as_deref(), Some("kg.m2"));
        assert_eq!(unit("x_mu").as_deref(), Some("m"));
        assert_eq!(unit("design.bandwidth_hz").as_deref(), Some("Hz"));
        assert_eq!(unit("design.n_q"), None);
    }
}
