//! The types of a run folder, serialised by the writer and deserialised by the reader: one
//! schema, so the two cannot drift apart.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::config::Config;
use crate::design::MeasuredConvergence;
use crate::lsq::Estimate;
use crate::method::Method;
use crate::plant::PlantInfo;

/// How a run's signals are written (`pilc run --signals`); `summary.json` says which.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum SignalFormat {
    /// `<method>/trial<j>.csv` (see `run_folder::trial_csv`).
    #[default]
    Csv,
    /// `<method>/trial<j>.parquet`, the same columns (see `run_folder::parquet`).
    Parquet,
    /// No signal files: `summary.json` only.
    None,
}

/// Version of the run-folder format (`summary.json` and the trial CSVs). Raise it when a field
/// changes meaning or goes; a reader refuses other versions.
pub const SCHEMA_VERSION: u32 = 1;

/// Columns of a trial CSV, in order, each named with its unit: time \[s\], reference \[m\],
/// position \[m\], error r - x \[m\], feedforward \[A\], current \[A\], plant friction [N m],
/// friction compensation theta_3 b_rf \[A\] (empty where the method has none).
pub const TRIAL_CSV_HEADER: [&str; 8] =
    ["t_s", "r_m", "x_m", "e_m", "f_A", "i_A", "T_f_Nm", "comp_A"];

/// The report's page in a run folder (written by `pilc-report`).
pub const REPORT_PAGE: &str = "report.html";
/// The report's figure folder in a run folder (`pilc_report::FIGURES_DIR`).
pub const REPORT_FIGURES_DIR: &str = "figures";

/// A component of theta: its name and unit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Parameter {
    /// Its name, e.g. `J/(R K_T)`.
    pub name: String,
    /// Its unit, e.g. `A s^2/m`.
    pub unit: String,
}

/// The names and units of the physical theta, [J/(R K_T), D/(R K_T), T_c/K_T]
/// (`Summary::theta_parameters`): those of the proposed basis (eq. 19).
pub fn theta_parameters() -> Vec<Parameter> {
    parameters(&crate::basis::BasisSet::proposed())
}

/// The names and units of theta's components for a bases list, in its order.
pub fn parameters(set: &crate::basis::BasisSet) -> Vec<Parameter> {
    set.parameter_names()
        .into_iter()
        .zip(set.parameter_units())
        .map(|(name, unit)| Parameter { name, unit })
        .collect()
}

/// `Summary::method_parameters` of a run with `config`: each P-ILC method's theta components.
pub fn method_parameters(config: &Config) -> BTreeMap<Method, Vec<Parameter>> {
    config
        .methods
        .iter()
        .filter_map(|&m| config.bases.of(m).map(|set| (m, parameters(set))))
        .collect()
}

/// Why a run ended before its schedule did, or was interrupted after its last trial.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum StopReason {
    /// SIGINT or SIGTERM: the finished trials are kept (every trial, when the signal came
    /// after the last one, while the results were written: `completed` is then true).
    Interrupted,
    /// A trial failed; `error` says how.
    Error,
}

/// eq. (12) as the run's design computed it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Convergence {
    /// max_w |Q(1 - S_n P_n L)|.
    pub max_gain: f64,
    /// N_Q of the Q filter.
    pub n_q: usize,
    /// Eq. (12) on the frequency response of `measured_frf`, when the run has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measured: Option<MeasuredConvergence>,
}

/// One trial of one method: a row of `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TrialRecord {
    /// The trial (1-based).
    pub trial: usize,
    /// The method.
    pub method: Method,
    /// The reference's name.
    pub reference: String,
    /// RMS of e over all N+1 samples \[m\].
    pub rms_m: f64,
    /// max |e| \[m\].
    pub max_m: f64,
    /// theta applied in this trial (P-ILC only).
    pub theta_applied: Option<Vec<f64>>,
    /// theta estimated from this trial, applied in the next (P-ILC only; with
    /// `estimator.average`, the mean of the estimates on this reference, while `estimate`
    /// holds this trial's own).
    pub theta_next: Option<Vec<f64>>,
    /// 2-norm condition number of S_n P_n Psi with unit-norm columns (P-ILC only).
    pub cond: Option<f64>,
    /// Full diagnostics of the estimate (P-ILC only).
    pub estimate: Option<Estimate>,
    /// Parameters of this trial's estimate that cannot be trusted, and why.
    #[serde(default)]
    pub warnings: Vec<String>,
}

/// The signals of one trial, N+1 samples each: a trial CSV.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrialSeries {
    /// Time \[s\].
    pub t: Vec<f64>,
    /// Reference \[m\].
    pub r: Vec<f64>,
    /// Position \[m\].
    pub x: Vec<f64>,
    /// Tracking error r - x \[m\].
    pub e: Vec<f64>,
    /// Applied feedforward \[A\].
    pub f: Vec<f64>,
    /// Applied current i = C(e) + f \[A\].
    pub i: Vec<f64>,
    /// Plant friction torque [N m] (NaN where the plant does not report it).
    pub t_f: Vec<f64>,
    /// Friction compensation theta_3 * b_rf \[A\] (proposed P-ILC only).
    pub compensation: Option<Vec<f64>>,
}

impl TrialSeries {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether it has no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// What one trial of one method produced: its row and its signals.
#[derive(Clone, Debug)]
pub struct Trial {
    /// Its row of `summary.json`.
    pub record: TrialRecord,
    /// Its signals.
    pub series: TrialSeries,
}

/// The trials of one method in `summary.json`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct MethodTrials {
    /// The rows, in trial order.
    pub trials: Vec<TrialRecord>,
}

/// `summary.json`: what ran (settings, plant, pilc), when, and each trial's numbers per method.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Summary {
    /// Version of the format ([`SCHEMA_VERSION`]).
    pub schema_version: u32,
    /// The pilc that wrote it.
    pub pilc_version: String,
    /// The run's name (`name` of the config: `case1`, ...).
    pub case: String,
    /// What the plant is: its description and, for an FMU, its file, GUID and model identifier.
    pub plant: PlantInfo,
    /// When the run started (RFC 3339, UTC).
    pub started: String,
    /// How long it took \[s\].
    pub duration_s: f64,
    /// Eq. (12) of the run's design.
    pub convergence: Convergence,
    /// Names and units of the physical theta's components, in order (`theta_true`; with the
    /// default bases lists also `theta_applied` and `theta_next`, of which Conv. P-ILC has the
    /// first two).
    pub theta_parameters: Vec<Parameter>,
    /// Names and units of each P-ILC method's theta (`theta_applied`, `theta_next`), in the
    /// order of its `[bases]` list (`settings.bases`).
    #[serde(default)]
    pub method_parameters: BTreeMap<Method, Vec<Parameter>>,
    /// [J/(R K_T), D/(R K_T), T_c/K_T] of the plant, when it reports its parameters.
    pub theta_true: Option<[f64; 3]>,
    /// The plant's parameters by name, as it reported them (empty when it has none).
    pub plant_parameters: BTreeMap<String, f64>,
    /// False when the run stopped before the end of its schedule; `stopped` and `error` say why.
    pub completed: bool,
    /// Why the run ended early, when it did; `interrupted` also for a run whose every trial
    /// finished before a signal came, while its results were written (`completed` true).
    pub stopped: Option<StopReason>,
    /// What ended it (an error, or the signal), when something did.
    pub error: Option<String>,
    /// What the user should know about the whole run (per-trial warnings are in the trials).
    #[serde(default)]
    pub warnings: Vec<String>,
    /// How the trials' signals were written (`csv`, `parquet` or `none`).
    pub signals: SignalFormat,
    /// Trials per method, in trial order.
    pub methods: BTreeMap<Method, MethodTrials>,
    /// The configuration it ran with.
    pub settings: Config,
}

impl Summary {
    /// The row of `method` in trial `trial`.
    pub fn trial(&self, method: Method, trial: usize) -> Option<&TrialRecord> {
        self.trials(method).iter().find(|t| t.trial == trial)
    }

    /// Every row of `method`, in trial order.
    pub fn trials(&self, method: Method) -> &[TrialRecord] {
        self.methods
            .get(&method)
            .map_or(&[], |m| m.trials.as_slice())
    }

    /// Each method's rows, in the order of `settings.methods`.
    pub fn method_trials(&self) -> Vec<(Method, &[TrialRecord])> {
        self.settings
            .methods
            .iter()
            .map(|&m| (m, self.trials(m)))
            .collect()
    }

    /// Records a stop signal (SIGINT, SIGTERM) that came after the last trial, while the run's
    /// results were written: every trial is kept (`completed` stays), `stopped` is
    /// [`StopReason::Interrupted`] and `error` says when it came. Returns whether it changed
    /// the summary (not for a run that had stopped already).
    pub fn mark_interrupted_after_last_trial(&mut self) -> bool {
        if self.stopped.is_some() {
            return false;
        }
        self.stopped = Some(StopReason::Interrupted);
        self.error = Some(
            "interrupted after the last trial (SIGINT or SIGTERM), while the results were \
             written; every trial finished"
                .to_string(),
        );
        true
    }

    /// Number of trials that finished for the method with the most.
    pub fn trials_done(&self) -> usize {
        self.methods
            .values()
            .map(|m| m.trials.len())
            .max()
            .unwrap_or(0)
    }
}

impl Summary {
    /// Where the CSV of `method`'s trial `trial` of this run lives in run folder `dir`.
    pub fn trial_csv_path(&self, dir: &Path, method: Method, trial: usize) -> PathBuf {
        trial_csv_path(dir, method, trial, self.settings.total_trials())
    }
}

/// Where the CSV of `method`'s trial `trial` of a run of `total` trials lives in run folder
/// `dir`: `<method>/trial01.csv`, zero-padded to at least two digits (and to as many as
/// `total` has), so that file names sort in trial order.
pub fn trial_csv_path(dir: &Path, method: Method, trial: usize, total: usize) -> PathBuf {
    let width = total.max(trial).to_string().len().max(2);
    dir.join(method.name())
        .join(format!("trial{trial:0width$}.csv"))
}
