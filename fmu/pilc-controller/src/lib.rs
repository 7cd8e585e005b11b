//! `PilcController`: what a `pilc` session learned, as an FMI 2.0 Co-Simulation FMU for system
//! simulations: the feedback controller C(z) of `controller.json` and the P-ILC feedforward
//! `f = theta_1 r_ddot + theta_2 r_dot + theta_3 b_rf` computed causally,
//! `i = C(r - x) + f` with direct feedthrough.
//!
//! - [`controller`]: THE variable table and the [`fmu_export::model::Model`] adapter;
//! - [`brf`]: the friction basis function b_rf (eq. 18), sample by sample;
//! - the `fmi2*` C functions, exported once here by [`fmu_export::export_fmi2!`].
//!
//! The library is generic: `pilc export --fmu` writes a session's values as the start values of
//! the modelDescription.xml of a copy of the packaged FMU (with a GUID derived from them), and
//! the library takes its start values from that file at fmi2Instantiate.

pub mod brf;
pub mod controller;

pub use controller::{Controller, MODEL_IDENTIFIER};

/// GUID of the generic FMU: a hash of the glue and controller sources (see build.rs).
pub const GUID: &str = env!("PILC_CONTROLLER_GUID");

fmu_export::export_fmi2!(crate::controller::Controller);
