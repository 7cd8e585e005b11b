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
    Parameter, StopReason, Summary, Trial, TrialRecord, TrialSeries, REPORT_FIGURES_DIR,
    REPORT_PAGE, SCHEMA_VERSION, TRIAL_CSV_HEADER,
};
pub use staging::{link_tree, Staging, WRITE_GATE};
pub use write::{
    summary_json, trial_csv, trial_signal_path, write_atomic, write_run, write_run_as,
    write_trial_csv, SignalFormat,
};

#[derive(Debug, thiserror::Error)]
pub enum RunFolderError {
    #[error("cannot access {}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: not a pilc summary", path.display())]
    Json {
        path: PathBuf,
        #[source]
        source: serde_json::Error,
    },
    #[error(
        "{}: written by another version of pilc (schema_version {}, this pilc reads {SCHEMA_VERSION})",
        path.display(),
        found.map_or("missing".to_string(), |v| v.to_string())
    )]
    Version { path: PathBuf, found: Option<u32> },
    #[error("{}", path.display())]
    Csv {
        path: PathBuf,
        #[source]
        source: CsvError,
    },
    #[error("{}", path.display())]
    Parquet {
        path: PathBuf,
        #[source]
        source: ::parquet::errors::ParquetError,
    },
    #[error("{0}")]
    Inconsistent(String),
    #[error("{} already exists: choose another --out, or pass --overwrite to replace it", .0.display())]
    Exists(PathBuf),
    #[error("another pilc run is writing {} (its lock is held)", .0.display())]
    Locked(PathBuf),
}
