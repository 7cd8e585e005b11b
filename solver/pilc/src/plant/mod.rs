//! The plant a trial runs against: anything that can be reset, read, stepped and asked for its
//! parameters. [`FmuPlant`] drives an FMI 2.0 or FMI 3.0 co-simulation FMU, [`EmbeddedPlant`]
//! the `ballscrew-model` crate in-process.

mod embedded;
mod flat;
mod fmu;
pub mod model_description;
mod overrides;
pub mod parameters;
pub mod variables;

use std::collections::BTreeMap;
use std::path::PathBuf;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

pub use embedded::{embedded_parameter_units, EmbeddedPlant};
pub use flat::Flat;
pub use fmu::{
    unpack_root, ArchiveError, FmuFile, FmuLog, FmuPlant, LibraryProblem, INSTANCE_NAME,
};
pub use model_description::{FmiVersion, ModelDescriptionError};
pub use overrides::{FrictionName, OverridesError, PlantOverrides, PlantPreset};
pub use parameters::{Entry, ParameterError, ParameterProblem};
pub use variables::{ChannelProblem, VariableError};

/// A plant's parameters by name (its FMU variable names), as it uses them.
pub type Parameters = BTreeMap<String, f64>;

/// What a plant is, for people and for `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PlantInfo {
    /// One line, e.g. `FMU /path/BallScrewStage.fmu (BallScrewStage, GUID {...})`.
    pub description: String,
    /// The FMU file, when the plant is one.
    pub fmu: Option<FmuIdentity>,
    /// The unit of each parameter that declares one, as its model description names it
    /// (`J`: `kg.m2`); empty for a plant without.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub units: BTreeMap<String, String>,
}

/// How an FMU is put back to its initial state before each trial, in the order pilc falls
/// back through them (so the greater of two is the one that ran last).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize, JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum ResetStrategy {
    /// It can get and set its state: the state taken after initialisation is restored.
    FmuState,
    /// fmi2Reset (fmi3Reset), then setup, parameters and initialisation again.
    Reset,
    /// Its reset failed: the instance is freed, instantiated again and initialised.
    Reinstantiate,
}

/// Which FMU a run used.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FmuIdentity {
    /// Absolute path of the `.fmu` file.
    pub path: PathBuf,
    /// Its `guid`.
    pub guid: String,
    /// Its co-simulation `modelIdentifier`.
    pub model_identifier: String,
    /// `generationTool` of its model description, when it names one.
    pub generation_tool: Option<String>,
    /// How it was put back to its initial state before each trial (the last way that ran).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reset: Option<ResetStrategy>,
}

impl std::fmt::Display for PlantInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.description)
    }
}

/// What a trial reads from the plant at each sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outputs {
    /// Position \[m\].
    pub x: f64,
    /// Friction torque [N m] (NaN when the plant does not provide it).
    pub t_f: f64,
}

/// A plant a trial can drive.
pub trait Plant {
    /// What this plant is.
    fn describe(&self) -> PlantInfo;
    /// Puts the plant into its initial state at t = 0, ready to step.
    fn reset(&mut self) -> Result<(), PlantError>;
    /// Tells the plant which trial (1-based) the next [`Plant::reset`] starts; a plant with a
    /// trial input (`[plant.variables] trial`, BallScrewStage's `noise_stream`) gets
    /// `trial - 1` there after every reset. Others ignore it.
    fn set_trial(&mut self, trial: usize) {
        let _ = trial;
    }
    /// Outputs at the current time.
    fn outputs(&mut self) -> Result<Outputs, PlantError>;
    /// Holds current `i` \[A\] over [t, t + h) and advances to t + h.
    fn step(&mut self, t: f64, h: f64, i: f64) -> Result<(), PlantError>;
    /// The plant's parameters as it uses them (read back from an FMU); empty when it has none.
    fn parameters(&mut self) -> Result<Parameters, PlantError>;
}

/// Opens plants, one for each worker thread of a parallel run (a [`Plant`] need not be `Send`:
/// an FMI instance is not).
pub trait PlantSource: Sync {
    /// One line saying what the plants are.
    fn describe(&self) -> String;
    /// A new plant.
    fn open(&self) -> Result<Box<dyn Plant>, PlantError>;
    /// How many plants may be open at once.
    fn max_open(&self) -> usize {
        usize::MAX
    }
}

/// Embedded model plants with these `[plant]` settings.
pub struct EmbeddedSource(pub PlantOverrides);

impl PlantSource for EmbeddedSource {
    fn describe(&self) -> String {
        match EmbeddedPlant::new(&self.0) {
            Ok(p) => p.describe().description,
            Err(_) => "embedded model crate".into(),
        }
    }

    fn open(&self) -> Result<Box<dyn Plant>, PlantError> {
        Ok(Box::new(EmbeddedPlant::new(&self.0)?))
    }
}

/// The plants of a run: instances of the FMU `fmu` when there is one, else of the embedded
/// model with the `[plant]` settings `overrides` (checked now, before any trial); each set up
/// for trials of `stop_time` seconds, an FMU's logging as `log` says.
pub fn run_source(
    fmu: Option<FmuFile>,
    overrides: &PlantOverrides,
    stop_time: f64,
    log: FmuLog,
) -> Result<Box<dyn PlantSource>, PlantError> {
    Ok(match fmu {
        Some(file) => Box::new(FmuSource {
            file,
            stop_time,
            log,
        }),
        None => {
            let source = EmbeddedSource(overrides.clone());
            source.open()?;
            Box::new(source)
        }
    })
}

/// Instances of an FMU, initialised for trials of `stop_time` seconds, logging as `log` says.
pub struct FmuSource {
    /// The unpacked FMU with its `[plant]` settings.
    pub file: FmuFile,
    /// The stop time each instance is set up for \[s\] (a trial's length).
    pub stop_time: f64,
    /// Which of its log messages reach the log.
    pub log: FmuLog,
}

impl PlantSource for FmuSource {
    fn describe(&self) -> String {
        format!("FMU {}", self.file.path().display())
    }

    fn open(&self) -> Result<Box<dyn Plant>, PlantError> {
        Ok(Box::new(self.file.instantiate(self.stop_time, self.log)?))
    }

    /// One when the FMU can be instantiated only once per process.
    fn max_open(&self) -> usize {
        if self.file.once_per_process() {
            1
        } else {
            usize::MAX
        }
    }
}

/// Why a plant cannot be opened, set up, stepped or read.
#[derive(Debug, thiserror::Error)]
pub enum PlantError {
    /// The FMU file is not there.
    #[error("FMU file {} does not exist", .0.display())]
    NotFound(PathBuf),
    /// The file is no zip archive, or one without `modelDescription.xml`, or one pilc does
    /// not unpack.
    #[error("{} is not a loadable FMU", path.display())]
    Archive {
        /// The FMU file.
        path: PathBuf,
        /// What is wrong with the archive.
        #[source]
        source: Box<ArchiveError>,
    },
    /// The FMU's `modelDescription.xml` is not one pilc can use.
    #[error("{}: cannot read its modelDescription.xml", path.display())]
    ModelDescription {
        /// The FMU file.
        path: PathBuf,
        /// What is wrong with it.
        #[source]
        source: ModelDescriptionError,
    },
    /// An FMU of a kind pilc does not drive (`what` says which, e.g. `an FMI 1.0 FMU (Model
    /// Exchange)`).
    #[error(
        "{} is {what}: pilc drives FMI 2.0 and FMI 3.0 FMUs for Co-Simulation",
        path.display()
    )]
    Unsupported {
        /// The FMU file.
        path: PathBuf,
        /// What it is.
        what: String,
    },
    /// The `fmi` crate's schema rejects the model description pilc read.
    #[error("{}: the fmi crate cannot read its modelDescription.xml", path.display())]
    Schema {
        /// The FMU file.
        path: PathBuf,
        /// The `fmi` crate's error, its causes said once.
        #[source]
        source: Flat<fmi::Error>,
    },
    /// The shared library is missing or could not be loaded safely (checked before loading).
    #[error("{}: its library {} cannot be loaded", path.display(), library.display())]
    Library {
        /// The FMU file.
        path: PathBuf,
        /// The library's path inside the FMU, e.g. `binaries/linux64/M.so`.
        library: PathBuf,
        /// What is wrong with it.
        #[source]
        problem: Box<LibraryProblem>,
    },
    /// The folder FMUs are unpacked into cannot be made.
    #[error("cannot make a folder to unpack the FMU in, under {}", dir.display())]
    Scratch {
        /// Where.
        dir: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The library lacks a function pilc calls.
    #[error("{}: its library has no {function}, which pilc calls", path.display())]
    MissingFunction {
        /// The FMU file.
        path: PathBuf,
        /// The missing function, e.g. `fmi3DoStep`.
        function: &'static str,
    },
    /// The `fmi` crate cannot load the FMU.
    #[error("{} is not a loadable FMU", path.display())]
    Import {
        /// The FMU file.
        path: PathBuf,
        /// The `fmi` crate's error.
        #[source]
        source: fmi::Error,
    },
    /// fmi2Instantiate (fmi3InstantiateCoSimulation) failed, or its library did not load.
    #[error("{}: instantiation failed", path.display())]
    Instantiate {
        /// The FMU file.
        path: PathBuf,
        /// The `fmi` crate's error.
        #[source]
        source: fmi::Error,
    },
    /// `[plant.variables]` does not fit the plant (checked before it is instantiated).
    #[error(transparent)]
    Variables(#[from] VariableError),
    /// `[plant]` sets a variable twice, or a value no plant takes.
    #[error(transparent)]
    Overrides(#[from] OverridesError),
    /// A parameter the plant cannot take, or a variable it does not have (checked before it
    /// is instantiated).
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// A parameter the embedded model does not have: only an FMU plant can take it.
    #[error("{0}: it needs an FMU plant, not the embedded model")]
    NeedsFmu(ParameterError),
    /// `noise_seed` that is no whole number in [0, 2^31 - 1].
    #[error("noise_seed must be a whole number in [0, {max}], got {0}", max = i32::MAX)]
    NoiseSeed(f64),
    /// [`FmuPlant::configure`] with a file of another unpacked FMU.
    #[error(
        "an instance of {} cannot be configured as one of another unpacked FMU ({})",
        instance.display(),
        file.display()
    )]
    OtherFmu {
        /// The instance's FMU.
        instance: PathBuf,
        /// The file it was to be configured as.
        file: PathBuf,
    },
    /// The model rejects the parameters.
    #[error("invalid plant parameters: {0}")]
    InvalidParameters(String),
    /// An FMI call returned an error status.
    #[error("FMU call {call} failed at t = {time:.6} s{detail}")]
    Call {
        /// The FMI function, e.g. `fmi2SetReal`.
        call: &'static str,
        /// The simulation time \[s\].
        time: f64,
        /// What was set or read, with a leading ": ", or empty.
        detail: String,
        /// The status the FMU returned.
        #[source]
        source: CallStatus,
    },
    /// fmi2DoStep (fmi3DoStep) from `time` did not complete: `status` is what it returned.
    #[error(
        "{} from t = {time:.6} s returned {status}{detail}",
        do_step_name(status)
    )]
    Step {
        /// Where the step started \[s\].
        time: f64,
        /// The status, e.g. `fmi2Discard`.
        status: &'static str,
        /// Where the FMU got to and a hint, or empty.
        detail: String,
    },
    /// The embedded model failed to advance.
    #[error("the model failed at t = {time:.6} s: {detail}")]
    Model {
        /// Where the step started \[s\].
        time: f64,
        /// The model's message.
        detail: String,
    },
    /// fmi2GetReal (fmi3GetFloat64) gave a NaN or infinite value of an output the learner reads.
    #[error("{call} returned {name} = {value} at t = {time:.6} s")]
    NonFiniteOutput {
        /// The getter, e.g. `fmi2GetReal`.
        call: &'static str,
        /// The output variable.
        name: String,
        /// Its value.
        value: f64,
        /// The simulation time \[s\].
        time: f64,
    },
}

/// The status an FMI call returned, of either version.
#[derive(Debug, thiserror::Error)]
pub enum CallStatus {
    /// An FMI 2.0 status.
    #[error(transparent)]
    Fmi2(fmi::fmi2::Fmi2Error),
    /// An FMI 3.0 status.
    #[error(transparent)]
    Fmi3(fmi::fmi3::Fmi3Error),
}

/// The step function a [`PlantError::Step`] status came from.
fn do_step_name(status: &str) -> &'static str {
    if status.starts_with("fmi3") {
        "fmi3DoStep"
    } else {
        "fmi2DoStep"
    }
}
