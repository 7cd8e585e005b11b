//! The C types of the FMI 2.0 headers (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`).
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use std::ffi::{c_char, c_int, c_uint, c_void};

/// An instance handle (our `Instance`).
pub type fmi2Component = *mut c_void;
/// The master's pointer passed back to its callbacks.
pub type fmi2ComponentEnvironment = *mut c_void;
/// An FMU state handle (our `Snapshot`).
pub type fmi2FMUstate = *mut c_void;
/// A value reference.
pub type fmi2ValueReference = c_uint;
/// A Real value.
pub type fmi2Real = f64;
/// An Integer (and Enumeration) value.
pub type fmi2Integer = c_int;
/// A Boolean value: an int, `fmi2True` or `fmi2False`.
pub type fmi2Boolean = c_int;
/// A character of a string.
pub type fmi2Char = c_char;
/// A NUL-terminated string.
pub type fmi2String = *const fmi2Char;
/// A byte of a serialized FMU state.
pub type fmi2Byte = c_char;

/// `fmi2Boolean` true.
pub const fmi2True: fmi2Boolean = 1;
/// `fmi2Boolean` false.
pub const fmi2False: fmi2Boolean = 0;

/// `fmi2Type` (an input, so kept as a plain int and matched).
pub type fmi2Type = c_int;
/// `fmi2Type` of model exchange.
pub const fmi2ModelExchange: fmi2Type = 0;
/// `fmi2Type` of co-simulation.
pub const fmi2CoSimulation: fmi2Type = 1;

/// `fmi2StatusKind` (an input, so kept as a plain int and matched).
pub type fmi2StatusKind = c_int;
/// The status of an asynchronous fmi2DoStep.
pub const fmi2DoStepStatus: fmi2StatusKind = 0;
/// The text of a pending fmi2DoStep.
pub const fmi2PendingStatus: fmi2StatusKind = 1;
/// Where the last fmi2DoStep ended.
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
/// Whether the slave cannot continue.
pub const fmi2Terminated: fmi2StatusKind = 3;

/// `fmi2Status`: only ever produced by this library, so a Rust enum is sound.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum fmi2Status {
    /// Success.
    fmi2OK = 0,
    /// Success with a warning.
    fmi2Warning = 1,
    /// The step (or query) was not done.
    fmi2Discard = 2,
    /// The call failed; the instance is in the error state unless the call was only rejected.
    fmi2Error = 3,
    /// The instance cannot be used any more.
    fmi2Fatal = 4,
    /// An asynchronous step is running (never returned here).
    fmi2Pending = 5,
}

/// The master's logger (variadic: the message is a format string).
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    ),
>;
/// The master's allocator (not used).
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
/// The master's deallocator (not used).
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
/// The master's callback of an asynchronous step (not used).
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>;

/// The callbacks the master passes to fmi2Instantiate.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct fmi2CallbackFunctions {
    /// The logger (required).
    pub logger: fmi2CallbackLogger,
    /// Allocation (not used).
    pub allocateMemory: fmi2CallbackAllocateMemory,
    /// Deallocation (not used).
    pub freeMemory: fmi2CallbackFreeMemory,
    /// Asynchronous steps (not used).
    pub stepFinished: fmi2StepFinished,
    /// Passed back to the logger.
    pub componentEnvironment: fmi2ComponentEnvironment,
}
