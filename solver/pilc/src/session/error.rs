//! What can go wrong with a session: its folder, its files, a step's request or its
//! measured files.

use std::path::PathBuf;

use super::{FeedforwardFileError, MeasuredError, SESSION_VERSION, STATE_FILE};
use crate::basis::BasisError;
use crate::checks::MeasuredFrfError;
use crate::config::ConfigError;
use crate::learner::LearnError;
use crate::method::Method;
use crate::reference::RefError;
use crate::run_folder::RunFolderError;

/// Why a session cannot be opened, stepped or asked.
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    /// The folder has no session state.
    #[error(
        "{} is not a pilc session: it has no {STATE_FILE} (`pilc init` makes one{})",
        dir.display(),
        if *run_folder { "; this is the folder of a `pilc run`" } else { "" }
    )]
    NotASession {
        /// The folder.
        dir: PathBuf,
        /// Whether it is a run folder instead.
        run_folder: bool,
    },
    /// The state file does not parse.
    #[error("{}: not a pilc session state", path.display())]
    State {
        /// The state file.
        path: PathBuf,
        /// Why it does not parse.
        #[source]
        source: serde_json::Error,
    },
    /// The state file is of another session version.
    #[error(
        "{}: written by another version of pilc (session_version {found}, this pilc reads {SESSION_VERSION})",
        path.display()
    )]
    Version {
        /// The state file.
        path: PathBuf,
        /// Its version.
        found: u32,
    },
    /// A file cannot be read or written.
    #[error("cannot access {}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The learner refuses the session's configuration or state.
    #[error(transparent)]
    Learn(#[from] LearnError),
    /// The session's configuration is not valid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// `measured_frf` of the configuration is not usable.
    #[error(transparent)]
    MeasuredFrf(#[from] MeasuredFrfError),
    /// The session's run folder cannot be read or written.
    #[error(transparent)]
    RunFolder(#[from] RunFolderError),
    /// The session's state file has no `session_version`.
    #[error("the session is inconsistent: {} has no session_version", path.display())]
    NoVersion {
        /// The state file.
        path: PathBuf,
    },
    /// The session's state file says trial 0 comes next (trials count from 1).
    #[error("the session is inconsistent: {} says next_trial is 0", path.display())]
    NextTrialZero {
        /// The state file.
        path: PathBuf,
    },
    /// A P-ILC method of the session has no theta in the state file.
    #[error("the session is inconsistent: {} has no theta for {method}", path.display())]
    NoTheta {
        /// The state file.
        path: PathBuf,
        /// The method's name.
        method: &'static str,
    },
    /// summary.json and the state file count a different number of learned trials.
    #[error(
        "the session is inconsistent: summary.json has {in_summary} trials of {method}, \
         {STATE_FILE} {in_state}"
    )]
    TrialCount {
        /// The method's name.
        method: &'static str,
        /// Trials summary.json holds.
        in_summary: usize,
        /// Trials the state file has learned.
        in_state: usize,
    },
    /// A feedforward file of the session is not one pilc writes.
    #[error("{}", path.display())]
    FeedforwardFile {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        #[source]
        source: FeedforwardFileError,
    },
    /// A file pilc wrote has changed since.
    #[error(
        "{}: changed since pilc wrote it (its SHA-256 differs): the learner cannot know what \
         the machine applied; restore the file",
        .0.display()
    )]
    Tampered(PathBuf),
    /// A measured file of a step is not usable.
    #[error("the measured trial {}={}", method.name(), path.display())]
    Measured {
        /// Its method.
        method: Method,
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        #[source]
        source: MeasuredError,
    },
    /// A measured file has the content of one learned before.
    #[error(
        "{}={}: this is the content of the file learned as trial {trial} of {} ({}): every \
         measured trial is learned once",
        method.name(),
        path.display(),
        earlier_method.name(),
        earlier_path.display()
    )]
    LearnedBefore {
        /// The method it is given for.
        method: Method,
        /// The file.
        path: PathBuf,
        /// The trial it was learned as.
        trial: usize,
        /// The method it was learned for.
        earlier_method: Method,
        /// The file it was learned from.
        earlier_path: PathBuf,
    },
    /// Two methods' measured files have the same content, but their feedforwards differed.
    #[error(
        "{}={} and {}={} have the same content, but the two methods applied different \
         feedforwards in trial {trial}: one file belongs to the other method",
        first.0.name(),
        first.1.display(),
        second.0.name(),
        second.1.display()
    )]
    SameContent {
        /// The first method and its file.
        first: (Method, PathBuf),
        /// The second method and its file.
        second: (Method, PathBuf),
        /// The trial.
        trial: usize,
    },
    /// A step names a method's measured file twice.
    #[error("the measured trials name {} twice", .0.name())]
    MeasuredTwice(Method),
    /// A step lacks the measured file of a method.
    #[error(
        "trial {trial} needs a measured file for every method of the session; missing: {}",
        method_names(missing)
    )]
    MeasuredMissing {
        /// The trial.
        trial: usize,
        /// The methods without a file.
        missing: Vec<Method>,
        /// The session's methods.
        methods: Vec<Method>,
    },
    /// A measured trial beyond the divergence bound.
    #[error(
        "trial {trial} ({}): the tracking error {error:.3e} m at t = {time:.3} s exceeds \
         divergence_bound = {bound:e} m: pilc does not learn from a diverged trial",
        method.name()
    )]
    Diverged {
        /// The trial.
        trial: usize,
        /// Its method.
        method: Method,
        /// |e| at the first sample beyond the bound \[m\].
        error: f64,
        /// That sample's time \[s\].
        time: f64,
        /// `divergence_bound` \[m\].
        bound: f64,
    },
    /// The reference of the next trials is neither built in nor of the session's config.
    #[error(
        "unknown reference `{name}`; name a built-in one (ref1 .. ref6) or one of the session's \
         config{defined}"
    )]
    UnknownNextReference {
        /// The name given.
        name: String,
        /// ` (a, b)`: the config's own references, or empty.
        defined: String,
    },
    /// A reference is neither built in, nor of the session's config, nor a CSV file.
    #[error(
        "unknown reference `{name}`: name a built-in one (ref1 .. ref6), one of the session's \
         config{defined}, or a CSV file `t,r`"
    )]
    UnknownReference {
        /// The name given.
        name: String,
        /// ` (a, b)`: the config's own references, or empty.
        defined: String,
    },
    /// A CSV reference whose name cannot be a file name.
    #[error(
        "reference `{0}`: a session keeps a copy of its CSV file named after it, so its name may \
         only have letters, digits, `-`, `_` and `.`"
    )]
    ReferenceName(String),
    /// A reference that cannot be sampled.
    #[error("reference {0}")]
    Reference(String, #[source] RefError),
    /// A reference without a column a basis function reads.
    #[error("reference `{0}`")]
    Basis(String, #[source] BasisError),
    /// The session does not learn the method.
    #[error(
        "the session does not learn {} (its methods: {})",
        method.name(),
        method_names(methods)
    )]
    NotLearned {
        /// The method asked for.
        method: Method,
        /// The session's methods.
        methods: Vec<Method>,
    },
    /// S-ILC has no parameters, only its next trial's feedforward.
    #[error(
        "{} learns a signal for one reference, not parameters: its feedforward for the next \
         trial is {}",
        method.name(),
        feedforward.display()
    )]
    NoParameters {
        /// The method.
        method: Method,
        /// Its next trial's feedforward file.
        feedforward: PathBuf,
    },
    /// S-ILC of a run folder has no parameters, only the signal its last trial learned.
    #[error(
        "{} learns a signal for one reference, not parameters; {} holds its signal for the \
         next trial (the feedforward of the last trial's reference)",
        method.name(),
        dir.display()
    )]
    NoParametersInRun {
        /// The method.
        method: Method,
        /// The run folder.
        dir: PathBuf,
    },
    /// A run folder without the signals of S-ILC's last trial (`signals = none`).
    #[error(
        "{} keeps no signals of {}'s last trial (it ran with signals = none), so not what it \
         learned from it",
        dir.display(),
        method.name()
    )]
    NoSignals {
        /// The method.
        method: Method,
        /// The run folder.
        dir: PathBuf,
    },
    /// S-ILC's learned signal asked for a reference on another time grid.
    #[error(
        "{}'s learned feedforward has {learned} samples at {ts} s (its trial's grid), reference \
         `{reference}` {samples}: S-ILC's signal holds for a trial of the same length only",
        method.name()
    )]
    SignalGrid {
        /// The method.
        method: Method,
        /// The reference asked for.
        reference: String,
        /// Its samples.
        samples: usize,
        /// The learned signal's samples.
        learned: usize,
        /// The sample time \[s\].
        ts: f64,
    },
}

/// `s-ilc, prop-pilc`.
fn method_names(methods: &[Method]) -> String {
    methods
        .iter()
        .map(|m| m.name())
        .collect::<Vec<_>>()
        .join(", ")
}
