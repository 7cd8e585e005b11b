//! `session.json`: what a learning session carries from one `pilc step` to the next. Written
//! by `pilc init` and by every `pilc step`, always together with the files it names, in one
//! atomic swap of the session folder.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::config::Config;
use crate::estimator::ThetaAverage;
use crate::method::Method;

/// Version of the session format (`session.json` and the files it names); a reader refuses
/// others.
pub const SESSION_VERSION: u32 = 1;

/// The state file of a session folder.
pub const STATE_FILE: &str = "session.json";

/// The learner's state between two trials of a session.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SessionState {
    /// Version of the state's format ([`SESSION_VERSION`]).
    pub session_version: u32,
    /// The pilc that wrote it.
    pub pilc_version: String,
    /// When `pilc init` made the session (RFC 3339, UTC).
    pub started: String,
    /// The configuration. Its schedule is the plan: the reference of every trial learned and
    /// of the next one (`pilc step --reference` changes it from the next trial on; past its
    /// end it goes on with its last reference). CSV references are copies in `references/`,
    /// their paths relative to the session folder.
    pub config: Config,
    /// The trial the machine runs next; its feedforward files are `trial<jj>/<method>.csv`.
    pub next_trial: usize,
    /// theta of the next trial for each P-ILC method. S-ILC's next feedforward is its file.
    pub theta_next: BTreeMap<Method, Vec<f64>>,
    /// With `estimator.average`: each P-ILC method's mean of the estimates on its reference.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub averages: BTreeMap<Method, ThetaAverage>,
    /// Hybrid P-ILC's residual of the next trial, with the reference it was learned on
    /// (applied only on that reference).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub residuals: BTreeMap<Method, Residual>,
    /// SHA-256 (hex) of every feedforward file written, by path relative to the session.
    pub feedforward_files: BTreeMap<String, String>,
    /// The measured files learned from, in order.
    pub learned: Vec<LearnedFile>,
}

/// A learned residual signal and the reference it belongs to.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Residual {
    /// The reference it was learned on.
    pub reference: String,
    /// Its N + 1 samples \[A\].
    pub f: Vec<f64>,
}

/// A measured file `pilc step` learned from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearnedFile {
    /// The trial it was (1-based).
    pub trial: usize,
    /// Its method.
    pub method: Method,
    /// The file as given (absolute).
    pub path: PathBuf,
    /// SHA-256 (hex) of its bytes: the same content is never learned twice.
    pub sha256: String,
    /// When it was learned (RFC 3339, UTC).
    pub learned_at: String,
}

impl SessionState {
    /// The trials learned so far.
    pub fn learned_trials(&self) -> usize {
        self.next_trial - 1
    }

    /// The learned file with this content, if any: `method`'s if it learned it (the same
    /// content may be every method's in a trial that applied the same feedforward to all).
    pub fn learned_with_digest(&self, sha256: &str, method: Method) -> Option<&LearnedFile> {
        let mut same = self.learned.iter().filter(|l| l.sha256 == sha256);
        let first = same.clone().next();
        same.find(|l| l.method == method).or(first)
    }
}
