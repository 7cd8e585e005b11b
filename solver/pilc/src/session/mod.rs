//! A learning session on disk: learning from trials that a machine runs, one `pilc step` at a
//! time, with exactly the update of `pilc run`.
//!
//! ```text
//! pilc init ──► DIR/trial01/<method>.csv  (t_s,r_m,f_A: the feedforward of trial 1)
//!               DIR/controller.json, DIR/theta.json, DIR/session.json (the learner's state)
//! machine runs trial j with trial<jj>/<method>.csv, writes t_s,x_m[,i_A,...] per method
//! pilc step DIR --measured <method>=FILE ... ──► DIR/trial<jj+1>/<method>.csv, <method>/trial<jj>.csv,
//!               summary.json (the schema of `pilc run`), theta.json, session.json, the report
//! ```
//!
//! A session folder is a run folder (`summary.json`, `<method>/trial<jj>.csv`, report) plus the
//! session files. Every `pilc step` writes the folder's next version beside it (unchanged files
//! as hard links) and swaps the two in one step ([`crate::run_folder::Staging::begin_update`]):
//! a rejected or interrupted step leaves the session as it was.

mod error;
mod export_c;
mod files;
mod learned;
mod measured;
mod state;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

pub use error::SessionError;
pub use export_c::{c_header, c_source, CExport, C_HEADER_FILE, C_SOURCE_FILE};
use files::parse_feedforward_csv;
pub use files::{
    feedforward_csv, feedforward_rel, table_csv, trial_dir_name, ContinuousPid, ControllerFile,
    FeedforwardFileError, NamedValue, ThetaFile, CONTROLLER_FILE, FEEDFORWARD_HEADER, THETA_FILE,
};
pub use learned::{Learned, LearnedIn};
use measured::sha256_hex;
pub use measured::{parse_measured, read_measured, Expected, Measured, MeasuredError};
pub use state::{LearnedFile, Residual, SessionState, SESSION_VERSION, STATE_FILE};

use crate::basis;
use crate::config::Config;
use crate::learner::{Learner, MethodState};
use crate::method::Method;
use crate::reference::{RefSignal, Reference};
use crate::run_folder::{
    self, write_atomic, Convergence, MethodTrials, RunFolder, SignalFormat, Summary, Trial,
    TrialRecord, TrialSeries, SCHEMA_VERSION,
};
use crate::{checks, plant::PlantInfo};

/// `summary.json`'s plant of a session: what measured the trials.
pub const MACHINE_PLANT: &str = "a machine: trials measured outside pilc, learned by `pilc step`";

/// Folder of a session's copies of its CSV references.
pub const REFERENCES_DIR: &str = "references";

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> SessionError + '_ {
    move |source| SessionError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn now_rfc3339() -> String {
    humantime::format_rfc3339_millis(SystemTime::now()).to_string()
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), SessionError> {
    write_atomic(path, bytes).map_err(io_err(path))
}

/// The session's configuration with its CSV references resolved against the session folder.
fn resolved(config: &Config, dir: &Path) -> Config {
    let mut c = config.clone();
    c.references = std::mem::take(&mut c.references)
        .into_iter()
        .map(|(k, r)| (k, r.with_base_dir(dir)))
        .collect();
    c
}

/// One `pilc step`: the measured file of every method and, optionally, the reference from the
/// next trial on.
#[derive(Clone, Debug, Default)]
pub struct StepRequest {
    /// The measured file of each method.
    pub measured: Vec<(Method, PathBuf)>,
    /// The reference of the next trials (None: the schedule's).
    pub reference: Option<String>,
}

/// What a step learned and wrote.
#[derive(Clone, Debug)]
pub struct StepOutcome {
    /// The rows of the trial learned, one per method, in the order of `methods`.
    pub records: Vec<TrialRecord>,
    /// The trial the machine runs next.
    pub next_trial: usize,
    /// Its reference.
    pub next_reference: String,
    /// Things to tell the user (ignored columns, a schedule extended).
    pub notes: Vec<String>,
}

/// What `pilc init` wrote.
#[derive(Clone, Debug)]
pub struct InitOutcome {
    /// eq. (12).
    pub max_gain: f64,
    /// The reference of trial 1.
    pub first_reference: String,
    /// Samples of a trial (N+1).
    pub samples: usize,
    /// What the user should know before the first trial.
    pub warnings: Vec<String>,
}

/// An open session: its state and the learner resumed from it.
pub struct Session {
    /// The session folder.
    pub dir: PathBuf,
    /// Its `session.json`.
    pub state: SessionState,
    /// `summary.json` (None before the first step).
    pub summary: Option<Summary>,
    learner: Learner,
}

impl Session {
    /// Makes a new session for `config` in `out` (an empty folder: a staging folder the caller
    /// commits): designs the controller and filters, checks eq. (12) and the current limit,
    /// copies CSV references, writes trial 1's feedforward files, `controller.json`,
    /// `theta.json` and `session.json`.
    pub fn init(config: Config, out: &Path) -> Result<InitOutcome, SessionError> {
        let learner = Learner::new(config.clone())?;
        let measured = checks::measured_frf(&config, learner.design())?;
        let mut stored = config;
        for (name, reference) in stored.references.iter_mut() {
            let Reference::Csv { path } = reference else {
                continue;
            };
            if name.is_empty()
                || !name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
                || name.starts_with('.')
            {
                return Err(SessionError::ReferenceName(name.clone()));
            }
            let rel = Path::new(REFERENCES_DIR).join(format!("{name}.csv"));
            let dest = out.join(&rel);
            std::fs::create_dir_all(out.join(REFERENCES_DIR)).map_err(io_err(out))?;
            let bytes = std::fs::read(&*path).map_err(io_err(path))?;
            write_file(&dest, &bytes)?;
            *path = rel;
        }
        let mut state = SessionState {
            session_version: SESSION_VERSION,
            pilc_version: env!("CARGO_PKG_VERSION").to_string(),
            started: now_rfc3339(),
            config: stored,
            next_trial: 1,
            theta_next: BTreeMap::new(),
            averages: BTreeMap::new(),
            residuals: BTreeMap::new(),
            feedforward_files: BTreeMap::new(),
            learned: Vec::new(),
        };
        write_file(
            &out.join(CONTROLLER_FILE),
            files::json_text(&ControllerFile::of(learner.design())).as_bytes(),
        )?;
        let first_reference = write_next(&learner, &mut state, out)?;
        let max_gain = learner.design().max_gain;
        Ok(InitOutcome {
            max_gain,
            first_reference,
            samples: learner.config().n_samples() + 1,
            warnings: checks::convergence_warning(max_gain)
                .into_iter()
                .chain(measured.and_then(|m| m.1))
                .collect(),
        })
    }

    /// Opens the session in `dir`: reads its state, checks the next trial's feedforward files
    /// against their digests, and resumes the learner where the last step left it.
    pub fn open(dir: &Path) -> Result<Self, SessionError> {
        let dir = std::path::absolute(dir).map_err(io_err(dir))?;
        let path = dir.join(STATE_FILE);
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(SessionError::NotASession {
                    run_folder: dir.join("summary.json").is_file(),
                    dir,
                });
            }
            Err(source) => return Err(SessionError::Io { path, source }),
        };
        #[derive(serde::Deserialize)]
        struct Version {
            session_version: Option<u32>,
        }
        match serde_json::from_str::<Version>(&text).map(|v| v.session_version) {
            Ok(Some(SESSION_VERSION)) => {}
            Ok(Some(found)) => return Err(SessionError::Version { path, found }),
            Ok(None) => {
                return Err(SessionError::NoVersion { path });
            }
            Err(source) => return Err(SessionError::State { path, source }),
        }
        let state: SessionState =
            serde_json::from_str(&text).map_err(|source| SessionError::State {
                path: path.clone(),
                source,
            })?;
        if state.next_trial == 0 {
            return Err(SessionError::NextTrialZero { path });
        }
        let mut learner = Learner::new(resolved(&state.config, &dir))?;
        let mut states = BTreeMap::new();
        for &m in &state.config.methods {
            let rel = feedforward_rel(state.next_trial, m);
            let file = dir.join(&rel);
            let bytes = std::fs::read(&file).map_err(io_err(&file))?;
            let key = rel.to_string_lossy().into_owned();
            if state.feedforward_files.get(&key).map(String::as_str) != Some(&sha256_hex(&bytes)) {
                return Err(SessionError::Tampered(file));
            }
            let s = match state.config.bases.of(m) {
                None => MethodState {
                    f_next: parse_feedforward_csv(&bytes).map_err(|source| {
                        SessionError::FeedforwardFile {
                            path: file.clone(),
                            source,
                        }
                    })?,
                    theta_next: Vec::new(),
                    average: None,
                    residual_reference: None,
                },
                Some(_) => MethodState {
                    theta_next: state.theta_next.get(&m).cloned().ok_or_else(|| {
                        SessionError::NoTheta {
                            path: path.clone(),
                            method: m.name(),
                        }
                    })?,
                    average: state.averages.get(&m).cloned(),
                    f_next: state.residuals.get(&m).map_or(Vec::new(), |r| r.f.clone()),
                    residual_reference: state.residuals.get(&m).map(|r| r.reference.clone()),
                },
            };
            states.insert(m, s);
        }
        learner.resume(state.next_trial, states)?;
        let summary = if state.next_trial > 1 {
            let summary = RunFolder::open(&dir)?.summary;
            for &m in &state.config.methods {
                if summary.trials(m).len() != state.learned_trials() {
                    return Err(SessionError::TrialCount {
                        method: m.name(),
                        in_summary: summary.trials(m).len(),
                        in_state: state.learned_trials(),
                    });
                }
            }
            Some(summary)
        } else {
            None
        };
        Ok(Self {
            dir,
            state,
            summary,
            learner,
        })
    }

    /// The configuration, its CSV references resolved.
    /// The session's configuration, its references resolved against the folder.
    pub fn config(&self) -> &Config {
        self.learner.config()
    }

    /// The controller and learning filters of the session.
    pub fn design(&self) -> &crate::design::Design {
        self.learner.design()
    }

    /// The theta a P-ILC method applies in the next trial (estimated from the last one).
    pub fn theta(&self, method: Method) -> Result<&[f64], SessionError> {
        self.check_method(method)?;
        if self.config().bases.of(method).is_none() {
            return Err(SessionError::NoParameters {
                method,
                feedforward: self
                    .dir
                    .join(feedforward_rel(self.state.next_trial, method)),
            });
        }
        Ok(&self.state.theta_next[&method])
    }

    fn check_method(&self, method: Method) -> Result<(), SessionError> {
        if self.state.config.methods.contains(&method) {
            Ok(())
        } else {
            Err(SessionError::NotLearned {
                method,
                methods: self.state.config.methods.clone(),
            })
        }
    }

    /// A reference by name (built in or of the session's config) or, for a path to a CSV file
    /// (`t,r`), that table.
    pub fn reference(&self, arg: &str) -> Result<(String, Reference), SessionError> {
        learned::reference_arg(self.config(), arg)
    }

    /// The feedforward of a P-ILC method for `reference` with the theta of its next trial:
    /// the reference sampled at Ts over the session's trial length (a CSV table: over its own
    /// span) and `f = Psi(r) theta`.
    pub fn feedforward_for(
        &self,
        method: Method,
        name: &str,
        reference: &Reference,
    ) -> Result<(RefSignal, Vec<f64>), SessionError> {
        let theta = self.theta(method)?;
        let basis = self
            .config()
            .bases
            .of(method)
            .expect("theta() refuses S-ILC");
        let sig = learned::sample(self.config(), name, reference)?;
        let cols = basis
            .columns(&sig, self.config().x_mu)
            .map_err(|e| SessionError::Basis(name.to_string(), e))?;
        let f = basis::feedforward(&cols, theta);
        Ok((sig, f))
    }

    /// Learns from the measured trial of every method and writes the session's next version
    /// into `out` (an empty staging folder the caller commits in place of the session):
    /// unchanged files linked, the trial's run-folder CSVs, the next trial's feedforward
    /// files, `summary.json`, `theta.json` and `session.json`. Everything is checked before
    /// anything is learned; on any error `out` is to be dropped and the session is unchanged.
    /// The report is the caller's (it reads `out`).
    pub fn step(&self, request: &StepRequest, out: &Path) -> Result<StepOutcome, SessionError> {
        let j = self.state.next_trial;
        let methods = self.state.config.methods.clone();
        self.check_request(request)?;
        // The plan: trial j keeps its reference; from j + 1 on --reference, or the schedule,
        // or past its end the last reference.
        let mut config = self.state.config.clone();
        if let Some(name) = &request.reference {
            if config.reference(name).is_none() {
                return Err(SessionError::UnknownNextReference {
                    name: name.clone(),
                    defined: defined_names(&config),
                });
            }
            let total = config.total_trials().max(j + 1);
            config.set_total_trials(j);
            config.schedule.push(crate::config::Phase {
                reference: name.clone(),
                trials: total - j,
            });
        }
        let mut notes = Vec::new();
        if config.total_trials() < j + 1 {
            config.set_total_trials(j + 1);
            notes.push(format!(
                "trial {j} was the schedule's last; trial {} goes on with {}",
                j + 1,
                config.reference_of_trial(j + 1).map_or("?", |(n, _)| n)
            ));
        }
        let mut learner = Learner::new(resolved(&config, &self.dir))?;
        let states = methods
            .iter()
            .map(|&m| {
                let s = self
                    .learner
                    .method_state(m)
                    .expect("every method has a state");
                (m, s.clone())
            })
            .collect();
        learner.resume(j, states)?;

        // Read and check every measured file before learning anything.
        let mut inputs = Vec::new();
        for (method, path) in &request.measured {
            let (ref_name, f) = learner.feedforward(*method)?;
            let r = learner
                .reference_signal(&ref_name)
                .expect("the learner sampled its plan")
                .r
                .clone();
            let exp = Expected {
                trial: j,
                method: *method,
                ts: config.design.ts,
                r: &r,
                f: &f,
            };
            let m = read_measured(path, &exp).map_err(|source| SessionError::Measured {
                method: *method,
                path: path.clone(),
                source,
            })?;
            if let Some(old) = self.state.learned_with_digest(&m.sha256, *method) {
                return Err(SessionError::LearnedBefore {
                    method: *method,
                    path: path.clone(),
                    trial: old.trial,
                    earlier_method: old.method,
                    earlier_path: old.path.clone(),
                });
            }
            if !m.ignored.is_empty() {
                notes.push(format!(
                    "{}: columns not read: {}",
                    path.display(),
                    m.ignored.join(", ")
                ));
            }
            inputs.push((*method, r, f, m));
        }
        for (a, b) in pairs(&inputs) {
            if a.3.sha256 == b.3.sha256 && a.2 != b.2 {
                return Err(SessionError::SameContent {
                    first: (a.0, a.3.path.clone()),
                    second: (b.0, b.3.path.clone()),
                    trial: j,
                });
            }
        }

        // Learn, in the order of the session's methods.
        inputs.sort_by_key(|(m, ..)| methods.iter().position(|x| x == m));
        let mut trials = Vec::new();
        for (method, r, f, m) in &inputs {
            let series = measured_series(&learner, j, *method, r, f, m)?;
            let mut trial = learner.learn_from(*method, series)?;
            let rows = self.summary.as_ref().map_or(&[][..], |s| s.trials(*method));
            trial
                .record
                .warnings
                .extend(crate::schedule::growth_on_reference(rows, &trial.record));
            trials.push(trial);
        }
        learner.end_trial();

        let mut state = self.state.clone();
        state.config = config;
        let learned_at = now_rfc3339();
        for (method, _, _, m) in &inputs {
            state.learned.push(LearnedFile {
                trial: j,
                method: *method,
                path: m.path.clone(),
                sha256: m.sha256.clone(),
                learned_at: learned_at.clone(),
            });
        }
        let summary = self.next_summary(&learner, &state, j, &trials);
        self.write_step(out, &summary, &trials)?;
        let next_reference = write_next(&learner, &mut state, out)?;
        Ok(StepOutcome {
            records: trials.into_iter().map(|t| t.record).collect(),
            next_trial: j + 1,
            next_reference,
            notes,
        })
    }

    fn check_request(&self, request: &StepRequest) -> Result<(), SessionError> {
        let methods = &self.state.config.methods;
        for (k, (m, _)) in request.measured.iter().enumerate() {
            self.check_method(*m)?;
            if request.measured[..k].iter().any(|(x, _)| x == m) {
                return Err(SessionError::MeasuredTwice(*m));
            }
        }
        let missing: Vec<Method> = methods
            .iter()
            .copied()
            .filter(|m| !request.measured.iter().any(|(x, _)| x == m))
            .collect();
        if !missing.is_empty() {
            return Err(SessionError::MeasuredMissing {
                trial: self.state.next_trial,
                missing,
                methods: methods.clone(),
            });
        }
        Ok(())
    }

    /// `summary.json` after this step: the rows so far and those of `trials`, the settings'
    /// schedule the `learned` trials.
    fn next_summary(
        &self,
        learner: &Learner,
        state: &SessionState,
        learned: usize,
        trials: &[Trial],
    ) -> Summary {
        let mut methods: BTreeMap<Method, MethodTrials> = self
            .summary
            .as_ref()
            .map(|s| s.methods.clone())
            .unwrap_or_default();
        for t in trials {
            methods
                .entry(t.record.method)
                .or_default()
                .trials
                .push(t.record.clone());
        }
        let mut settings = resolved(&state.config, &self.dir);
        settings.set_total_trials(learned);
        let started = humantime::parse_rfc3339(&state.started).unwrap_or(SystemTime::now());
        let max_gain = learner.design().max_gain;
        Summary {
            schema_version: SCHEMA_VERSION,
            pilc_version: env!("CARGO_PKG_VERSION").to_string(),
            case: state.config.name.clone(),
            plant: PlantInfo {
                description: MACHINE_PLANT.into(),
                fmu: None,
                units: BTreeMap::new(),
            },
            started: state.started.clone(),
            duration_s: SystemTime::now()
                .duration_since(started)
                .map_or(0.0, |d| d.as_secs_f64()),
            convergence: Convergence {
                max_gain,
                n_q: state.config.design.n_q,
                // `pilc init` checks measured_frf before the first trial (the session's
                // summary describes the learning, not the plant).
                measured: None,
            },
            theta_parameters: run_folder::theta_parameters(),
            method_parameters: run_folder::method_parameters(&state.config),
            theta_true: None,
            plant_parameters: BTreeMap::new(),
            completed: true,
            stopped: None,
            error: None,
            warnings: checks::convergence_warning(max_gain).into_iter().collect(),
            // A session keeps its trials as CSV (what `pilc step` links from version to version).
            signals: SignalFormat::Csv,
            methods,
            settings,
        }
    }

    /// Writes into `out` what stays (linked) and the run-folder part of this step: each
    /// trial's CSV under the name the new summary gives it, and `summary.json`.
    fn write_step(
        &self,
        out: &Path,
        summary: &Summary,
        trials: &[Trial],
    ) -> Result<(), SessionError> {
        let run_dirs: Vec<PathBuf> = Method::ALL
            .iter()
            .map(|m| self.dir.join(m.name()))
            .collect();
        let regenerated = [
            self.dir.join(run_folder::REPORT_PAGE),
            self.dir.join(run_folder::REPORT_FIGURES_DIR),
            self.dir.join("summary.json"),
            self.dir.join(STATE_FILE),
            self.dir.join(THETA_FILE),
        ];
        run_folder::link_tree(&self.dir, out, &|p: &Path| {
            run_dirs.iter().any(|d| d == p) || regenerated.iter().any(|d| d == p)
        })?;
        // Earlier trials' CSVs, renamed if the new summary pads trial numbers wider.
        if let Some(old) = &self.summary {
            for (&m, rows) in &old.methods {
                for row in &rows.trials {
                    let from = old.trial_csv_path(&self.dir, m, row.trial);
                    let to = summary.trial_csv_path(out, m, row.trial);
                    std::fs::create_dir_all(to.parent().expect("in a method folder"))
                        .map_err(io_err(&to))?;
                    if std::fs::hard_link(&from, &to).is_err() {
                        std::fs::copy(&from, &to).map_err(io_err(&to))?;
                    }
                }
            }
        }
        run_folder::write_run(
            out,
            summary,
            trials
                .iter()
                .map(|t| (&t.record.method, t.record.trial, &t.series)),
        )?;
        Ok(())
    }
}

/// Writes the next trial's feedforward files, `theta.json` and `session.json` into `out`, and
/// records the files' digests in `state`. Returns the next trial's reference.
fn write_next(
    learner: &Learner,
    state: &mut SessionState,
    out: &Path,
) -> Result<String, SessionError> {
    let j = learner.next_trial();
    state.next_trial = j;
    let ts = learner.config().design.ts;
    let mut reference = String::new();
    for &m in &learner.config().methods {
        let (name, f) = learner.feedforward(m)?;
        let r = &learner
            .reference_signal(&name)
            .expect("the learner sampled its plan")
            .r;
        let bytes = feedforward_csv(ts, r, &f);
        let rel = feedforward_rel(j, m);
        write_file(&out.join(&rel), &bytes)?;
        state
            .feedforward_files
            .insert(rel.to_string_lossy().into_owned(), sha256_hex(&bytes));
        if let Some(s) = learner
            .method_state(m)
            .filter(|_| learner.basis_of(m).is_some())
        {
            state.theta_next.insert(m, s.theta_next.clone());
            match &s.average {
                Some(a) => state.averages.insert(m, a.clone()),
                None => state.averages.remove(&m),
            };
            match &s.residual_reference {
                Some(reference) => state.residuals.insert(
                    m,
                    state::Residual {
                        reference: reference.clone(),
                        f: s.f_next.clone(),
                    },
                ),
                None => state.residuals.remove(&m),
            };
        }
        reference = name;
    }
    let theta = ThetaFile::new(
        j,
        learner.config().x_mu,
        &learner.config().bases,
        &state.theta_next,
    );
    write_file(&out.join(THETA_FILE), files::json_text(&theta).as_bytes())?;
    write_file(&out.join(STATE_FILE), files::json_text(state).as_bytes())?;
    Ok(reference)
}

/// The signals of a measured trial as the learner takes them: the grid, the reference and the
/// feedforward applied, the measured position and error; the current as measured or, without
/// `i_A`, as the controller of `controller.json` commanded it; the friction torque as measured
/// or NaN. A trial beyond the divergence bound is refused, as `pilc run` stops at it.
fn measured_series(
    learner: &Learner,
    trial: usize,
    method: Method,
    r: &[f64],
    f: &[f64],
    m: &Measured,
) -> Result<TrialSeries, SessionError> {
    let design = learner.design();
    let ts = design.settings.ts;
    let e: Vec<f64> = r.iter().zip(&m.x).map(|(r, x)| r - x).collect();
    let bound = learner.config().divergence_bound;
    if let Some((k, e_k)) = e.iter().enumerate().find(|(_, e)| e.abs() > bound) {
        return Err(SessionError::Diverged {
            trial,
            method,
            error: e_k.abs(),
            time: k as f64 * ts,
            bound,
        });
    }
    let i = match &m.i {
        Some(i) => i.clone(),
        None => {
            let mut c = design.controller_state();
            e.iter().zip(f).map(|(e, f)| c.step(*e) + f).collect()
        }
    };
    Ok(TrialSeries {
        t: (0..r.len()).map(|k| k as f64 * ts).collect(),
        r: r.to_vec(),
        x: m.x.clone(),
        e,
        f: f.to_vec(),
        i,
        t_f: m.t_f.clone().unwrap_or_else(|| vec![f64::NAN; r.len()]),
        compensation: None,
    })
}

fn pairs<T>(v: &[T]) -> impl Iterator<Item = (&T, &T)> {
    v.iter()
        .enumerate()
        .flat_map(move |(k, a)| v[k + 1..].iter().map(move |b| (a, b)))
}

fn defined_names(config: &Config) -> String {
    if config.references.is_empty() {
        String::new()
    } else {
        format!(
            " ({})",
            config
                .references
                .keys()
                .cloned()
                .collect::<Vec<_>>()
                .join(", ")
        )
    }
}
