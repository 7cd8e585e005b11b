//! The C types of the FMI 3.0 headers (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`) that the
//! glue uses. `fmi3Boolean` is C `bool` (one byte); it is read as a byte and any non-zero value
//! taken as true, so that a master passing another value cannot make it an invalid Rust `bool`.
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use std::ffi::{c_char, c_void};

/// An instance handle (our `Instance`).
pub type fmi3Instance = *mut c_void;
/// The master's pointer passed back to its callbacks.
pub type fmi3InstanceEnvironment = *mut c_void;
/// An FMU state handle (our `Snapshot`).
pub type fmi3FMUState = *mut c_void;
/// A value reference.
pub type fmi3ValueReference = u32;
/// A Float32 value.
pub type fmi3Float32 = f32;
/// A Float64 value.
pub type fmi3Float64 = f64;
/// An Int8 value.
pub type fmi3Int8 = i8;
/// A UInt8 value.
pub type fmi3UInt8 = u8;
/// An Int16 value.
pub type fmi3Int16 = i16;
/// A UInt16 value.
pub type fmi3UInt16 = u16;
/// An Int32 value.
pub type fmi3Int32 = i32;
/// A UInt32 value.
pub type fmi3UInt32 = u32;
/// An Int64 (and Enumeration) value.
pub type fmi3Int64 = i64;
/// A UInt64 value.
pub type fmi3UInt64 = u64;
/// A Boolean: C `bool`, read as a byte.
pub type fmi3Boolean = u8;
/// A character of a string.
pub type fmi3Char = c_char;
/// A NUL-terminated string.
pub type fmi3String = *const fmi3Char;
/// A byte of a binary or a serialized FMU state.
pub type fmi3Byte = u8;
/// A binary value.
pub type fmi3Binary = *const fmi3Byte;
/// A Clock value.
pub type fmi3Clock = u8;

/// `fmi3Boolean` true.
pub const fmi3True: fmi3Boolean = 1;
/// `fmi3Boolean` false.
pub const fmi3False: fmi3Boolean = 0;

/// `fmi3DependencyKind` and `fmi3IntervalQualifier` (only passed through as arrays).
pub type fmi3DependencyKind = i32;
/// `fmi3IntervalQualifier` (only passed through as arrays).
pub type fmi3IntervalQualifier = i32;

/// `fmi3Status`: only ever produced by this library, so a Rust enum is sound.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum fmi3Status {
    /// Success.
    fmi3OK = 0,
    /// Success with a warning.
    fmi3Warning = 1,
    /// The step was not completed.
    fmi3Discard = 2,
    /// The call failed; the instance is in the error state unless the call was only rejected.
    fmi3Error = 3,
    /// The instance cannot be used any more.
    fmi3Fatal = 4,
}

/// The master's logger.
pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String)>;
/// The master's intermediate-update callback (not used).
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        fmi3Float64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
>;
/// The master's clock callback (not used).
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
/// The master's preemption lock (not used).
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
/// The master's preemption unlock (not used).
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;
