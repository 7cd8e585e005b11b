//! A whole run: every trial of the schedule for every method. A failure during the trials ends
//! the run with the finished trials kept and the reason in the summary.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Instant, SystemTime};

use crate::config::{Config, Method};
use crate::learner::{LearnError, Learner};
use crate::plant::Plant;
use crate::run_folder::{
    self, Convergence, MethodTrials, RunFolderError, StopReason, Summary, Trial, TrialRecord,
    TrialSeries, SCHEMA_VERSION,
};
use crate::{checks, error, truth};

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
    on_trial: impl FnMut(&[Trial]),
) -> Result<RunOutput, LearnError> {
    run_schedule_until(config, plant, on_trial, &AtomicBool::new(false))
}

/// [`run_schedule`] that stops before the next trial once `stop` is set (an interrupt): the
/// finished trials are kept and `summary.stopped` is [`StopReason::Interrupted`].
pub fn run_schedule_until(
    config: &Config,
    plant: &mut dyn Plant,
    mut on_trial: impl FnMut(&[Trial]),
    stop: &AtomicBool,
) -> Result<RunOutput, LearnError> {
    let started = SystemTime::now();
    let clock = Instant::now();
    let mut learner = Learner::new(config.clone())?;
    let parameters = plant.parameters()?;
    let mut methods: BTreeMap<Method, MethodTrials> = config
        .methods
        .iter()
        .map(|&m| (m, MethodTrials::default()))
        .collect();
    let mut series = BTreeMap::new();
    let mut stopped = None;
    let mut failure = None;
    while !learner.finished() {
        if stop.load(Ordering::SeqCst) {
            stopped = Some(StopReason::Interrupted);
            failure = Some(format!(
                "interrupted before trial {} (SIGINT or SIGTERM)",
                learner.next_trial()
            ));
            break;
        }
        match learner.run_trial(plant) {
            Ok(mut trials) => {
                for t in &mut trials {
                    let rows = &methods[&t.record.method].trials;
                    t.record
                        .warnings
                        .extend(growth_on_reference(rows, &t.record));
                }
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
                stopped = Some(StopReason::Error);
                failure = Some(error::chain(&e));
                break;
            }
        }
    }
    let summary = Summary {
        schema_version: SCHEMA_VERSION,
        pilc_version: env!("CARGO_PKG_VERSION").to_string(),
        case: config.name.clone(),
        plant: plant.describe(),
        started: humantime::format_rfc3339_millis(started).to_string(),
        duration_s: clock.elapsed().as_secs_f64(),
        convergence: Convergence {
            max_gain: learner.design().max_gain,
            n_q: config.design.n_q,
        },
        theta_parameters: run_folder::theta_parameters(),
        theta_true: truth::theta_true(&parameters),
        plant_parameters: parameters,
        completed: stopped.is_none(),
        stopped,
        error: failure,
        warnings: checks::convergence_warning(learner.design().max_gain)
            .into_iter()
            .collect(),
        methods,
        settings: config.clone(),
    };
    Ok(RunOutput { summary, series })
}

/// S-ILC's warning when its RMS grew three trials in a row on the reference of `new`, once per
/// stretch of trials on that reference.
pub fn growth_on_reference(rows: &[TrialRecord], new: &TrialRecord) -> Option<String> {
    if new.method != Method::SIlc {
        return None;
    }
    let phase: Vec<&TrialRecord> = rows
        .iter()
        .rev()
        .take_while(|r| r.reference == new.reference)
        .collect();
    let warned = |r: &&TrialRecord| {
        r.warnings
            .iter()
            .any(|w| w.starts_with(checks::GROWTH_WARNING))
    };
    if phase.iter().any(warned) {
        return None;
    }
    let mut same: Vec<f64> = phase.iter().map(|r| r.rms_m).collect();
    same.reverse();
    same.push(new.rms_m);
    checks::growth_warning(&same)
}
