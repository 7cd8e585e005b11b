//! The run folder a run leaves: `summary.json` ([`Summary`]: settings, plant, and per trial and
//! method a [`TrialRecord`]) and `<method>/trial<jj>.csv` ([`TrialSeries`]). One set of types,
//! written by [`write_run`] and read back by [`RunFolder`]. A run is written whole through a
//! [`Staging`] folder, so a folder never holds parts of two runs.

pub mod parquet;
mod read;
mod schema;
mod staging;
mod write;

use std::path::PathBuf;

pub use read::{parse_trial_csv, CsvError, RunFolder};
pub use schema::{
    method_parameters, parameters, theta_parameters, trial_csv_path, Convergence, MethodTrials,
    Parameter, SignalFormat, StopReason, Summary, Trial, TrialRecord, TrialSeries,
    REPORT_FIGURES_DIR, REPORT_PAGE, SCHEMA_VERSION, TRIAL_CSV_HEADER,
};
pub use staging::{link_tree, Staging, WRITE_GATE};
pub use write::{
    summary_json, trial_csv, trial_signal_path, write_atomic, write_run, write_run_as,
    write_trial_csv,
};

/// Why a run folder cannot be written or read.
#[derive(Debug, thiserror::Error)]
pub enum RunFolderError {
    /// A file or folder cannot be read or written.
    #[error("cannot access {}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// `summary.json` does not parse.
    #[error("{}: not a pilc summary", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// Why it does not parse.
        #[source]
        source: serde_json::Error,
    },
    /// `summary.json` of another schema version.
    #[error(
        "{}: written by another version of pilc (schema_version {}, this pilc reads {SCHEMA_VERSION})",
        path.display(),
        found.map_or("missing".to_string(), |v| v.to_string())
    )]
    Version {
        /// The file.
        path: PathBuf,
        /// Its `schema_version`, when it has one.
        found: Option<u32>,
    },
    /// A trial CSV that is not one pilc writes.
    #[error("{}", path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        #[source]
        source: CsvError,
    },
    /// A trial Parquet file that cannot be read or written.
    #[error("{}", path.display())]
    Parquet {
        /// The file.
        path: PathBuf,
        /// The Parquet error.
        #[source]
        source: ::parquet::errors::ParquetError,
    },
    /// The folder's files contradict each other (what is missing or extra).
    #[error("{0}")]
    Inconsistent(String),
    /// The folder to write exists, and is not to be replaced.
    #[error("{} already exists: choose another folder, or replace it", .0.display())]
    Exists(PathBuf),
    /// Another process holds the folder's lock.
    #[error("another pilc run is writing {} (its lock is held)", .0.display())]
    Locked(PathBuf),
}
