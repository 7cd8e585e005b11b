//! A whole run: every trial of the schedule for every method. A failure during the trials ends
//! the run with the finished trials kept and the reason in the summary.

use std::collections::BTreeMap;
use std::path::Path;

use crate::config::{Config, Method};
use crate::error;
use crate::learner::{LearnError, Learner};
use crate::plant::Plant;
use crate::run_folder::{
    self, Convergence, MethodTrials, RunFolderError, Summary, Trial, TrialSeries, SCHEMA_VERSION,
};
use crate::truth;

/// What a run produced: `summary.json` and the signals of every finished trial.
pub struct RunOutput {
    pub summary: Summary,
    /// The signals of each (method, trial).
    pub series: BTreeMap<(Method, usize), TrialSeries>,
}

impl RunOutput {
    /// Writes the run folder `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), RunFolderError> {
        run_folder::write_run(
            dir,
            &self.summary,
            self.series.iter().map(|((m, j), s)| (m, *j, s)),
        )
    }
}

/// Runs the schedule. `on_trial` sees each trial's results as they finish (for tables and
/// progress bars). A configuration or design error is returned as `Err`; a failure during the
/// trials ends the run with the finished trials in the output and the reason in
/// `summary.error`.
pub fn run_schedule(
    config: &Config,
    plant: &mut dyn Plant,
    mut on_trial: impl FnMut(&[Trial]),
) -> Result<RunOutput, LearnError> {
    let mut learner = Learner::new(config.clone())?;
    let parameters = plant.parameters()?;
    let mut methods: BTreeMap<Method, MethodTrials> = config
        .methods
        .iter()
        .map(|&m| (m, MethodTrials::default()))
        .collect();
    let mut series = BTreeMap::new();
    let mut failure = None;
    while !learner.finished() {
        match learner.run_trial(plant) {
            Ok(trials) => {
                on_trial(&trials);
                for Trial { record, series: s } in trials {
                    series.insert((record.method, record.trial), s);
                    methods
                        .entry(record.method)
                        .or_default()
                        .trials
                        .push(record);
                }
            }
            Err(e) => {
                failure = Some(error::chain(&e));
                break;
            }
        }
    }
    let summary = Summary {
        schema_version: SCHEMA_VERSION,
        case: config.name.clone(),
        plant: plant.describe(),
        convergence: Convergence {
            max_gain: learner.design().max_gain,
            n_q: config.design.n_q,
        },
        theta_true: truth::theta_true(&parameters),
        plant_parameters: parameters,
        completed: failure.is_none(),
        error: failure,
        methods,
        settings: config.clone(),
    };
    Ok(RunOutput { summary, series })
}
