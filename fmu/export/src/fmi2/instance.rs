//! The instance behind an `fmi2Component`: FSM, time, logging, and the model.

use super::model::Model;
use super::types::*;
use std::ffi::{CStr, CString};

/// Written first in every live instance; cleared when freed (catches stale pointers early).
pub const INSTANCE_MAGIC: u64 = 0x4649_4d32_494e_5354; // "FIM2INST"

/// The FMI 2.0 co-simulation states (each a bit, so that a call can name the states it allows).
/// `StepFailed` follows an fmi2Discard of fmi2DoStep (the FMI 2.0 state "slaveStepFailed").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Fsm {
    Instantiated = 1,
    Initialization = 2,
    StepComplete = 4,
    Terminated = 8,
    Error = 16,
    StepFailed = 32,
}

impl Fsm {
    pub fn code(self) -> u8 {
        self as u8
    }
    pub fn from_code(code: u8) -> Option<Self> {
        [
            Fsm::Instantiated,
            Fsm::Initialization,
            Fsm::StepComplete,
            Fsm::Terminated,
            Fsm::Error,
            Fsm::StepFailed,
        ]
        .into_iter()
        .find(|s| s.code() == code)
    }
}

/// Log categories declared in modelDescription.xml (`logAll` switches on every other one).
pub const CATEGORIES: [(&str, &str); 6] = [
    ("logEvents", "Calls of the FMI functions and mode changes"),
    ("logStatusWarning", "Messages with status fmi2Warning"),
    ("logStatusDiscard", "Messages with status fmi2Discard"),
    (
        "logStatusError",
        "Messages with status fmi2Error (always logged)",
    ),
    (
        "logStatusFatal",
        "Messages with status fmi2Fatal (always logged)",
    ),
    ("logAll", "Every message"),
];
pub(crate) const CATEGORY_NAMES: [&CStr; CATEGORIES.len()] = [
    c"logEvents",
    c"logStatusWarning",
    c"logStatusDiscard",
    c"logStatusError",
    c"logStatusFatal",
    c"logAll",
];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    Events = 0,
    StatusWarning = 1,
    StatusDiscard = 2,
    StatusError = 3,
    StatusFatal = 4,
}

/// Index of `logAll` in [`CATEGORIES`].
pub(crate) const LOG_ALL: usize = CATEGORIES.len() - 1;

pub type Logger = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);

#[repr(C)]
pub struct Instance<M: Model> {
    pub magic: u64,
    pub name: CString,
    pub env: fmi2ComponentEnvironment,
    pub logger: Logger,
    pub logging_on: bool,
    pub categories: [bool; CATEGORIES.len()],
    pub fsm: Fsm,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    /// fmi2Terminated status: the last fmi2DoStep discarded and the model cannot continue.
    pub terminate_requested: bool,
    pub model: M,
    /// The model as fmi2Instantiate made it.
    pub initial: M::Snapshot,
}

impl<M: Model> Instance<M> {
    /// An instance of `model` (from [`Model::instantiate`]; fmi2Reset returns to it).
    pub fn new(
        name: CString,
        env: fmi2ComponentEnvironment,
        logger: Logger,
        on: bool,
        model: M,
    ) -> Self {
        Instance {
            magic: INSTANCE_MAGIC,
            name,
            env,
            logger,
            logging_on: on,
            categories: [on; CATEGORIES.len()],
            fsm: Fsm::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            terminate_requested: false,
            initial: model.snapshot(),
            model,
        }
    }

    /// Back to the state right after fmi2Instantiate (logging settings kept).
    pub fn reset(&mut self) {
        self.fsm = Fsm::Instantiated;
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
        match category {
            Category::StatusError | Category::StatusFatal => true,
            _ => {
                self.logging_on && (self.categories[category as usize] || self.categories[LOG_ALL])
            }
        }
    }

    /// Passes a message to the master's logger with this instance's name and environment.
    pub fn log(&self, status: fmi2Status, category: Category, message: &str) {
        if self.wants(category) {
            // SAFETY: logger and env are the master's, stored at fmi2Instantiate.
            unsafe { call_logger(self.logger, self.env, &self.name, status, category, message) };
        }
    }

    pub fn log_error(&self, message: &str) {
        self.log(fmi2Status::fmi2Error, Category::StatusError, message);
    }

    /// fmi2SetDebugLogging; `names` = None sets every category.
    pub fn set_debug_logging(&mut self, on: bool, names: Option<&[&CStr]>) -> Result<(), String> {
        self.logging_on = on;
        match names {
            None => self.categories = [on; CATEGORIES.len()],
            Some(names) => {
                for name in names {
                    let k = CATEGORY_NAMES
                        .iter()
                        .position(|c| c == name)
                        .ok_or_else(|| {
                            format!("fmi2SetDebugLogging: unknown log category {name:?}")
                        })?;
                    self.categories[k] = on;
                }
            }
        }
        Ok(())
    }
}

/// Calls an FMI logger. The text goes as the format string with `%` escaped (no variadic
/// arguments), so loggers that format and loggers that print it both show it right.
/// Never passes fmi2Pending (some importers abort on it).
///
/// # Safety
/// `logger` and `env` are the master's, from its `fmi2CallbackFunctions`.
pub unsafe fn call_logger(
    logger: Logger,
    env: fmi2ComponentEnvironment,
    name: &CStr,
    status: fmi2Status,
    category: Category,
    message: &str,
) {
    let status = if status == fmi2Status::fmi2Pending {
        fmi2Status::fmi2Warning
    } else {
        status
    };
    let escaped: String = message
        .chars()
        .filter(|&c| c != '\0')
        .flat_map(|c| if c == '%' { vec!['%', '%'] } else { vec![c] })
        .collect();
    let text = CString::new(escaped).unwrap_or_default();
    let cat = CATEGORY_NAMES[category as usize];
    // SAFETY: the master gave us this logger for exactly this use; every string is NUL-terminated.
    unsafe { logger(env, name.as_ptr(), status, cat.as_ptr(), text.as_ptr()) }
}
