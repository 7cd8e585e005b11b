//! Setting a varied value in a config: by its key in the config's TOML (`x_mu`, `design.n_q`,
//! `nominal.J`, ...) or, for a bare name that is no config key, as a plant parameter.

use crate::config::{Config, ConfigError};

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

/// `base` with `values` set.
pub fn apply(base: &Config, values: &[(String, f64)]) -> Result<Config, ConfigError> {
    let mut tree = toml::Table::try_from(base)
        .map_err(|e| ConfigError::invalid(format!("the base config as TOML: {e}")))?;
    for (name, value) in values {
        let path = path_of(&tree, name);
        let (last, parents) = path.split_last().expect("a path has a name");
        let mut table = &mut tree;
        for p in parents {
            table = table
                .entry(p.clone())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                .as_table_mut()
                .ok_or_else(|| ConfigError::invalid(format!("{name}: `{p}` is not a table")))?;
        }
        let v = match table.get(last) {
            Some(toml::Value::Integer(_)) => {
                if value.fract() != 0.0 {
                    return Err(ConfigError::invalid(format!(
                        "{name} is an integer setting, got {value}"
                    )));
                }
                toml::Value::Integer(*value as i64)
            }
            Some(toml::Value::Float(_)) | None => toml::Value::Float(*value),
            Some(other) => {
                return Err(ConfigError::invalid(format!(
                    "{name} is a {} setting, not a number",
                    other.type_str()
                )))
            }
        };
        table.insert(last.clone(), v);
    }
    let config: Config = tree
        .try_into()
        .map_err(|e: toml::de::Error| ConfigError::invalid(e.message().trim_end().to_string()))?;
    config.validate()?;
    Ok(config)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_nested_keys_and_plant_parameters() {
        let base = Config::case(1).unwrap();
        let c = apply(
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
        assert_eq!(c.plant.apply_to(Default::default()).t_c, 2.5);
        let e = apply(&base, &[("design.n_q".into(), 8.5)]).unwrap_err();
        assert!(e.to_string().contains("integer"), "{e}");
        let e = apply(&base, &[("design.nq".into(), 8.0)]).unwrap_err();
        assert!(e.to_string().contains("nq"), "{e}");
        let e = apply(&base, &[("x_mu".into(), -1.0)]).unwrap_err();
        assert!(e.to_string().contains("x_mu"), "{e}");
    }
}
