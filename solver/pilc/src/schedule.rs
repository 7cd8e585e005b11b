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
use std::sync::{mpsc, Condvar, Mutex};

use crate::config::{Config, Method};
use crate::error;
use crate::learner::{LearnError, Learner, MethodState};
use crate::plant::{Parameters, Plant, PlantError, PlantSource};
use crate::run_folder::{
    self, Convergence, MethodTrials, RunFolderError, SignalFormat, Summary, Trial, TrialSeries,
    SCHEMA_VERSION,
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
        self.write_as(dir, SignalFormat::Csv)
    }

    /// Writes the run folder `dir` with the signals in `format`.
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
    mut on_trial: impl FnMut(&[Trial]),
) -> Result<RunOutput, LearnError> {
    let mut learner = Learner::new(config.clone())?;
    let parameters = plant.parameters()?;
    let mut collected = Collected::new(config);
    let mut failure = None;
    while !learner.finished() {
        match learner.run_trial(plant) {
            Ok(trials) => {
                on_trial(&trials);
                collected.add(trials);
            }
            Err(e) => {
                failure = Some(error::chain(&e));
                break;
            }
        }
    }
    Ok(collected.finish(config, &learner, plant.describe(), parameters, failure))
}

/// [`run_schedule`] with the methods on up to `workers` threads, each with its own plant from
/// `source` (at most `source.max_open()` at once). Same results, bitwise, and the same calls
/// of `on_trial` (each trial's methods together, in trial order), on the calling thread.
pub fn run_parallel(
    config: &Config,
    source: &dyn PlantSource,
    workers: usize,
    mut on_trial: impl FnMut(&[Trial]),
) -> Result<RunOutput, LearnError> {
    let methods = config.methods.clone();
    let workers = workers.min(methods.len()).min(source.max_open()).max(1);
    if workers == 1 {
        config.validate()?;
        let mut plant = source.open()?;
        return run_schedule(config, plant.as_mut(), on_trial);
    }
    let learner = Learner::new(config.clone())?;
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
        let mut opened: Option<(String, Parameters)> = None;
        let mut open_error: Option<PlantError> = None;
        let mut collected = Collected::new(config);
        let mut emit = 1;
        for message in rx {
            match message {
                Message::Opened(describe, parameters) => {
                    opened = opened.or(Some((describe, parameters)))
                }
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
                let trials: Vec<Trial> = (0..methods.len())
                    .map(|k| done.remove(&(emit, k)).expect("checked"))
                    .collect();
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
        let failure = failures.first().map(|f| error::chain(&f.2));
        let (describe, parameters) = opened.expect("a worker opened its plant");
        Ok(collected.finish(config, &learner, describe, parameters, failure))
    })
}

/// What a worker tells the calling thread.
enum Message {
    /// The first plant opened: its description and parameters (as `run_schedule` records).
    Opened(String, Parameters),
    OpenFailed(PlantError),
    /// Trial j of method k (its index in `config.methods`); boxed, as a trial is large.
    Done(usize, usize, Box<Result<Trial, LearnError>>),
}

/// Which trial each method runs next, shared by the workers.
struct Board {
    state: Mutex<BoardState>,
    changed: Condvar,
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

impl Board {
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
    board: &Board,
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
}

/// The records and signals of the finished trials, and the summary made from them.
struct Collected {
    methods: BTreeMap<Method, MethodTrials>,
    series: BTreeMap<(Method, usize), TrialSeries>,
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
        plant: String,
        parameters: Parameters,
        failure: Option<String>,
    ) -> RunOutput {
        let summary = Summary {
            schema_version: SCHEMA_VERSION,
            case: config.name.clone(),
            plant,
            convergence: Convergence {
                max_gain: learner.design().max_gain,
                n_q: config.design.n_q,
            },
            theta_true: truth::theta_true(&parameters),
            plant_parameters: parameters,
            completed: failure.is_none(),
            error: failure,
            methods: self.methods,
            settings: config.clone(),
        };
        RunOutput {
            summary,
            series: self.series,
        }
    }
}
