//! What a model binding implements for the glue.

use super::vars::{ModelInfo, Variable};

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
    /// The variable table (value references unique; best with `vr` = position).
    fn variables() -> &'static [Variable<Self>];
    /// Checks the parameters and prepares the integration (at fmi2ExitInitializationMode).
    fn exit_initialization(&mut self) -> Result<(), String>;
    /// Advances by `h` with the inputs held.
    fn do_step(&mut self, h: f64) -> Result<(), String>;

    fn snapshot(&self) -> Self::Snapshot;
    /// Restores a snapshot; on error the model is unchanged.
    fn restore(&mut self, snapshot: &Self::Snapshot) -> Result<(), String>;
    /// Writes exactly [`Model::SNAPSHOT_LEN`] values.
    fn snapshot_to_f64(snapshot: &Self::Snapshot, out: &mut [f64]);
    /// Inverse of [`Model::snapshot_to_f64`]; validates every value.
    fn snapshot_from_f64(values: &[f64]) -> Result<Self::Snapshot, String>;
}
