//! A generic FMI 2.0 and FMI 3.0 Co-Simulation export layer, knowing nothing of the model it
//! exports.
//!
//! A model crate (a small `cdylib`) implements the one model contract of both versions,
//! [`model::Model`] with its variable table ([`model::vars`]), and invokes [`export_fmi2!`]
//! once (and [`export_fmi3!`] too for an FMI 3.0 FMU from the same library). This crate gives it
//! the 44 `fmi2*` and the 75 `fmi3*` C functions: the rules, argument checks, table-driven
//! get/set, step checks and FMU states both versions share ([`glue`], on the log categories of
//! [`log`] and the snapshots of [`snapshot`]) and what each version has of its own ([`fmi2`],
//! [`fmi3`]); both modelDescription.xml (their common parts in [`xml`]); the variable table of
//! the documentation page ([`doc`]); the GUID of a model's sources ([`build`]) and the files a
//! packager needs ([`files`]). The model knows nothing of FMI beyond the table.

pub mod build;
pub mod doc;
pub mod files;
pub mod fmi2;
pub mod fmi3;
pub mod glue;
pub mod log;
pub mod model;
pub mod snapshot;
pub mod xml;
