//! What a folder has learned, to deploy it (`pilc feedforward`, `pilc export`): a session's
//! state for its next trial, or a `pilc run` folder's methods after their last trial, as its
//! `summary.json` (P-ILC's theta) and the last trial's signals (S-ILC's next feedforward,
//! `Q(f + L e)`) have them.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::state::Residual;
use super::{feedforward_rel, Session, SessionError};
use crate::basis;
use crate::config::Config;
use crate::design::Design;
use crate::learner::{LearnError, Learner, MethodState};
use crate::method::Method;
use crate::reference::{RefSignal, Reference, TIME_TOL};
use crate::run_folder::RunFolder;

/// Which kind of folder it was learned in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LearnedIn {
    /// A learning session (`pilc init`, `pilc step`).
    Session,
    /// The folder of a `pilc run`.
    Run,
}

/// What a method carries into the next trial.
#[derive(Clone, Debug)]
enum Next {
    /// P-ILC's theta.
    Theta(Vec<f64>),
    /// S-ILC's signal, on the trial's time grid.
    Signal(Vec<f64>),
    /// S-ILC of a session: its next trial's feedforward file.
    SignalFile(PathBuf),
    /// S-ILC of a run folder that kept no signals of its last trial.
    NoSignals,
    /// Hybrid P-ILC: theta, and its residual with the reference it was learned on (the
    /// feedforward there is Psi(r) theta plus the residual; elsewhere Psi(r) theta alone).
    Hybrid(Vec<f64>, Option<Residual>),
}

/// What a session or a run folder has learned, method by method.
#[derive(Clone, Debug)]
pub struct Learned {
    /// The folder (absolute).
    pub dir: PathBuf,
    /// What kind of folder it is.
    pub kind: LearnedIn,
    config: Config,
    design: Design,
    next: BTreeMap<Method, Next>,
    trials: BTreeMap<Method, usize>,
    next_reference: String,
}

impl Learned {
    /// Opens the session or the run folder in `dir`.
    pub fn open(dir: &Path) -> Result<Self, SessionError> {
        match Session::open(dir) {
            Ok(session) => Ok(Self::of_session(&session)),
            Err(SessionError::NotASession {
                dir,
                run_folder: true,
            }) => Self::of_run(&dir),
            Err(e) => Err(e),
        }
    }

    fn of_session(s: &Session) -> Self {
        let next = s
            .state
            .config
            .methods
            .iter()
            .map(|&m| {
                let next = match s.state.theta_next.get(&m) {
                    Some(theta) if m == Method::HybridPilc => {
                        Next::Hybrid(theta.clone(), s.state.residuals.get(&m).cloned())
                    }
                    Some(theta) if s.config().bases.of(m).is_some() => Next::Theta(theta.clone()),
                    _ => Next::SignalFile(s.dir.join(feedforward_rel(s.state.next_trial, m))),
                };
                (m, next)
            })
            .collect();
        let learned = s.state.learned_trials();
        Self {
            dir: s.dir.clone(),
            kind: LearnedIn::Session,
            config: s.config().clone(),
            design: s.design().clone(),
            next,
            trials: s
                .state
                .config
                .methods
                .iter()
                .map(|&m| (m, learned))
                .collect(),
            next_reference: next_reference(s.config(), s.state.next_trial, None),
        }
    }

    fn of_run(dir: &Path) -> Result<Self, SessionError> {
        let folder = RunFolder::open(dir)?;
        let summary = &folder.summary;
        let config = summary.settings.clone();
        let design = Design::new(&config.nominal, &config.design).map_err(LearnError::from)?;
        let mut next = BTreeMap::new();
        let mut trials = BTreeMap::new();
        let mut last_reference = None;
        for (m, rows) in summary.method_trials() {
            let Some(last) = rows.last() else {
                continue;
            };
            trials.insert(m, last.trial);
            last_reference = Some(last.reference.clone());
            let n = match (m, &last.theta_next) {
                (Method::SIlc, _) => match folder.load_series(m, last.trial)? {
                    Some(s) => Next::Signal(design.q_of_f_plus_l_e(&s.f, &s.e)),
                    None => Next::NoSignals,
                },
                (Method::ConvPilc | Method::PropPilc, Some(theta)) => Next::Theta(theta.clone()),
                // The others learn their next state from the last trial's signals by their own
                // update: the learner learns that trial again.
                _ => match folder.load_series(m, last.trial)? {
                    Some(s) => {
                        let previous = rows.len().checked_sub(2).map(|k| &rows[k]);
                        replay_last_trial(&config, m, last, previous, s)?
                    }
                    None => Next::NoSignals,
                },
            };
            next.insert(m, n);
        }
        let done = summary.trials_done();
        Ok(Self {
            dir: folder.dir.clone(),
            kind: LearnedIn::Run,
            next_reference: next_reference(&config, done + 1, last_reference),
            config,
            design,
            next,
            trials,
        })
    }

    /// The configuration it learned with (a session's CSV references resolved).
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The controller and learning filters.
    pub fn design(&self) -> &Design {
        &self.design
    }

    /// How many trials `method` has learned from.
    pub fn learned_trials(&self, method: Method) -> usize {
        self.trials.get(&method).copied().unwrap_or(0)
    }

    /// The reference of the next trial: the schedule's, or past its end its last one.
    pub fn next_reference(&self) -> &str {
        &self.next_reference
    }

    /// `session DIR` or `run folder DIR`.
    pub fn describe(&self) -> String {
        let kind = match self.kind {
            LearnedIn::Session => "session",
            LearnedIn::Run => "run folder",
        };
        format!("{kind} {}", self.dir.display())
    }

    fn next_of(&self, method: Method) -> Result<&Next, SessionError> {
        self.next
            .get(&method)
            .ok_or_else(|| SessionError::NotLearned {
                method,
                methods: self.next.keys().copied().collect(),
            })
    }

    /// The theta a P-ILC method applies next (estimated from the last trial).
    pub fn theta(&self, method: Method) -> Result<&[f64], SessionError> {
        match self.next_of(method)? {
            Next::Theta(theta) | Next::Hybrid(theta, _) => Ok(theta),
            Next::SignalFile(file) => Err(SessionError::NoParameters {
                method,
                feedforward: file.clone(),
            }),
            Next::Signal(_) | Next::NoSignals => Err(SessionError::NoParametersInRun {
                method,
                dir: self.dir.clone(),
            }),
        }
    }

    /// A reference by name (built in or of the configuration) or, for a path to a CSV file
    /// (`t,r`), that table.
    pub fn reference(&self, arg: &str) -> Result<(String, Reference), SessionError> {
        reference_arg(&self.config, arg)
    }

    /// The feedforward of `method` for `reference`: P-ILC's `Psi(r) theta` with the theta
    /// of its next trial, the reference sampled at Ts over the trial length (a CSV table: over
    /// its own span); S-ILC's learned signal (from a run folder's last trial), which holds
    /// for a reference on the trial's own time grid only.
    pub fn feedforward_for(
        &self,
        method: Method,
        name: &str,
        reference: &Reference,
    ) -> Result<(RefSignal, Vec<f64>), SessionError> {
        let ts = self.config.design.ts;
        match self.next_of(method)? {
            Next::Theta(theta) => {
                let set = self.config.bases.of(method).expect("theta is P-ILC's");
                let sig = sample(&self.config, name, reference)?;
                let cols = set
                    .columns(&sig, self.config.x_mu)
                    .map_err(|e| SessionError::Basis(name.to_string(), e))?;
                let f = basis::feedforward(&cols, theta);
                Ok((sig, f))
            }
            Next::Hybrid(theta, residual) => {
                let set = self
                    .config
                    .bases
                    .of(method)
                    .expect("hybrid P-ILC has a basis");
                let sig = sample(&self.config, name, reference)?;
                let cols = set
                    .columns(&sig, self.config.x_mu)
                    .map_err(|e| SessionError::Basis(name.to_string(), e))?;
                let mut f = basis::feedforward(&cols, theta);
                // As the learner composes it: the residual only on the reference it belongs to.
                if let Some(r) = residual.as_ref().filter(|r| r.reference == name) {
                    if r.f.len() == f.len() {
                        f.iter_mut().zip(&r.f).for_each(|(f, r)| *f += r);
                    }
                }
                Ok((sig, f))
            }
            Next::Signal(f) => {
                let sig = sample(&self.config, name, reference)?;
                if sig.len() != f.len() {
                    return Err(SessionError::SignalGrid {
                        method,
                        reference: name.to_string(),
                        samples: sig.len(),
                        learned: f.len(),
                        ts,
                    });
                }
                Ok((sig, f.clone()))
            }
            Next::SignalFile(file) => Err(SessionError::NoParameters {
                method,
                feedforward: file.clone(),
            }),
            Next::NoSignals => Err(SessionError::NoSignals {
                method,
                dir: self.dir.clone(),
            }),
        }
    }
}

/// What `method` carries out of a run's `last` trial (its signals `series`; `previous` the row
/// of the trial before): the learner is put where it stood before that trial and learns it
/// again, so the result is bitwise what the run would have applied next.
fn replay_last_trial(
    config: &Config,
    method: Method,
    last: &crate::run_folder::TrialRecord,
    previous: Option<&crate::run_folder::TrialRecord>,
    series: crate::run_folder::TrialSeries,
) -> Result<Next, SessionError> {
    let mut alone = config.clone();
    alone.methods = vec![method];
    let mut learner = Learner::new(alone)?;
    let state = match method {
        Method::HybridPilc => {
            // Its residual entered the last trial iff the trial before it, from trial 2 on,
            // was on the same reference (only whether it did matters to the update).
            let residual = previous
                .filter(|p| p.trial >= 2 && p.reference == last.reference)
                .map(|_| last.reference.clone());
            MethodState {
                f_next: match residual {
                    Some(_) => vec![0.0; series.f.len()],
                    None => Vec::new(),
                },
                theta_next: last.theta_applied.clone().unwrap_or_default(),
                average: None,
                residual_reference: residual,
            }
        }
        _ => MethodState {
            f_next: series.f.clone(),
            theta_next: Vec::new(),
            average: None,
            residual_reference: None,
        },
    };
    learner.resume(last.trial, BTreeMap::from([(method, state)]))?;
    learner.learn_from(method, series)?;
    let next = learner
        .method_state(method)
        .cloned()
        .ok_or(LearnError::NotConfigured(method))?;
    Ok(match method {
        Method::HybridPilc => Next::Hybrid(
            next.theta_next,
            next.residual_reference.map(|reference| Residual {
                reference,
                f: next.f_next,
            }),
        ),
        _ => Next::Signal(next.f_next),
    })
}

/// The reference of trial `j` of `config`, or past the schedule's end `last` (a run's last
/// trial's) or the schedule's last.
fn next_reference(config: &Config, j: usize, last: Option<String>) -> String {
    config
        .reference_of_trial(j)
        .map(|(n, _)| n.to_string())
        .or(last)
        .or_else(|| config.schedule.last().map(|p| p.reference.clone()))
        .unwrap_or_default()
}

/// A reference by name of `config` (or built in), or a CSV file `t,r` by its path.
pub(super) fn reference_arg(
    config: &Config,
    arg: &str,
) -> Result<(String, Reference), SessionError> {
    let path = Path::new(arg);
    if arg.ends_with(".csv") || path.is_file() {
        let abs = std::path::absolute(path).map_err(|source| SessionError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        return Ok((arg.to_string(), Reference::Csv { path: abs }));
    }
    config
        .reference(arg)
        .map(|r| (arg.to_string(), r))
        .ok_or_else(|| SessionError::UnknownReference {
            name: arg.to_string(),
            defined: super::defined_names(config),
        })
}

/// `reference` sampled at Ts over the trial length of `config` (a CSV table: over its own
/// span).
pub(super) fn sample(
    config: &Config,
    name: &str,
    reference: &Reference,
) -> Result<RefSignal, SessionError> {
    let ts = config.design.ts;
    let n = match reference
        .table_end()
        .map_err(|e| SessionError::Reference(name.to_string(), e))?
    {
        Some(t_end) => ((t_end + TIME_TOL) / ts).floor() as usize,
        None => config.n_samples(),
    };
    reference
        .sample(ts, n)
        .map_err(|e| SessionError::Reference(name.to_string(), e))
}
