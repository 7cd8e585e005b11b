//! Integration tests of the glue with small models of their own, in one binary: a model that
//! panics ([`panic`]) and one that discards steps ([`discard`]), through the FMI 2.0 bodies.
#![allow(missing_docs)]

mod discard;
/// The capturing logger (also included by the model crates' tests, `#[path]`).
pub mod log;
mod panic;

use fmu_export::fmi2::api;
use fmu_export::fmi2::types::{fmi2CoSimulation, fmi2Component};
use fmu_export::model::vars::{DefaultExperiment, ModelInfo};
use fmu_export::model::Model;
use std::ffi::CString;

/// An instance of `M` named `name` through fmi2Instantiate (NULL if it fails), logging into
/// `log`.
pub fn instantiate<M: Model>(name: &str, log: &log::Log, logging_on: bool) -> fmi2Component {
    let cb = log::callbacks(log);
    let name = CString::new(name).unwrap();
    let guid = CString::new(M::GUID).unwrap();
    unsafe {
        api::instantiate::<M>(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            i32::from(logging_on),
        )
    }
}

/// The metadata of a test model: only its name, a 1 s experiment in 0.1 s steps.
pub const fn info(name: &'static str) -> ModelInfo {
    ModelInfo {
        model_name: name,
        description: "",
        author: "",
        version: "0",
        generation_tool: "",
        units: &[],
        enums: &[],
        experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 0.1,
        },
    }
}
