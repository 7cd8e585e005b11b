//! The configuration of a run or session as Python gives it: a TOML file, a dict (passed here as
//! JSON text with the TOML's keys), or a case of docs/protocol.md; and a list of methods.

use std::path::PathBuf;

use pilc::config::{Config, ConfigError, Method};
use pyo3::prelude::*;

use crate::errors::{self, IntoPy};

/// Where the configuration comes from.
pub struct ConfigArgs {
    /// A TOML file.
    pub path: Option<PathBuf>,
    /// A dict with the TOML's keys, as JSON text.
    pub json: Option<String>,
    /// A case (1, 2 or 3).
    pub case: Option<u32>,
    /// Methods by name, replacing the config's.
    pub methods: Option<Vec<String>>,
}

impl ConfigArgs {
    /// The config, validated; without a file, dict or case that of `default_case`.
    pub fn load(&self, default_case: u32) -> PyResult<Config> {
        if self.case.is_some() && (self.path.is_some() || self.json.is_some()) {
            return Err(errors::ConfigError::new_err(
                "config and case contradict each other: a config has its own schedule",
            ));
        }
        let mut config = match (&self.path, &self.json) {
            (Some(p), _) => Config::from_file(p).py_err()?,
            (None, Some(json)) => from_json(json)?,
            (None, None) => {
                let n = self.case.unwrap_or(default_case);
                Config::case(n)
                    .ok_or(ConfigError::UnknownCase(n))
                    .py_err()?
            }
        };
        if let Some(ms) = &self.methods {
            config.methods = ms
                .iter()
                .map(|m| Method::parse(m.trim()))
                .collect::<Result<_, _>>()
                .py_err()?;
        }
        config.validate().py_err()?;
        Ok(config)
    }
}

/// A config from a dict with the TOML's keys (JSON text): read as the same TOML would be, so
/// that defaults, checks and messages are the file's.
fn from_json(json: &str) -> PyResult<Config> {
    let value: toml::Value = serde_json::from_str(json).map_err(|e| {
        errors::ConfigError::new_err(format!("the config dict is not TOML data: {e}"))
    })?;
    let text = toml::to_string(&value).map_err(|e| {
        errors::ConfigError::new_err(format!("the config dict is not TOML data: {e}"))
    })?;
    Config::from_toml(&text).py_err()
}
