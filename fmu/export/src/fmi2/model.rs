//! What a model binding implements for the glue.

use std::path::Path;

use super::vars::{ModelInfo, Variable};

/// How [`Model::step`] ended.
#[derive(Clone, Debug, PartialEq)]
pub enum StepEnd {
    /// The whole step was computed: fmi2DoStep returns fmi2OK.
    Complete,
    /// Only part of it (or none) was: fmi2DoStep returns fmi2Discard.
    Discard(Discard),
}

/// A step the model could not complete (FMI 2.0 co-simulation). fmi2GetRealStatus
/// (fmi2LastSuccessfulTime) then gives `t + advanced` and fmi2GetBooleanStatus (fmi2Terminated)
/// gives `terminate`; the master may only read, terminate, reset, free or restore an FMU state.
#[derive(Clone, Debug, PartialEq)]
pub struct Discard {
    /// Time the model did advance, in [0, h]; the model data are at `t + advanced`.
    pub advanced: f64,
    /// The model cannot continue at all (rather than only not with this step size).
    pub terminate: bool,
    /// Why, for the log.
    pub reason: String,
}

/// A co-simulation model: plain data, no FFI. One value per FMU instance.
pub trait Model: Sized + 'static {
    const MODEL_IDENTIFIER: &'static str;
    /// Must equal the `guid` of modelDescription.xml; fmi2Instantiate rejects any other.
    const GUID: &'static str;
    const INFO: ModelInfo;
    /// Number of f64 in a serialized [`Model::Snapshot`].
    const SNAPSHOT_LEN: usize;

    /// A complete copy of the model data (parameters, inputs, plant state).
    type Snapshot: Clone;

    /// A fresh model with every variable at its start value.
    fn new() -> Self;
    /// The model fmi2Instantiate starts from, and fmi2Reset returns to: `guid` as the master
    /// passed it, `resources` the FMU's resources folder (from a `file:` fmuResourceLocation).
    /// `Err` makes fmi2Instantiate fail with that message. The default accepts [`Model::GUID`]
    /// only and gives [`Model::new`]; a model whose start values live in its FMU's
    /// modelDescription.xml gives [`super::starts::model_from_description`].
    fn instantiate(guid: &str, resources: Option<&Path>) -> Result<Self, String> {
        let _ = resources;
        if guid != Self::GUID {
            return Err(format!(
                "wrong GUID \"{guid}\", this FMU has \"{}\"",
                Self::GUID
            ));
        }
        Ok(Self::new())
    }
    /// The variable table (value references unique; best with `vr` = position).
    fn variables() -> &'static [Variable<Self>];
    /// Checks the parameters and prepares the integration (at fmi2ExitInitializationMode).
    fn exit_initialization(&mut self) -> Result<(), String>;
    /// Advances by `h` with the inputs held. `Err` is fmi2Error.
    fn do_step(&mut self, h: f64) -> Result<(), String>;
    /// Advances from communication point `t` by `h`, or by less ([`StepEnd::Discard`]). The glue
    /// calls this one; the default runs [`Model::do_step`], which always completes the step.
    fn step(&mut self, t: f64, h: f64) -> Result<StepEnd, String> {
        let _ = t;
        self.do_step(h).map(|()| StepEnd::Complete)
    }

    fn snapshot(&self) -> Self::Snapshot;
    /// Restores a snapshot; on error the model is unchanged.
    fn restore(&mut self, snapshot: &Self::Snapshot) -> Result<(), String>;
    /// Writes exactly [`Model::SNAPSHOT_LEN`] values.
    fn snapshot_to_f64(snapshot: &Self::Snapshot, out: &mut [f64]);
    /// Inverse of [`Model::snapshot_to_f64`]; validates the model's own invariants. The glue
    /// hands it exactly [`Model::SNAPSHOT_LEN`] values, every one finite.
    fn snapshot_from_f64(values: &[f64]) -> Result<Self::Snapshot, String>;
}
