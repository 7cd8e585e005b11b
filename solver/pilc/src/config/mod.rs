//! Run configuration. `Config::case(n)` gives the defaults of docs/protocol.md for Case n; a TOML
//! file overrides any field (`deny_unknown_fields`, so a typo is an error, not a silent default).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use ballscrew_model::Params;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

mod error;
mod identify;
mod ilc;

pub use error::ConfigError;
pub use identify::{FrfSettings, FrictionSettings, IdentifySettings, IdentifySettingsError};
pub use ilc::{
    Auto, Beta, ConstrainedSettings, GradientSettings, IlcSettingError, NoIlcSettings,
    DEFAULT_RHO_DF,
};

use crate::basis::Bases;
use crate::design::{DesignSettings, NominalPlant};
use crate::estimator::EstimatorSettings;
/// Re-exported beside [`Config::methods`], which lists them.
pub use crate::method::Method;
use crate::plant::PlantOverrides;
use crate::reference::Reference;
use crate::truth::TruthSettings;

/// `trials` consecutive trials on one reference.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Phase {
    /// A built-in reference (`ref1` .. `ref6`) or a name defined under `[references]`.
    pub reference: String,
    /// Number of trials.
    pub trials: usize,
}

/// A run: the trial, the methods and their bases, the nominal model, the design, the
/// estimator, the plant, the references and the schedule.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// A name for the run, shown in reports.
    pub name: String,
    /// Length of a trial \[s\]; N = trial_length / ts samples after the first.
    pub trial_length: f64,
    /// Slope width x_mu of the proposed friction basis function \[m\].
    pub x_mu: f64,
    /// A trial stops as diverged when |e| exceeds this \[m\].
    pub divergence_bound: f64,
    /// Learn even when eq. (12) gives a figure >= 1, or a reference needs more than
    /// `current_limit`.
    pub force: bool,
    /// Largest current \[A\] a reference may need from the nominal model (rigid body, without
    /// friction) before the learner refuses to run it.
    pub current_limit: f64,
    /// The methods compared, in the order of the tables.
    pub methods: Vec<Method>,
    /// The basis functions of each P-ILC method (docs/bases.md).
    pub bases: Bases,
    /// The model the controller and the learning filters are designed for.
    pub nominal: NominalPlant,
    /// The controller and the learning filters (docs/protocol.md sections 2-3).
    pub design: DesignSettings,
    /// How P-ILC estimates theta (default: the paper's least squares, eq. 23b).
    pub estimator: EstimatorSettings,
    /// Norm-optimal ILC's weights.
    #[serde(rename = "no-ilc", skip_serializing_if = "is_default")]
    pub no_ilc: NoIlcSettings,
    /// Gradient ILC's step.
    #[serde(rename = "gradient-ilc", skip_serializing_if = "is_default")]
    pub gradient_ilc: GradientSettings,
    /// Constrained ILC's weights and bounds.
    #[serde(rename = "constrained-ilc", skip_serializing_if = "is_default")]
    pub constrained_ilc: ConstrainedSettings,
    /// The plant's variables, the parameters written to it before initialisation, its steps
    /// per sample.
    pub plant: PlantOverrides,
    /// The plant's true parameters, for a plant that does not report them (`theta_true` and
    /// the true-value lines are absent without either).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub truth: Option<TruthSettings>,
    /// How `pilc identify` identifies the plant (checked by it, not by `pilc run`).
    #[serde(skip_serializing_if = "is_default")]
    pub identify: IdentifySettings,
    /// `identified.json` of a `pilc identify` on the plant: eq. (12) is then also evaluated on
    /// its measured frequency response, with a warning before learning when it reaches 1.
    /// A relative path is taken relative to the config file's folder.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub measured_frf: Option<PathBuf>,
    /// User-defined references by name.
    pub references: BTreeMap<String, Reference>,
    /// Which reference in which trials.
    pub schedule: Vec<Phase>,
}

fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

impl Default for Config {
    fn default() -> Self {
        Self::case(1).expect("case 1 exists")
    }
}

/// 1-based line and column (in characters) of byte `offset` of `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

fn phases(a: &str, b: &str) -> Vec<Phase> {
    [a, b]
        .into_iter()
        .map(|r| Phase {
            reference: r.to_string(),
            trials: 5,
        })
        .collect()
}

impl Config {
    /// docs/protocol.md section 5: Case 1 (ref1, ref2), Case 2 (ref3, ref4), Case 3 (ref5, ref6).
    pub fn case(n: u32) -> Option<Self> {
        let (a, b) = match n {
            1 => ("ref1", "ref2"),
            2 => ("ref3", "ref4"),
            3 => ("ref5", "ref6"),
            _ => return None,
        };
        let truth = Params::default();
        Some(Self {
            name: format!("case{n}"),
            trial_length: 3.0,
            x_mu: truth.x_mu,
            divergence_bound: 0.05,
            force: false,
            current_limit: 10.0,
            methods: Method::PAPER.to_vec(),
            bases: Bases::default(),
            nominal: NominalPlant::default(),
            design: DesignSettings::default(),
            estimator: EstimatorSettings::default(),
            no_ilc: NoIlcSettings::default(),
            gradient_ilc: GradientSettings::default(),
            constrained_ilc: ConstrainedSettings::default(),
            plant: PlantOverrides::default(),
            truth: None,
            identify: IdentifySettings::default(),
            measured_frf: None,
            references: BTreeMap::new(),
            schedule: phases(a, b),
        })
    }

    /// Reads a TOML file; a field it leaves out keeps its Case 1 default. Relative CSV paths of
    /// references are taken relative to the file's folder.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let mut c: Config = toml::from_str(&text).map_err(|e| {
            let (line, column) = line_column(&text, e.span().map_or(0, |s| s.start));
            ConfigError::Parse {
                path: path.to_path_buf(),
                line,
                column,
                message: e.message().trim_end().to_string(),
            }
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        c.references = std::mem::take(&mut c.references)
            .into_iter()
            .map(|(k, r)| (k, r.with_base_dir(dir)))
            .collect();
        c.measured_frf = c.measured_frf.map(|p| dir.join(p));
        c.validate().map_err(|e| ConfigError::InFile {
            path: path.to_path_buf(),
            source: Box::new(e),
        })?;
        Ok(c)
    }

    /// Reads TOML text (relative CSV paths stay relative to the working directory).
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let c: Config = toml::from_str(text).map_err(ConfigError::ParseText)?;
        c.validate()?;
        Ok(c)
    }

    /// The config as TOML text, which [`Config::from_toml`] reads back.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# not representable as TOML: {e}\n"))
    }

    /// Number of samples after the first: N.
    pub fn n_samples(&self) -> usize {
        (self.trial_length / self.design.ts).round() as usize
    }

    /// Trials of the schedule.
    pub fn total_trials(&self) -> usize {
        self.schedule.iter().map(|p| p.trials).sum()
    }

    /// The reference used in trial `j` (1-based) and its name.
    pub fn reference_of_trial(&self, j: usize) -> Option<(&str, Reference)> {
        let mut end = 0;
        for p in &self.schedule {
            end += p.trials;
            if j <= end {
                return self
                    .reference(&p.reference)
                    .map(|r| (p.reference.as_str(), r));
            }
        }
        None
    }

    /// The reference named `name`: defined under `[references]`, else built in.
    pub fn reference(&self, name: &str) -> Option<Reference> {
        self.references
            .get(name)
            .cloned()
            .or_else(|| name.parse::<Reference>().ok())
    }

    /// Truncates or extends (with the last phase's reference) the schedule to `n` trials.
    pub fn set_total_trials(&mut self, n: usize) {
        let mut left = n;
        let mut out = Vec::new();
        for p in &self.schedule {
            if left == 0 {
                break;
            }
            let t = p.trials.min(left);
            out.push(Phase {
                reference: p.reference.clone(),
                trials: t,
            });
            left -= t;
        }
        if left > 0 {
            if let Some(last) = out.last_mut() {
                last.trials += left;
            }
        }
        self.schedule = out;
    }

    /// Trials (1-based) at which the schedule switches to another reference, with its name.
    pub fn reference_changes(&self) -> Vec<(usize, String)> {
        let mut out = Vec::new();
        let mut first = 1;
        let mut last: Option<&str> = None;
        for p in &self.schedule {
            if p.trials == 0 {
                continue;
            }
            if last.is_some_and(|l| l != p.reference) {
                out.push((first, p.reference.clone()));
            }
            last = Some(&p.reference);
            first += p.trials;
        }
        out
    }

    /// The trial before and the trial after the first reference change (the first and last
    /// trial of the schedule when the reference never changes).
    pub fn before_after(&self) -> (usize, usize) {
        match self.reference_changes().first() {
            Some(&(j, _)) => (j - 1, j),
            None => (1, self.total_trials().max(1)),
        }
    }

    /// Checks every value that can be checked without the plant and the reference files.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let pos = |field: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(ConfigError::NotPositive { field, value })
            }
        };
        pos("trial_length", self.trial_length)?;
        pos("x_mu", self.x_mu)?;
        pos("divergence_bound", self.divergence_bound)?;
        pos("current_limit", self.current_limit)?;
        pos("design.ts", self.design.ts)?;
        if self.n_samples() < 2 {
            return Err(ConfigError::TooFewSamples {
                trial_length: self.trial_length,
                ts: self.design.ts,
            });
        }
        let lists = self
            .methods
            .iter()
            .filter_map(|&m| self.bases.of(m).map(|b| (m.name(), b)));
        self.estimator.validate(lists, &self.nominal)?;
        self.no_ilc.validate()?;
        self.gradient_ilc.validate()?;
        self.constrained_ilc.validate()?;
        self.plant.validate()?;
        if let Some(t) = &self.truth {
            t.validate()?;
        }
        if self.methods.is_empty() {
            return Err(ConfigError::NoMethods);
        }
        if let Some(&m) = self
            .methods
            .iter()
            .enumerate()
            .find_map(|(k, m)| self.methods[..k].contains(m).then_some(m))
        {
            return Err(ConfigError::MethodTwice(m));
        }
        if self.schedule.is_empty() || self.total_trials() == 0 {
            return Err(ConfigError::NoTrials);
        }
        if let Some(p) = self
            .schedule
            .iter()
            .find(|p| self.reference(&p.reference).is_none())
        {
            return Err(ConfigError::UndefinedReference(p.reference.clone()));
        }
        self.check_user_columns()
    }

    /// A `column` basis function reads a CSV reference's column: every reference of the
    /// schedule must be a CSV table (whether it has the column is known when it is read).
    fn check_user_columns(&self) -> Result<(), ConfigError> {
        for &m in &self.methods {
            let Some(set) = self.bases.of(m) else {
                continue;
            };
            let Some(column) = set.user_columns().first().copied() else {
                continue;
            };
            for p in &self.schedule {
                if !matches!(self.reference(&p.reference), Some(Reference::Csv { .. })) {
                    return Err(ConfigError::ColumnWithoutCsv {
                        method: m,
                        column: column.to_string(),
                        reference: p.reference.clone(),
                    });
                }
            }
        }
        Ok(())
    }
}
