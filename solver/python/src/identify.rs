//! `pilc.identify`: the paper's Section 2 on an FMU, as `pilc identify` runs it, returning what
//! `identified.json` holds (as JSON text; the Python side parses it).

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use pilc::config::Config;
use pilc::identify::{identify as run_identification, longest_experiment};
use pilc::plant::FmuPlant;
use pyo3::prelude::*;

use crate::config::ConfigArgs;
use crate::errors::{IdentifyError, IntoPy};
use crate::interrupt::interruptible;

/// Identifies the plant `fmu` with the configuration's `[nominal]`, `[plant]`, `[design] ts`
/// and `[identify]`; returns `identified.json`'s text.
#[pyfunction]
#[pyo3(signature = (fmu, config_path=None, config_json=None))]
pub fn identify(
    py: Python<'_>,
    fmu: PathBuf,
    config_path: Option<PathBuf>,
    config_json: Option<String>,
) -> PyResult<String> {
    let config = if config_path.is_none() && config_json.is_none() {
        Config::default()
    } else {
        ConfigArgs {
            path: config_path,
            json: config_json,
            case: None,
            methods: None,
        }
        .load(1)?
    };
    let settings = config.identify.clone();
    settings.validate(config.design.ts).py_err()?;
    let stop = AtomicBool::new(false);
    let (result, raised) = interruptible(
        py,
        &stop,
        |_, _| Ok(()),
        |_| -> PyResult<String> {
            let mut plant = FmuPlant::load(
                &fmu,
                &config.plant,
                longest_experiment(&settings, config.design.ts),
            )
            .py_err()?;
            let run = run_identification(&mut plant, &config, &settings, &stop, |_| {}).py_err()?;
            if let Some(e) = &run.summary.error {
                return Err(IdentifyError::new_err(format!(
                    "identification stopped early: {e}"
                )));
            }
            Ok(serde_json::to_string_pretty(&run.summary).expect("an identification serialises"))
        },
    );
    if let Some(e) = raised {
        return Err(e);
    }
    result
}
