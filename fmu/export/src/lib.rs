//! A generic FMI 2.0 Co-Simulation export layer, knowing nothing of the model it exports.
//!
//! A model crate (a small `cdylib`) implements [`fmi2::Model`] with a variable table and invokes
//! [`export_fmi2!`] once; this crate gives it the 44 `fmi2*` C functions (state machine, argument
//! checks, logging, FMU states), its `modelDescription.xml` ([`fmi2::xml::model_description`])
//! and the variable table of its documentation page ([`doc`]). The model knows nothing of FMI
//! beyond the table.

pub mod build;
pub mod doc;
pub mod files;
pub mod fmi2;
pub mod fmi3;
pub mod snapshot;
