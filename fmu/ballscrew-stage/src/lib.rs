//! `BallScrewStage`: the ball-screw stage of `ballscrew-model` as an FMI 2.0 and an FMI 3.0
//! Co-Simulation FMU, both from one library.
//!
//! - [`stage`]: THE variable table and the [`fmu_export::model::Model`] adapter, with its
//!   errors in [`error`];
//! - [`doc`]: the stage's part of `documentation/index.html`;
//! - the `fmi2*` and `fmi3*` C functions, exported once here by [`fmu_export::export_fmi2!`]
//!   and [`fmu_export::export_fmi3!`] and also callable from Rust through this rlib
//!   (`ballscrew_stage::fmi2DoStep`, `ballscrew_stage::fmi3DoStep`).
//!
//! `cargo xtask fmu` packages the cdylib with the files the `ballscrew-stage-files` binary writes.

pub mod doc;
pub mod error;
pub mod stage;

pub use stage::{Stage, MODEL_IDENTIFIER};

/// GUID: a hash of the model, glue and stage sources (see build.rs), compiled into the library.
pub const GUID: &str = env!("BALLSCREW_STAGE_GUID");

fmu_export::export_fmi2!(crate::stage::Stage);
fmu_export::export_fmi3!(crate::stage::Stage);
