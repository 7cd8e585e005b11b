//! The exceptions of `pilc`: [`PilcError`] and one subclass per kind of failure, each with the
//! message the CLI prints (the error and its causes, joined by ": ").

use std::error::Error;

use pilc::error::chain;
use pilc::method::UnknownMethod;
use pilc::plant::PlantError;
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    pilc,
    PilcError,
    PyException,
    "Base class of every error pilc raises; its message is the one the pilc CLI prints."
);
create_exception!(
    pilc,
    ConfigError,
    PilcError,
    "A configuration (TOML file, dict, case, method name) that pilc cannot take."
);
create_exception!(
    pilc,
    FmuError,
    PilcError,
    "The plant cannot be loaded or driven: an FMU file, its library or its variables."
);
create_exception!(
    pilc,
    LearnError,
    PilcError,
    "The learner refuses the design (eq. 12, the current limit) or cannot learn."
);
create_exception!(
    pilc,
    RunFolderError,
    PilcError,
    "A run folder cannot be written or read (it exists, is locked, or is not pilc's)."
);
create_exception!(
    pilc,
    SessionError,
    PilcError,
    "A learning session folder cannot be made, opened or stepped."
);
create_exception!(
    pilc,
    IdentifyError,
    PilcError,
    "The identification cannot run (its settings, the plant)."
);
create_exception!(
    pilc,
    ReportError,
    PilcError,
    "report.html or its figures cannot be written."
);
create_exception!(
    pilc,
    RunStoppedError,
    PilcError,
    "A run stopped before the end of its schedule (a trial failed); `run` holds the trials that finished."
);

/// Adds the exception classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("PilcError", py.get_type::<PilcError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("FmuError", py.get_type::<FmuError>())?;
    m.add("LearnError", py.get_type::<LearnError>())?;
    m.add("RunFolderError", py.get_type::<RunFolderError>())?;
    m.add("SessionError", py.get_type::<SessionError>())?;
    m.add("IdentifyError", py.get_type::<IdentifyError>())?;
    m.add("ReportError", py.get_type::<ReportError>())?;
    m.add("RunStoppedError", py.get_type::<RunStoppedError>())?;
    Ok(())
}

/// A library error as the exception of its kind.
pub fn to_py(e: &(dyn Error + 'static)) -> PyErr {
    let message = chain(e);
    if e.is::<pilc::config::ConfigError>() || e.is::<UnknownMethod>() {
        return ConfigError::new_err(message);
    }
    if e.is::<PlantError>() {
        return FmuError::new_err(message);
    }
    if let Some(e) = e.downcast_ref::<pilc::learner::LearnError>() {
        return match e {
            pilc::learner::LearnError::Config(_) => ConfigError::new_err(message),
            pilc::learner::LearnError::Plant(_) => FmuError::new_err(message),
            _ => LearnError::new_err(message),
        };
    }
    if e.is::<pilc::run_folder::RunFolderError>() {
        return RunFolderError::new_err(message);
    }
    if e.is::<pilc::session::SessionError>() {
        return SessionError::new_err(message);
    }
    if let Some(e) = e.downcast_ref::<pilc::identify::IdentifyError>() {
        return match e {
            pilc::identify::IdentifyError::Plant(_) => FmuError::new_err(message),
            _ => IdentifyError::new_err(message),
        };
    }
    if e.is::<pilc_report::ReportError>() {
        return ReportError::new_err(message);
    }
    PilcError::new_err(message)
}

/// [`to_py`] for `?` on library results.
pub trait IntoPy<T> {
    /// The result with its error as the exception of its kind.
    fn py_err(self) -> PyResult<T>;
}

impl<T, E: Error + 'static> IntoPy<T> for Result<T, E> {
    fn py_err(self) -> PyResult<T> {
        self.map_err(|e| to_py(&e))
    }
}
