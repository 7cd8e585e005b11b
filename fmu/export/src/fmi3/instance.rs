//! The instance behind an `fmi3Instance`: FSM, time, logging, and the model.

use super::types::*;
use crate::fmi2::instance::{Category, CATEGORIES, CATEGORY_NAMES, LOG_ALL};
use crate::fmi2::Model;
use crate::snapshot::StateMachine;
use std::ffi::{CStr, CString};

/// Written first in every live instance; cleared when freed (catches stale pointers early).
pub const INSTANCE_MAGIC: u64 = 0x4649_4d33_494e_5354; // "FIM3INST"

/// The FMI 3.0 co-simulation states this FMU has (no event mode, no configuration mode), each a
/// bit so that a call can name the states it allows. `StepDiscarded` follows an fmi3Discard of
/// fmi3DoStep that cannot continue (terminateSimulation = true).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Fsm {
    Instantiated = 1,
    Initialization = 2,
    StepMode = 4,
    Terminated = 8,
    Error = 16,
    StepDiscarded = 32,
}

impl StateMachine for Fsm {
    const LIVE_MAGIC: u64 = 0x4649_4d33_5354_4154; // "FIM3STAT"
    const SERIAL_MAGIC: [u8; 8] = *b"RSFMI3ST";
    fn code(self) -> u8 {
        self as u8
    }
    fn from_code(code: u8) -> Option<Self> {
        [
            Fsm::Instantiated,
            Fsm::Initialization,
            Fsm::StepMode,
            Fsm::Terminated,
            Fsm::Error,
            Fsm::StepDiscarded,
        ]
        .into_iter()
        .find(|s| s.code() == code)
    }
}

pub type Logger = unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);

#[repr(C)]
pub struct Instance<M: Model> {
    pub magic: u64,
    pub name: CString,
    pub env: fmi3InstanceEnvironment,
    /// None: the master passed no logMessage, so nothing is logged.
    pub logger: Option<Logger>,
    pub logging_on: bool,
    pub categories: [bool; CATEGORIES.len()],
    pub fsm: Fsm,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub model: M,
}

impl<M: Model> Instance<M> {
    pub fn new(
        name: CString,
        env: fmi3InstanceEnvironment,
        logger: Option<Logger>,
        on: bool,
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
            model: M::new(),
        }
    }

    /// Back to the state right after instantiation (logging settings kept).
    pub fn reset(&mut self) {
        self.fsm = Fsm::Instantiated;
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.model = M::new();
    }

    /// Whether a message of this category would be passed to the logger.
    #[inline]
    pub fn wants(&self, category: Category) -> bool {
        self.logger.is_some()
            && match category {
                Category::StatusError | Category::StatusFatal => true,
                _ => {
                    self.logging_on
                        && (self.categories[category as usize] || self.categories[LOG_ALL])
                }
            }
    }

    /// Passes `instanceName: message` to the master's logger (FMI 3.0 passes no instance name).
    pub fn log(&self, status: fmi3Status, category: Category, message: &str) {
        if !self.wants(category) {
            return;
        }
        if let Some(logger) = self.logger {
            let text = format!("{}: {message}", self.name.to_string_lossy()).replace('\0', "");
            let text = CString::new(text).unwrap_or_default();
            let cat = CATEGORY_NAMES[category as usize];
            // SAFETY: the master's logger and environment, given at instantiation.
            unsafe { logger(self.env, status, cat.as_ptr(), text.as_ptr()) }
        }
    }

    pub fn log_error(&self, message: &str) {
        self.log(fmi3Status::fmi3Error, Category::StatusError, message);
    }

    /// fmi3SetDebugLogging; `names` = None sets every category.
    pub fn set_debug_logging(&mut self, on: bool, names: Option<&[&CStr]>) -> Result<(), String> {
        let mut categories = self.categories;
        match names {
            None => categories = [on; CATEGORIES.len()],
            Some(names) => {
                for name in names {
                    let k = CATEGORY_NAMES
                        .iter()
                        .position(|c| c == name)
                        .ok_or_else(|| format!("unknown log category {name:?}"))?;
                    categories[k] = on;
                }
            }
        }
        self.logging_on = on;
        self.categories = categories;
        Ok(())
    }
}
