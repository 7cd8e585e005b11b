//! Test support: FMI 2.0 callbacks whose logger records every message (also included by the
//! model crates' tests, `#[path]`), and the glue's C types.
#![allow(dead_code)]

pub use fmu_export::fmi2::types::fmi2Status::{self, *};
pub use fmu_export::fmi2::types::*;
use std::ffi::{c_char, c_int, c_void, CStr};
use std::sync::Mutex;

#[derive(Clone, Debug)]
pub struct Entry {
    pub env: usize,
    pub name: String,
    pub status: c_int,
    pub category: String,
    pub message: String,
}

#[derive(Default)]
pub struct Log {
    pub entries: Mutex<Vec<Entry>>,
}

unsafe fn text(p: *const c_char) -> String {
    if p.is_null() {
        "<NULL>".into()
    } else {
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

unsafe extern "C" fn capture(
    env: *mut c_void,
    name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let log = unsafe { &*(env as *const Log) };
    let entry = unsafe {
        Entry {
            env: env as usize,
            name: text(name),
            status,
            category: text(category),
            message: text(message).replace("%%", "%"),
        }
    };
    log.entries.lock().unwrap().push(entry);
}

/// Callbacks whose logger appends to `log` (passed as componentEnvironment).
pub fn callbacks(log: &Log) -> fmi2CallbackFunctions {
    type Fixed =
        unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);
    let fixed: Fixed = capture;
    // SAFETY: the FMU passes no variadic arguments (the message goes as the format string with
    // `%` escaped), and with none a non-variadic function with the same fixed parameters is
    // called correctly through a variadic pointer on the supported C ABIs (x86-64, AArch64).
    let logger = unsafe {
        std::mem::transmute::<
            Fixed,
            unsafe extern "C" fn(
                *mut c_void,
                *const c_char,
                fmi2Status,
                *const c_char,
                *const c_char,
                ...
            ),
        >(fixed)
    };
    fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut c_void,
    }
}
