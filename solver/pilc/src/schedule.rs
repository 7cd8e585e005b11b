//! A whole run: every trial of the schedule for every method. A failure during the trials ends
//! the run with the finished trials kept and the reason in the summary.
//!
//! [`run_schedule`] runs on one plant, trial by trial, method by method. [`run_parallel`] gives
//! the methods to worker threads, one plant each: the methods learn independently (each trial
//! depends only on the method's own last trial, and every trial starts from the plant's initial
//! state), so the results are bitwise those of the serial order, and so is what is kept when a
//! trial fails.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Condvar, Mutex};
use std::time::{Instant, SystemTime};

use crate::config::Config;
use crate::design::MeasuredConvergence;
use crate::learner::{LearnError, Learner, MethodState};
use crate::method::Method;
use crate::plant::{Parameters, Plant, PlantError, PlantInfo, PlantSource, ResetStrategy};
use crate::run_folder::{
    self, Convergence, MethodTrials, RunFolderError, SignalFormat, StopReason, Summary, Trial,
    TrialRecord, TrialSeries, SCHEMA_VERSION,
};
use crate::{checks, error, truth};

/// What a run produced: `summary.json` and the signals of every finished trial.
pub struct RunOutput {
    /// What `summary.json` holds.
    pub summary: Summary,
    /// The signals of each (method, trial).
    pub series: BTreeMap<(Method, usize), TrialSeries>,
}

impl RunOutput {
    /// Writes the run folder `dir` (the signals as `summary.signals` says).
    pub fn write(&self, dir: &Path) -> Result<(), RunFolderError> {
        self.write_as(dir, self.summary.signals)
    }

    /// Writes the run folder `dir` with the signals in `format` (recorded in its summary).
    pub fn write_as(&self, dir: &Path, format: SignalFormat) -> Result<(), RunFolderError> {
        run_folder::write_run_as(
            dir,
            &self.summary,
            self.series.iter().map(|((m, j), s)| (m, *j, s)),
            format,
        )
    }
}

/// Runs the schedule on one plant. `on_trial` sees each trial's results as they finish (for
/// tables and progress bars). A configuration or design error is returned as `Err`; a failure
/// during the trials ends the run with the finished trials in the output and the reason in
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
    let mut collected = Collected::new(config);
    let mut learner = Learner::new(config.clone())?;
    collected.measured = checks::measured_frf(config, learner.design())?;
    let parameters = plant.parameters()?;
    let mut end = End::Completed;
    while !learner.finished() {
        if stop.load(Ordering::SeqCst) {
            end = End::Interrupted(learner.next_trial());
            break;
        }
        match learner.run_trial(plant) {
            Ok(mut trials) => {
                collected.annotate(&mut trials);
                on_trial(&trials);
                collected.add(trials);
            }
            Err(e) => {
                end = End::Failed(error::chain(&e));
                break;
            }
        }
    }
    Ok(collected.finish(config, &learner, plant.describe(), parameters, end))
}

/// [`run_schedule`] with the methods on up to `workers` threads, each with its own plant from
/// `source` (at most `source.max_open()` at once). Same results, bitwise, and the same calls
/// of `on_trial` (each trial's methods together, in trial order), on the calling thread.
/// Once `stop` is set, no trial beyond the latest one started begins, and the run ends as
/// interrupted with every method at that trial.
pub fn run_parallel(
    config: &Config,
    source: &dyn PlantSource,
    workers: usize,
    mut on_trial: impl FnMut(&[Trial]),
    stop: &AtomicBool,
) -> Result<RunOutput, LearnError> {
    let methods = config.methods.clone();
    let workers = workers.min(methods.len()).min(source.max_open()).max(1);
    if workers == 1 {
        config.validate()?;
        let mut plant = source.open()?;
        return run_schedule_until(config, plant.as_mut(), on_trial, stop);
    }
    let mut collected = Collected::new(config);
    let learner = Learner::new(config.clone())?;
    collected.measured = checks::measured_frf(config, learner.design())?;
    let total = config.total_trials();
    let board = Board {
        state: Mutex::new(BoardState {
            next: vec![1; methods.len()],
            states: methods
                .iter()
                .map(|&m| Some(learner.initial_state(m)))
                .collect(),
            running: 0,
            stop_after: total,
        }),
        changed: Condvar::new(),
        interrupt: stop,
    };
    let (tx, rx) = mpsc::channel::<Message>();
    std::thread::scope(|scope| {
        for w in 0..workers {
            let tx = tx.clone();
            let (board, learner, methods) = (&board, &learner, &methods);
            scope.spawn(move || worker(w, source, learner, methods, board, tx));
        }
        drop(tx);
        // The trials of each method as they come, handed on in trial order.
        let mut done: BTreeMap<(usize, usize), Trial> = BTreeMap::new();
        let mut failures: Vec<(usize, usize, LearnError)> = Vec::new();
        let mut opened: Option<(PlantInfo, Parameters)> = None;
        let mut open_error: Option<PlantError> = None;
        let mut last_reset: Option<ResetStrategy> = None;
        let mut emit = 1;
        for message in rx {
            match message {
                Message::Opened(describe, parameters) => {
                    opened = opened.or(Some((describe, parameters)))
                }
                // Any worker's instance may have fallen back to a later reset strategy.
                Message::Closed(reset) => last_reset = last_reset.max(reset),
                Message::OpenFailed(e) => {
                    open_error.get_or_insert(e);
                    board.stop(0);
                }
                Message::Done(k, j, result) => match *result {
                    Ok(trial) => {
                        done.insert((j, k), trial);
                    }
                    Err(e) => failures.push((j, k, e)),
                },
            }
            let first_failure = failures.iter().map(|f| f.0).min().unwrap_or(usize::MAX);
            while emit < first_failure && (0..methods.len()).all(|k| done.contains_key(&(emit, k)))
            {
                let mut trials: Vec<Trial> = (0..methods.len())
                    .map(|k| done.remove(&(emit, k)).expect("checked"))
                    .collect();
                collected.annotate(&mut trials);
                on_trial(&trials);
                collected.add(trials);
                emit += 1;
            }
        }
        if let Some(e) = open_error {
            return Err(e.into());
        }
        // As serially: the first failure in (trial, method) order ends the run, and the
        // trials before it are kept.
        failures.sort_by_key(|f| (f.0, f.1));
        let end = match failures.first() {
            Some(f) => End::Failed(error::chain(&f.2)),
            None if emit <= total => End::Interrupted(emit),
            None => End::Completed,
        };
        let (mut describe, parameters) = opened.expect("a worker opened its plant");
        if let Some(fmu) = describe.fmu.as_mut() {
            fmu.reset = fmu.reset.max(last_reset);
        }
        Ok(collected.finish(config, &learner, describe, parameters, end))
    })
}

/// What a worker tells the calling thread.
enum Message {
    /// The first plant opened: its description and parameters (as `run_schedule` records).
    Opened(PlantInfo, Parameters),
    OpenFailed(PlantError),
    /// A worker is done: how its FMU instance was last reset.
    Closed(Option<ResetStrategy>),
    /// Trial j of method k (its index in `config.methods`); boxed, as a trial is large.
    Done(usize, usize, Box<Result<Trial, LearnError>>),
}

/// Which trial each method runs next, shared by the workers.
struct Board<'a> {
    state: Mutex<BoardState>,
    changed: Condvar,
    /// Set by an interrupt: finish the trial under way, and bring every method to it.
    interrupt: &'a AtomicBool,
}

struct BoardState {
    /// Next trial of each method (1-based).
    next: Vec<usize>,
    /// Each method's learning state; None while a worker runs its trial, or after it failed.
    states: Vec<Option<MethodState>>,
    running: usize,
    /// No trial after this one starts (lowered when a trial fails).
    stop_after: usize,
}

impl Board<'_> {
    fn stop(&self, after: usize) {
        let mut s = self
            .state
            .lock()
            .expect("no worker panics holding the board");
        s.stop_after = s.stop_after.min(after);
        self.changed.notify_all();
    }

    /// The next (method, trial, state) to run: the method furthest behind, or None when
    /// nothing is left.
    fn take(&self) -> Option<(usize, usize, MethodState)> {
        let mut s = self
            .state
            .lock()
            .expect("no worker panics holding the board");
        loop {
            if self.interrupt.load(Ordering::SeqCst) {
                // The latest trial any method started (or finished) is the last of the run.
                let started = (0..s.next.len())
                    .map(|k| s.next[k] - usize::from(s.states[k].is_some()))
                    .max()
                    .unwrap_or(0);
                s.stop_after = s.stop_after.min(started);
            }
            let ready = (0..s.next.len())
                .filter(|&k| s.states[k].is_some() && s.next[k] <= s.stop_after)
                .min_by_key(|&k| s.next[k]);
            if let Some(k) = ready {
                let state = s.states[k].take().expect("ready");
                s.running += 1;
                return Some((k, s.next[k], state));
            }
            if s.running == 0 {
                return None;
            }
            s = self
                .changed
                .wait(s)
                .expect("no worker panics holding the board");
        }
    }

    /// Method k finished a trial: `next` is its state for the following one (None: it failed).
    fn put(&self, k: usize, j: usize, next: Option<MethodState>) {
        let mut s = self
            .state
            .lock()
            .expect("no worker panics holding the board");
        s.running -= 1;
        match next {
            Some(state) => {
                s.states[k] = Some(state);
                s.next[k] = j + 1;
            }
            // Trials after j are not needed; trial j of the other methods still runs, since
            // the first failure in method order decides what the run reports.
            None => s.stop_after = s.stop_after.min(j),
        }
        self.changed.notify_all();
    }
}

fn worker(
    index: usize,
    source: &dyn PlantSource,
    learner: &Learner,
    methods: &[Method],
    board: &Board<'_>,
    tx: mpsc::Sender<Message>,
) {
    let mut plant = match source.open() {
        Ok(p) => p,
        Err(e) => {
            let _ = tx.send(Message::OpenFailed(e));
            return;
        }
    };
    if index == 0 {
        let opened = plant
            .parameters()
            .map(|p| Message::Opened(plant.describe(), p))
            .unwrap_or_else(Message::OpenFailed);
        let failed = matches!(opened, Message::OpenFailed(_));
        let _ = tx.send(opened);
        if failed {
            board.stop(0);
            return;
        }
    }
    while let Some((k, j, state)) = board.take() {
        match learner.step(plant.as_mut(), methods[k], j, &state) {
            Ok((trial, next)) => {
                board.put(k, j, Some(next));
                let _ = tx.send(Message::Done(k, j, Box::new(Ok(trial))));
            }
            Err(e) => {
                board.put(k, j, None);
                let _ = tx.send(Message::Done(k, j, Box::new(Err(e))));
            }
        }
    }
    let _ = tx.send(Message::Closed(
        plant.describe().fmu.and_then(|identity| identity.reset),
    ));
}

/// How a run ended.
enum End {
    Completed,
    /// Before trial j (an interrupt).
    Interrupted(usize),
    Failed(String),
}

/// The records and signals of the finished trials, and the summary made from them.
struct Collected {
    methods: BTreeMap<Method, MethodTrials>,
    series: BTreeMap<(Method, usize), TrialSeries>,
    started: SystemTime,
    clock: Instant,
    /// Eq. (12) on `measured_frf`, and its warning.
    measured: Option<(MeasuredConvergence, Option<String>)>,
}

impl Collected {
    fn new(config: &Config) -> Self {
        Self {
            methods: config
                .methods
                .iter()
                .map(|&m| (m, MethodTrials::default()))
                .collect(),
            series: BTreeMap::new(),
            started: SystemTime::now(),
            clock: Instant::now(),
            measured: None,
        }
    }

    /// Adds the warnings that depend on a method's earlier trials (S-ILC's growing error).
    fn annotate(&self, trials: &mut [Trial]) {
        for t in trials {
            let rows = self
                .methods
                .get(&t.record.method)
                .map_or(&[][..], |m| &m.trials);
            t.record
                .warnings
                .extend(growth_on_reference(rows, &t.record));
        }
    }

    fn add(&mut self, trials: Vec<Trial>) {
        for Trial { record, series: s } in trials {
            self.series.insert((record.method, record.trial), s);
            self.methods
                .entry(record.method)
                .or_default()
                .trials
                .push(record);
        }
    }

    fn finish(
        self,
        config: &Config,
        learner: &Learner,
        plant: PlantInfo,
        parameters: Parameters,
        end: End,
    ) -> RunOutput {
        let (stopped, error) = match end {
            End::Completed => (None, None),
            End::Interrupted(j) => (
                Some(StopReason::Interrupted),
                Some(format!("interrupted before trial {j} (SIGINT or SIGTERM)")),
            ),
            End::Failed(e) => (Some(StopReason::Error), Some(e)),
        };
        let max_gain = learner.design().max_gain;
        let summary = Summary {
            schema_version: SCHEMA_VERSION,
            pilc_version: env!("CARGO_PKG_VERSION").to_string(),
            case: config.name.clone(),
            plant,
            started: humantime::format_rfc3339_millis(self.started).to_string(),
            duration_s: self.clock.elapsed().as_secs_f64(),
            convergence: Convergence {
                max_gain,
                n_q: config.design.n_q,
                measured: self.measured.as_ref().map(|m| m.0.clone()),
            },
            theta_parameters: run_folder::theta_parameters(),
            method_parameters: run_folder::method_parameters(config),
            theta_true: truth::theta_true_of(&parameters, config.truth.as_ref()),
            plant_parameters: parameters,
            completed: stopped.is_none(),
            stopped,
            error,
            warnings: checks::convergence_warning(max_gain)
                .into_iter()
                .chain(self.measured.and_then(|m| m.1))
                .collect(),
            signals: SignalFormat::Csv,
            methods: self.methods,
            settings: config.clone(),
        };
        RunOutput {
            summary,
            series: self.series,
        }
    }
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
