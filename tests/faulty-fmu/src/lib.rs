//! Test fixture `FaultyStage.fmu`: the ball-screw stage (its model and its variable table, on the
//! same FMI glue) with a fault injected at a chosen time, for testing how a master copes.
//!
//! Parameters added to the stage's table:
//! - `fault_kind`: `none` (0, default), `error` (1), `discard` (2) or `nan` (3);
//! - `fault_time` \[s\]: the fault starts at the first communication point t >= fault_time: with
//!   `error` fmi2DoStep from t returns fmi2Error; with `discard` it integrates half the step, then
//!   returns fmi2Discard (fmi2LastSuccessfulTime t + h/2, fmi2Terminated true); with `nan` every
//!   output reads NaN from t on;
//! - `fault_run`: which run reaching fault_time faults (1 = the first). A run is counted when it
//!   reaches fault_time; fmi2SetFMUstate does not rewind the count (fmi2Reset does), so a master
//!   restoring the initial state before each trial sees the fault in trial `fault_run`.
//!
//! Packaged by `cargo xtask fixtures` (with the files the `faulty-stage-files` binary writes) into `<target>/fmu/fixtures/FaultyStage.fmu`.

/// The stage's errors, compiled in with the binding that gives them.
#[path = "../../../fmu/ballscrew-stage/src/error.rs"]
mod error;
mod model;
/// The stage's binding (variable table and model adapter) compiled into this crate: a cdylib
/// cannot link the `ballscrew-stage` crate, whose `fmi2*` symbols would clash with these.
#[path = "../../../fmu/ballscrew-stage/src/stage.rs"]
#[allow(dead_code)] // the parts of the binding the fixture does not lift
mod stage;

pub use model::{FaultError, FaultKind, FaultyStage};

/// Model identifier: name of the library in `binaries/<platform>/` and of the .fmu.
pub const MODEL_IDENTIFIER: &str = "FaultyStage";

/// GUID: a hash of this crate's sources and of the stage's (see build.rs).
pub const GUID: &str = env!("FAULTY_FMU_GUID");

fmu_export::export_fmi2!(crate::FaultyStage);
