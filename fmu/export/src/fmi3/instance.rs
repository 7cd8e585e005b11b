//! The FMI 3.0 side of the shared instance: its states, its logger and its [`Version`].

use super::types::*;
use crate::glue::{self, Version};
use crate::log::Category;
use crate::model::vars::Kind;
use crate::model::Model;
use crate::snapshot::StateMachine;
use std::ffi::{c_void, CStr, CString};

/// The instance behind an `fmi3Instance`.
pub type Instance<M> = glue::Instance<M, Fmi3>;

/// The FMI 3.0 co-simulation states this FMU has (no event mode, no configuration mode), each a
/// bit so that a call can name the states it allows. `StepDiscarded` follows an fmi3Discard of
/// fmi3DoStep that cannot continue (terminateSimulation = true).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Fsm {
    /// After instantiation and fmi3Reset.
    Instantiated = 1,
    /// Between fmi3EnterInitializationMode and fmi3ExitInitializationMode.
    Initialization = 2,
    /// Stepping.
    StepMode = 4,
    /// After fmi3Terminate.
    Terminated = 8,
    /// After fmi3Error.
    Error = 16,
    /// After an fmi3Discard of fmi3DoStep with terminateSimulation.
    StepDiscarded = 32,
}

impl StateMachine for Fsm {
    const LIVE_MAGIC: u64 = 0x4649_4d33_5354_4154; // "FIM3STAT"
    const STATES: &'static [Fsm] = &[
        Fsm::Instantiated,
        Fsm::Initialization,
        Fsm::StepMode,
        Fsm::Terminated,
        Fsm::Error,
        Fsm::StepDiscarded,
    ];
    const SERIAL_MAGIC: [u8; 8] = *b"RSFMI3ST";
    fn code(self) -> u8 {
        self as u8
    }
}

/// The master's `fmi3LogMessageCallback`.
pub type Logger = unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);

/// FMI 3.0 for the shared glue.
pub struct Fmi3;

impl Version for Fmi3 {
    type Status = fmi3Status;
    type Fsm = Fsm;
    type Logger = Logger;
    const INSTANCE_MAGIC: u64 = 0x4649_4d33_494e_5354; // "FIM3INST"
    const OK: fmi3Status = fmi3Status::fmi3OK;
    const DISCARD: fmi3Status = fmi3Status::fmi3Discard;
    const ERROR: fmi3Status = fmi3Status::fmi3Error;
    const FATAL: fmi3Status = fmi3Status::fmi3Fatal;
    const INSTANTIATED: Fsm = Fsm::Instantiated;
    const ERROR_STATE: Fsm = Fsm::Error;
    const SETUP: u8 = Fsm::Instantiated as u8 | Fsm::Initialization as u8;
    const COUNT: &'static str = "n";
    const FMU_STATE: &'static str = "FMUState";

    fn type_name<M: Model>(kind: &Kind<M>) -> &'static str {
        match kind {
            Kind::Real { .. } => "Float64",
            Kind::Switch { .. } => "Enumeration",
        }
    }

    /// Passes `instanceName: message` (FMI 3.0 passes no instance name).
    unsafe fn emit(
        logger: Logger,
        env: *mut c_void,
        name: &CStr,
        status: fmi3Status,
        category: Category,
        message: &str,
    ) {
        let text = format!("{}: {message}", name.to_string_lossy()).replace('\0', "");
        let text = CString::new(text).unwrap_or_default();
        // SAFETY: the master's logger and environment, given at instantiation.
        unsafe { logger(env, status, category.name().as_ptr(), text.as_ptr()) }
    }
}
