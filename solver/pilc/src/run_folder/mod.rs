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
    /// The path given for a run folder has no name of its own (`.`, `..`, `/`).
    #[error("{} cannot be a run folder: name it, e.g. out/case1", path.display())]
    Unnamed {
        /// The path as given.
        path: PathBuf,
    },
    /// summary.json has results of a method its settings do not list.
    #[error("{}: method `{method}` is not in settings.methods", path.display())]
    MethodNotListed {
        /// The summary.json.
        path: PathBuf,
        /// The method's name.
        method: &'static str,
    },
    /// The trial files in the folder are not those summary.json lists.
    #[error(
        "{}: its files do not match summary.json{}{}",
        dir.display(),
        listing("; missing: ", missing),
        listing("; not in summary.json: ", extra)
    )]
    FilesMismatch {
        /// The run folder.
        dir: PathBuf,
        /// Files summary.json lists and the folder lacks, relative to it.
        missing: Vec<PathBuf>,
        /// Files in the folder summary.json does not list, relative to it.
        extra: Vec<PathBuf>,
    },
    /// The folder to write exists, and is not to be replaced.
    #[error("{} already exists: choose another folder, or replace it", .0.display())]
    Exists(PathBuf),
    /// The run folder cannot be made where it is to go.
    #[error("cannot write {}", dest.display())]
    Unwritable {
        /// The run folder, as given.
        dest: PathBuf,
        /// Why.
        #[source]
        source: Unwritable,
    },
    /// `summary.json` is not JSON at all.
    #[error("{}: not valid JSON", path.display())]
    NotJson {
        /// The file.
        path: PathBuf,
        /// Where the text stops being JSON (1-based).
        line: usize,
        /// Its column (1-based).
        column: usize,
        /// What is wrong there.
        #[source]
        source: serde_json::Error,
    },
    /// Another process holds the folder's lock.
    #[error("another pilc run is writing {} (its lock is held)", .0.display())]
    Locked(PathBuf),
}

/// Why a run folder cannot be made where it is to go.
#[derive(Debug, thiserror::Error)]
pub enum Unwritable {
    /// A file stands where a folder must be.
    #[error("{} is a file, not a folder", .0.display())]
    NotAFolder(PathBuf),
    /// The folder to hold it cannot be made.
    #[error("cannot create the folder {}", folder.display())]
    CreateFolder {
        /// The folder.
        folder: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The folder to hold it takes no new file or folder (read-only, not ours, or a file
    /// system such as /proc).
    #[error("{} takes no new files", folder.display())]
    CreateFile {
        /// The folder.
        folder: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
}

/// `label` and the comma-separated `files`, or nothing when there are none.
fn listing(label: &str, files: &[PathBuf]) -> String {
    if files.is_empty() {
        return String::new();
    }
    let names: Vec<String> = files.iter().map(|p| p.display().to_string()).collect();
    format!("{label}{}", names.join(", "))
}
