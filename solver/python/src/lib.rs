//! `pilc._native`: the extension module under the Python package `pilc`. The learner, the
//! trial loop and the run folders are the library crate `pilc`'s, and the report `pilc-report`'s;
//! this crate turns their inputs and results into Python objects (numpy arrays moved out of the
//! Rust vectors, JSON text that the Python side parses into dicts) and their errors into the
//! exceptions of [`errors`]. The trials run with the GIL released.

mod config;
mod errors;
mod fmu_cache;
mod identify;
mod interrupt;
mod run;
mod session;

use pyo3::prelude::*;

/// The extension module: its functions and classes, the exceptions and the version.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_class::<run::RunResult>()?;
    m.add_function(wrap_pyfunction!(identify::identify, m)?)?;
    m.add_function(wrap_pyfunction!(fmu_cache::release_fmus, m)?)?;
    m.add_function(wrap_pyfunction!(session::session_init, m)?)?;
    m.add_function(wrap_pyfunction!(session::session_info, m)?)?;
    m.add_function(wrap_pyfunction!(session::session_feedforward, m)?)?;
    m.add_function(wrap_pyfunction!(session::session_step, m)?)?;
    Ok(())
}
