//! The model contract of both FMI versions: what a model binding implements, plain data and no
//! FFI, and the variable table ([`vars`]) that both glues dispatch get/set through and write
//! their modelDescription.xml from.

pub mod vars;

use std::error::Error;
use std::path::Path;

use vars::{ModelInfo, Variable};

/// Any error, kept with its sources, where the glue passes on one it does not know the type of.
pub type BoxError = Box<dyn Error + Send + Sync>;

/// How [`Model::step`] ended.
#[derive(Clone, Debug, PartialEq)]
pub enum StepEnd {
    /// The whole step was computed: fmi2DoStep returns fmi2OK.
    Complete,
    /// Only part of it (or none) was: fmi2DoStep returns fmi2Discard.
    Discard(Discard),
}

/// A step the model could not complete. FMI 2.0: fmi2GetRealStatus (fmi2LastSuccessfulTime)
/// then gives `t + advanced` and fmi2GetBooleanStatus (fmi2Terminated) gives `terminate`; the
/// master may only read, terminate, reset, free or restore an FMU state. FMI 3.0: fmi3DoStep
/// returns `lastSuccessfulTime` and `terminateSimulation`.
#[derive(Clone, Debug, PartialEq)]
pub struct Discard {
    /// Time the model did advance, in [0, h]; the model data are at `t + advanced`.
    pub advanced: f64,
    /// The model cannot continue at all (rather than only not with this step size).
    pub terminate: bool,
    /// Why, for the log.
    pub reason: String,
}

/// Why [`Model::instantiate`] made no model: fmi2Instantiate logs it and returns NULL.
#[derive(Debug, thiserror::Error)]
pub enum InstantiateError {
    /// The master passed another GUID than the FMU's.
    #[error("wrong GUID \"{given}\", this FMU has \"{expected}\"")]
    WrongGuid {
        /// The GUID the master passed.
        given: String,
        /// The FMU's.
        expected: String,
    },
    /// The model's own reason (e.g. its FMU's start values, [`crate::fmi2::starts`]).
    #[error(transparent)]
    Model(BoxError),
}

/// A co-simulation model: plain data, no FFI. One value per FMU instance.
pub trait Model: Sized + 'static {
    /// Name of the library in `binaries/<platform>/` and of the `.fmu`.
    const MODEL_IDENTIFIER: &'static str;
    /// Must equal the `guid` (FMI 3.0: `instantiationToken`) of modelDescription.xml; the glue
    /// rejects any other at instantiation.
    const GUID: &'static str;
    /// The model-level metadata of modelDescription.xml.
    const INFO: ModelInfo;
    /// Number of f64 in a serialized [`Model::Snapshot`].
    const SNAPSHOT_LEN: usize;

    /// A complete copy of the model data (parameters, inputs, plant state).
    type Snapshot: Clone;
    /// Why a step, a setter, the end of initialization or a snapshot failed; the glue logs its
    /// message with the messages of its sources.
    type Error: Error + Send + Sync + 'static;

    /// A fresh model with every variable at its start value.
    fn new() -> Self;
    /// The model fmi2Instantiate starts from, and fmi2Reset returns to: `guid` as the master
    /// passed it, `resources` the FMU's resources folder (from a `file:` fmuResourceLocation).
    /// The default accepts [`Model::GUID`] only and gives [`Model::new`]; a model whose start
    /// values live in its FMU's modelDescription.xml gives
    /// [`crate::fmi2::starts::model_from_description`].
    fn instantiate(guid: &str, resources: Option<&Path>) -> Result<Self, InstantiateError> {
        let _ = resources;
        if guid != Self::GUID {
            return Err(InstantiateError::WrongGuid {
                given: guid.to_string(),
                expected: Self::GUID.to_string(),
            });
        }
        Ok(Self::new())
    }
    /// The variable table (value references unique; best with `vr` = position).
    fn variables() -> &'static [Variable<Self>];
    /// Checks the parameters and prepares the integration (when initialization ends).
    fn exit_initialization(&mut self) -> Result<(), Self::Error>;
    /// Advances by `h` with the inputs held. `Err` is fmi2Error (fmi3Error).
    fn do_step(&mut self, h: f64) -> Result<(), Self::Error>;
    /// Advances from communication point `t` by `h`, or by less ([`StepEnd::Discard`]). The glue
    /// calls this one; the default runs [`Model::do_step`], which always completes the step.
    fn step(&mut self, t: f64, h: f64) -> Result<StepEnd, Self::Error> {
        let _ = t;
        self.do_step(h).map(|()| StepEnd::Complete)
    }

    /// A complete copy of the model data.
    fn snapshot(&self) -> Self::Snapshot;
    /// Restores a snapshot; on error the model is unchanged.
    fn restore(&mut self, snapshot: &Self::Snapshot) -> Result<(), Self::Error>;
    /// Writes exactly [`Model::SNAPSHOT_LEN`] values.
    fn snapshot_to_f64(snapshot: &Self::Snapshot, out: &mut [f64]);
    /// Inverse of [`Model::snapshot_to_f64`]; validates the model's own invariants. The glue
    /// hands it exactly [`Model::SNAPSHOT_LEN`] values, every one finite.
    fn snapshot_from_f64(values: &[f64]) -> Result<Self::Snapshot, Self::Error>;
}
