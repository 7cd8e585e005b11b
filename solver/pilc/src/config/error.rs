//! What can be wrong with a config: the file, its TOML, or a value (each variant names the
//! field it is about).

use std::path::PathBuf;

use crate::estimator::EstimatorError;
use crate::method::{Method, UnknownMethod};
use crate::plant::OverridesError;
use crate::truth::TruthError;

/// Why a config cannot be read or used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// A setting of `[no-ilc]`, `[gradient-ilc]` or `[constrained-ilc]` is out of range.
    #[error(transparent)]
    Ilc(#[from] super::IlcSettingError),
    /// The file cannot be read.
    #[error("cannot read config {}", path.display())]
    Read {
        /// The config file.
        path: PathBuf,
        /// Why reading failed.
        #[source]
        source: std::io::Error,
    },
    /// The file is no valid TOML, or a key or value does not fit the config's structure.
    #[error("config {}:{line}:{column}: {message}", path.display())]
    Parse {
        /// The config file.
        path: PathBuf,
        /// 1-based line of the problem.
        line: usize,
        /// 1-based column (in characters) of the problem.
        column: usize,
        /// The TOML reader's message.
        message: String,
    },
    /// TOML text (not a file) does not parse as a config.
    #[error("config")]
    ParseText(#[source] toml::de::Error),
    /// A value of the config file `path` is not allowed (the source says which).
    #[error("config {}", path.display())]
    InFile {
        /// The config file.
        path: PathBuf,
        /// What is wrong in it.
        #[source]
        source: Box<ConfigError>,
    },
    /// A setting that must be a positive number is not.
    #[error("{field} must be a positive number, got {value}")]
    NotPositive {
        /// The setting's key, e.g. `design.ts`.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// `trial_length` is shorter than two samples of `design.ts`.
    #[error(
        "trial_length = {trial_length} s must span at least two samples of design.ts = {ts} s"
    )]
    TooFewSamples {
        /// `trial_length` \[s\].
        trial_length: f64,
        /// `design.ts` \[s\].
        ts: f64,
    },
    /// `[estimator]` does not fit a bases list.
    #[error(transparent)]
    Estimator(#[from] EstimatorError),
    /// `[plant]` has a value no plant can take.
    #[error(transparent)]
    Plant(#[from] OverridesError),
    /// `[truth]` has a value that is no physical parameter.
    #[error(transparent)]
    Truth(#[from] TruthError),
    /// `methods` lists none.
    #[error("methods is empty")]
    NoMethods,
    /// `methods` lists a method twice.
    #[error("methods lists {} twice", .0.name())]
    MethodTwice(Method),
    /// The schedule has no trials.
    #[error("the schedule has no trials")]
    NoTrials,
    /// `schedule` names a reference that does not exist.
    #[error(
        "schedule names reference `{0}`, which is neither built in (ref1..ref6) nor defined \
         under [references]"
    )]
    UndefinedReference(String),
    /// A bases list reads a user column, but a reference of the schedule is no CSV table.
    #[error(
        "[bases] {} has the user column `{column}`, but reference `{reference}` is not a CSV \
         table and has no user column: use a CSV reference with a `{column}` column (header \
         `t,r,{column}`) or drop the column from the list",
        method.name()
    )]
    ColumnWithoutCsv {
        /// The P-ILC method whose list has the column.
        method: Method,
        /// The user column.
        column: String,
        /// The reference that is no CSV table.
        reference: String,
    },
    /// There is no Case `n`.
    #[error("unknown case {0} (expected 1, 2 or 3)")]
    UnknownCase(u32),
    /// A method name that is none of the three.
    #[error(transparent)]
    UnknownMethod(#[from] UnknownMethod),
    /// A reference name that is neither built in nor defined under `[references]`.
    #[error("unknown reference `{0}`")]
    UnknownReference(String),
    /// A trial number beyond the schedule.
    #[error("the schedule has no trial {0}")]
    NoSuchTrial(usize),
}
