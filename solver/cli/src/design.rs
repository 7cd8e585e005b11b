//! `pilc design`: the design of a configuration, printed.

use std::path::Path;

use pilc::config::Config;
use pilc::design::Design;

use crate::Failure;

/// Prints the design of the settings in `config` (the defaults without one).
pub fn cmd_design(config: Option<&Path>) -> Result<(), Failure> {
    let config = match config {
        Some(p) => Config::from_file(p)?,
        None => Config::default(),
    };
    let design = Design::new(&config.nominal, &config.design)?;
    crate::out::say(&design.describe());
    Ok(())
}
