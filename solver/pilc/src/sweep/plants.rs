//! The plants of a sweep's runs. Each worker thread keeps one FMU instance from run to run: the
//! FMU is unpacked and loaded once, each run's `[plant]` settings are checked against the same
//! import ([`FmuFile::with_overrides`]) and written into the worker's instance
//! ([`FmuPlant::configure`]: fmi2Reset, parameters, initialisation), which then gives, bitwise,
//! what a new instance would (a test compares with fresh `pilc run`s).

use std::collections::BTreeMap;
use std::path::Path;

use crate::config::Config;
use crate::learner::LearnError;
use crate::plant::{EmbeddedPlant, FmuFile, FmuLog, FmuPlant, PlantError, PlantOverrides};
use crate::run_folder::Summary;
use crate::schedule::run_schedule;

use super::Runner;

/// Where the runs of a sweep get their plant.
pub enum SweepPlant {
    /// The embedded model, made anew for each run (it costs nothing to make).
    Embedded,
    /// Instances of one FMU, one per worker thread, reused across runs.
    Fmu {
        /// The unpacked FMU.
        file: FmuFile,
        /// Which of its log messages reach the log.
        log: FmuLog,
    },
}

impl SweepPlant {
    /// The FMU at `path`, unpacked once and checked with the base config's `[plant]` settings.
    pub fn fmu(path: &Path, base: &PlantOverrides, log: FmuLog) -> Result<Self, PlantError> {
        Ok(Self::Fmu {
            file: FmuFile::open(path, base)?,
            log,
        })
    }

    /// One line saying what the plants are.
    pub fn describe(&self) -> String {
        match self {
            Self::Embedded => "embedded model".into(),
            Self::Fmu { file, .. } => format!("FMU {}", file.path().display()),
        }
    }

    /// The worker's instance set up for `config`: its own, configured, or a new one.
    fn fmu_plant<'a>(
        file: &FmuFile,
        log: FmuLog,
        slot: &'a mut Option<FmuPlant>,
        config: &Config,
    ) -> Result<&'a mut FmuPlant, PlantError> {
        let file = file.with_overrides(&config.plant)?;
        if let Some(plant) = slot.as_mut() {
            if let Err(e) = plant.configure(&file, config.trial_length) {
                *slot = None;
                return Err(e);
            }
        } else {
            *slot = Some(file.instantiate(config.trial_length, log)?);
        }
        Ok(slot.as_mut().expect("set above"))
    }
}

/// Why one run of a sweep could not finish.
#[derive(Debug, thiserror::Error)]
pub enum SweepRunError {
    /// Its plant could not be made or configured.
    #[error(transparent)]
    Plant(#[from] PlantError),
    /// The run itself failed.
    #[error(transparent)]
    Run(#[from] LearnError),
}

impl Runner for SweepPlant {
    /// The worker's FMU instance, once it has one.
    type Worker = Option<FmuPlant>;

    fn worker(&self) -> Self::Worker {
        None
    }

    type Error = SweepRunError;

    fn run(&self, slot: &mut Self::Worker, config: &Config) -> Result<Summary, SweepRunError> {
        let result = match self {
            Self::Embedded => {
                let mut plant = EmbeddedPlant::new(&config.plant)?;
                run_schedule(config, &mut plant, |_| {})
            }
            Self::Fmu { file, log } => {
                let plant = Self::fmu_plant(file, *log, slot, config)?;
                run_schedule(config, plant, |_| {})
            }
        };
        let summary = result.map(|r| r.summary).map_err(SweepRunError::from);
        if !matches!(&summary, Ok(s) if s.error.is_none()) {
            // An instance whose run failed may be in its error state: the next run gets a new
            // one.
            *slot = None;
        }
        summary
    }

    fn parameter_units(&self) -> BTreeMap<String, String> {
        match self {
            Self::Embedded => crate::plant::embedded_parameter_units(),
            Self::Fmu { file, .. } => file.parameter_units(),
        }
    }

    fn max_workers(&self) -> usize {
        match self {
            Self::Fmu { file, .. } if file.once_per_process() => 1,
            _ => usize::MAX,
        }
    }
}
