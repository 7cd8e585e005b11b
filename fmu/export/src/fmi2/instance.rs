//! The FMI 2.0 side of the shared instance: its states, its logger and its [`Version`].

use super::types::*;
use crate::glue::{self, Version};
use crate::log::Category;
use crate::model::vars::Kind;
use crate::model::Model;
use crate::snapshot::StateMachine;
use std::ffi::{c_void, CStr, CString};

/// The instance behind an `fmi2Component`.
pub type Instance<M> = glue::Instance<M, Fmi2>;

/// The FMI 2.0 co-simulation states (each a bit, so that a call can name the states it allows).
/// `StepFailed` follows an fmi2Discard of fmi2DoStep (the FMI 2.0 state "slaveStepFailed").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Fsm {
    /// After fmi2Instantiate and fmi2Reset.
    Instantiated = 1,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    Initialization = 2,
    /// Stepping.
    StepComplete = 4,
    /// After fmi2Terminate.
    Terminated = 8,
    /// After fmi2Error.
    Error = 16,
    /// After an fmi2Discard of fmi2DoStep.
    StepFailed = 32,
}

impl StateMachine for Fsm {
    const LIVE_MAGIC: u64 = 0x4649_4d32_5354_4154; // "FIM2STAT"
    const STATES: &'static [Fsm] = &[
        Fsm::Instantiated,
        Fsm::Initialization,
        Fsm::StepComplete,
        Fsm::Terminated,
        Fsm::Error,
        Fsm::StepFailed,
    ];
    const SERIAL_MAGIC: [u8; 8] = *b"RSFMI2ST";
    fn code(self) -> u8 {
        self as u8
    }
}

/// The master's `fmi2CallbackLogger`.
pub type Logger = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);

/// FMI 2.0 for the shared glue.
pub struct Fmi2;

impl Version for Fmi2 {
    type Status = fmi2Status;
    type Fsm = Fsm;
    type Logger = Logger;
    const INSTANCE_MAGIC: u64 = 0x4649_4d32_494e_5354; // "FIM2INST"
    const OK: fmi2Status = fmi2Status::fmi2OK;
    const DISCARD: fmi2Status = fmi2Status::fmi2Discard;
    const ERROR: fmi2Status = fmi2Status::fmi2Error;
    const FATAL: fmi2Status = fmi2Status::fmi2Fatal;
    const INSTANTIATED: Fsm = Fsm::Instantiated;
    const ERROR_STATE: Fsm = Fsm::Error;
    const SETUP: u8 = Fsm::Instantiated as u8 | Fsm::Initialization as u8;
    const COUNT: &'static str = "nvr";
    const FMU_STATE: &'static str = "FMUstate";

    fn type_name<M: Model>(kind: &Kind<M>) -> &'static str {
        match kind {
            Kind::Real { .. } => "Real",
            Kind::Switch { .. } => "Integer",
        }
    }

    /// The text goes as the format string with `%` escaped (no variadic arguments), so loggers
    /// that format and loggers that print it both show it right. Never passes fmi2Pending
    /// (some importers abort on it).
    unsafe fn emit(
        logger: Logger,
        env: *mut c_void,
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
        let cat = category.name();
        // SAFETY: the master gave us this logger for exactly this use; every string is
        // NUL-terminated.
        unsafe { logger(env, name.as_ptr(), status, cat.as_ptr(), text.as_ptr()) }
    }
}
