//! The instance behind a C handle of either version: state, time, logging, and the model.

use std::ffi::{c_void, CStr, CString};

use super::version::Version;
use crate::log::{Category, LogSettings};
use crate::model::Model;

/// One FMU instance. `repr(C)` with the magic first, so that a handle can be checked before
/// anything else of it is read.
#[repr(C)]
pub struct Instance<M: Model, V: Version> {
    /// [`Version::INSTANCE_MAGIC`] while the instance lives.
    pub magic: u64,
    /// The instance name the master gave.
    pub name: CString,
    /// The master's environment, passed back to its logger.
    pub env: *mut c_void,
    /// The master's logger; None: the master passed none, so nothing is logged.
    pub logger: Option<V::Logger>,
    /// Whether it logs, and which categories.
    pub logging: LogSettings,
    /// The state-machine state.
    pub fsm: V::Fsm,
    /// The current time: the end of the last step, or where a discarded one stopped.
    pub time: f64,
    /// The start time of the experiment.
    pub start_time: f64,
    /// Its stop time, if defined.
    pub stop_time: Option<f64>,
    /// The last step discarded and the model cannot continue (fmi2Terminated).
    pub terminate_requested: bool,
    /// The model.
    pub model: M,
    /// The model as instantiation made it (Reset returns to it).
    pub initial: M::Snapshot,
}

impl<M: Model, V: Version> Instance<M, V> {
    /// An instance of `model`, logging `on` or off with every category.
    pub fn new(
        name: CString,
        env: *mut c_void,
        logger: Option<V::Logger>,
        on: bool,
        model: M,
    ) -> Self {
        Instance {
            magic: V::INSTANCE_MAGIC,
            name,
            env,
            logger,
            logging: LogSettings::new(on),
            fsm: V::INSTANTIATED,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            terminate_requested: false,
            initial: model.snapshot(),
            model,
        }
    }

    /// Back to the state right after instantiation (logging settings kept).
    pub fn reset(&mut self) {
        self.fsm = V::INSTANTIATED;
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.terminate_requested = false;
        if self.model.restore(&self.initial).is_err() {
            // A snapshot of the model itself always restores; never leave it half-reset.
            self.model = M::new();
        }
    }

    /// Whether a message of this category would be passed to the logger.
    #[inline]
    pub fn wants(&self, category: Category) -> bool {
        self.logger.is_some() && self.logging.wants(category)
    }

    /// Passes a message to the master's logger with this instance's name and environment.
    pub fn log(&self, status: V::Status, category: Category, message: &str) {
        if let Some(logger) = self.logger.filter(|_| self.wants(category)) {
            // SAFETY: logger and env are the master's, stored at instantiation.
            unsafe { V::emit(logger, self.env, &self.name, status, category, message) };
        }
    }

    /// Logs an error (always passed on).
    pub fn log_error(&self, message: &str) {
        self.log(V::ERROR, Category::StatusError, message);
    }
}

/// Logs an error of a failed instantiation, where no instance exists.
///
/// # Safety
/// `logger` and `env` are the master's.
pub unsafe fn log_failed_instantiation<V: Version>(
    logger: V::Logger,
    env: *mut c_void,
    name: &CStr,
    message: &str,
) {
    // SAFETY: as the caller promises.
    unsafe { V::emit(logger, env, name, V::ERROR, Category::StatusError, message) }
}
