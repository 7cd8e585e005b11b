//! What one FMI version's glue names: its status type, its states, its logger.

use std::ffi::{c_void, CStr};
use std::fmt::Debug;

use crate::log::Category;
use crate::model::vars::Kind;
use crate::model::Model;
use crate::snapshot::StateMachine;

/// The C types and names of one FMI version, for the shared glue.
pub trait Version: Sized + 'static {
    /// `fmi2Status` or `fmi3Status`.
    type Status: Copy + PartialEq + Debug;
    /// The co-simulation states of this version's glue.
    type Fsm: StateMachine;
    /// The master's logger function.
    type Logger: Copy;

    /// Written first in every live instance; cleared when freed (catches stale pointers).
    const INSTANCE_MAGIC: u64;
    /// The OK status.
    const OK: Self::Status;
    /// The Discard status.
    const DISCARD: Self::Status;
    /// The Error status.
    const ERROR: Self::Status;
    /// The Fatal status.
    const FATAL: Self::Status;
    /// The state right after instantiation.
    const INSTANTIATED: Self::Fsm;
    /// The state after an Error.
    const ERROR_STATE: Self::Fsm;
    /// The states before initialization ends (fixed parameters may be set), as a mask.
    const SETUP: u8;
    /// The name of a count argument in the messages of the argument checks (`nvr = 3`).
    const COUNT: &'static str;
    /// How the standard spells an FMU state (`FMUstate`, `FMUState`).
    const FMU_STATE: &'static str;

    /// The name of a row's type in this version (`Real`, `Float64`).
    fn type_name<M: Model>(kind: &Kind<M>) -> &'static str;

    /// Passes one message to the master's logger.
    ///
    /// # Safety
    /// `logger` and `env` are the master's, given at instantiation.
    unsafe fn emit(
        logger: Self::Logger,
        env: *mut c_void,
        name: &CStr,
        status: Self::Status,
        category: Category,
        message: &str,
    );
}
