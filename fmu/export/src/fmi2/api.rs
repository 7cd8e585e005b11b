//! The FMI 2.0 bodies that are not the shared glue's ([`crate::glue`], whose rules they follow):
//! fmi2Instantiate, the modes, Real and Integer get/set, fmi2DoStep and the status queries.
//! [`crate::export_fmi2!`] wraps them, and the shared ones, in `extern "C"` symbols.
//!
//! FMI 2.0 specifics: an fmi2Discard of fmi2DoStep puts the instance in the step-failed state
//! (getters, status queries, the FMU-state functions, fmi2Terminate, fmi2Reset and
//! fmi2FreeInstance work then).

use super::instance::{Fmi2, Fsm, Instance};
use super::types::fmi2Status::*;
use super::types::*;
use crate::glue::args::{non_null, slice, slice_mut};
use crate::glue::instance::log_failed_instantiation;
use crate::glue::modes::{advance, exit_initialization, set_times};
use crate::glue::table::{check_real, check_switch, lookup, set_all, wrong_type};
use crate::glue::{call, log_event, Fail, GlueError};
use crate::log::{chain, Category};
use crate::model::vars::Kind;
use crate::model::Model;
use std::ffi::{c_char, CStr};
use std::panic::catch_unwind;
use std::ptr;

type V = Fmi2;
type Fallible = Result<fmi2Status, Fail>;

/// The reasons only the FMI 2.0 glue gives.
#[derive(Debug, thiserror::Error)]
pub enum Fmi2Error {
    /// Model exchange asked for.
    #[error("fmuType {0}: this FMU supports co-simulation (fmi2CoSimulation = 1) only")]
    FmuType(fmi2Type),
    /// No GUID.
    #[error("the GUID must not be NULL")]
    NoGuid,
    /// A status query of a kind that does not exist.
    #[error("{0} is not an fmi2StatusKind")]
    NotStatusKind(fmi2StatusKind),
}

const INSTANTIATED: u8 = Fsm::Instantiated as u8;
const INITIALIZATION: u8 = Fsm::Initialization as u8;
const STEP_COMPLETE: u8 = Fsm::StepComplete as u8;
const TERMINATED: u8 = Fsm::Terminated as u8;
const ERROR: u8 = Fsm::Error as u8;
const STEP_FAILED: u8 = Fsm::StepFailed as u8;
const GETTERS: u8 = INITIALIZATION | STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR;
/// fmi2GetStatus, fmi2GetRealStatus, fmi2GetBooleanStatus: the states FMI 2.0 allows, and the
/// error state too (where the last step ended is worth knowing after fmi2Error).
const STATUS: u8 = STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR;
const SETTERS: u8 = INSTANTIATED | INITIALIZATION | STEP_COMPLETE;

// ---------------------------------------------------------------------------------------------
// Creation

/// fmi2Instantiate: a co-simulation instance of the model [`Model::instantiate`] gives.
///
/// # Safety
/// Pointers as the FMI 2.0 standard defines them for fmi2Instantiate.
pub unsafe fn instantiate<M: Model>(
    name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let result = catch_unwind(|| {
        if functions.is_null() {
            return ptr::null_mut();
        }
        // SAFETY: non-NULL, provided by the master.
        let f = unsafe { *functions };
        let Some(logger) = f.logger else {
            return ptr::null_mut();
        };
        let env = f.componentEnvironment;
        // SAFETY: NUL-terminated strings from the master.
        let name = (!name.is_null()).then(|| unsafe { CStr::from_ptr(name) }.to_owned());
        let log_name = name.clone().unwrap_or_default();
        let fail = |e: &(dyn std::error::Error + 'static)| {
            let msg = format!("fmi2Instantiate: {}", chain(e));
            // SAFETY: the master's logger and environment.
            unsafe { log_failed_instantiation::<V>(logger, env, &log_name, &msg) };
            ptr::null_mut()
        };
        let Some(name) = name.filter(|n| !n.is_empty()) else {
            return fail(&GlueError::NoName);
        };
        if fmu_type != fmi2CoSimulation {
            return fail(&Fmi2Error::FmuType(fmu_type));
        }
        if guid.is_null() {
            return fail(&Fmi2Error::NoGuid);
        }
        // SAFETY: NUL-terminated string from the master.
        let guid = unsafe { CStr::from_ptr(guid) }.to_string_lossy();
        // SAFETY: NUL-terminated string from the master (or NULL).
        let resources = (!resource_location.is_null())
            .then(|| unsafe { CStr::from_ptr(resource_location) }.to_string_lossy())
            .and_then(|uri| super::starts::resources_dir(&uri));
        let model = match M::instantiate(&guid, resources.as_deref()) {
            Ok(m) => m,
            Err(e) => return fail(&e),
        };
        let inst = Box::new(Instance::<M>::new(
            name,
            env,
            Some(logger),
            logging_on != 0,
            model,
        ));
        log_event(&inst, || {
            format!("fmi2Instantiate: {} ({guid})", M::MODEL_IDENTIFIER)
        });
        Box::into_raw(inst) as fmi2Component
    });
    result.unwrap_or(ptr::null_mut())
}

// ---------------------------------------------------------------------------------------------
// Modes

/// fmi2SetupExperiment: the start and stop time (the tolerance is not used).
pub fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    call::<M, V>(c, "fmi2SetupExperiment", INSTANTIATED, |inst| {
        set_times(inst, start_time, stop_time_defined != 0, stop_time)?;
        log_event(inst, || {
            format!(
                "fmi2SetupExperiment: start {start_time}, stop {:?}",
                inst.stop_time
            )
        });
        Ok(fmi2OK)
    })
}

/// fmi2EnterInitializationMode.
pub fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M, V>(c, "fmi2EnterInitializationMode", INSTANTIATED, |inst| {
        inst.fsm = Fsm::Initialization;
        log_event(inst, || "fmi2EnterInitializationMode".into());
        Ok(fmi2OK)
    })
}

/// fmi2ExitInitializationMode: the model checks its parameters.
pub fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M, V>(c, "fmi2ExitInitializationMode", INITIALIZATION, |inst| {
        exit_initialization(inst, Fsm::StepComplete)?;
        log_event(inst, || "fmi2ExitInitializationMode".into());
        Ok(fmi2OK)
    })
}

/// fmi2Terminate.
pub fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M, V>(c, "fmi2Terminate", STEP_COMPLETE | STEP_FAILED, |inst| {
        inst.fsm = Fsm::Terminated;
        log_event(inst, || "fmi2Terminate".into());
        Ok(fmi2OK)
    })
}

/// fmi2Reset: back to the model fmi2Instantiate made.
pub fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M, V>(c, "fmi2Reset", crate::glue::ANY, |inst| {
        inst.reset();
        log_event(inst, || "fmi2Reset".into());
        Ok(fmi2OK)
    })
}

// ---------------------------------------------------------------------------------------------
// Get and set

/// fmi2GetReal.
///
/// # Safety
/// FMI 2.0 pointer rules (arrays of length `nvr`).
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    call::<M, V>(c, "fmi2GetReal", GETTERS, |inst| {
        // SAFETY: the master passes arrays of length nvr.
        let vrs = unsafe { slice::<V, _>(vr, nvr, "vr") }?;
        // SAFETY: as above.
        let values = unsafe { slice_mut::<V, _>(value, nvr, "value") }?;
        for (&r, out) in vrs.iter().zip(values.iter_mut()) {
            let var = lookup::<M>(r)?;
            match &var.kind {
                Kind::Real { get, .. } => *out = get(&inst.model),
                _ => return Err(wrong_type::<M, V>(var, "Real")),
            }
        }
        Ok(fmi2OK)
    })
}

/// fmi2GetInteger: the switches.
///
/// # Safety
/// FMI 2.0 pointer rules (arrays of length `nvr`).
pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    call::<M, V>(c, "fmi2GetInteger", GETTERS, |inst| {
        // SAFETY: the master passes arrays of length nvr.
        let vrs = unsafe { slice::<V, _>(vr, nvr, "vr") }?;
        // SAFETY: as above.
        let values = unsafe { slice_mut::<V, _>(value, nvr, "value") }?;
        for (&r, out) in vrs.iter().zip(values.iter_mut()) {
            let var = lookup::<M>(r)?;
            match &var.kind {
                Kind::Switch { get, .. } => *out = get(&inst.model),
                _ => return Err(wrong_type::<M, V>(var, "Integer or Enumeration")),
            }
        }
        Ok(fmi2OK)
    })
}

/// Getters and setters of the types the model has no variable of (Boolean, String): every
/// value reference is unknown or of another type; the values are checked, never read or written.
///
/// # Safety
/// FMI 2.0 pointer rules (arrays of length `nvr`).
pub unsafe fn none_of_type<M: Model>(
    c: fmi2Component,
    func: &str,
    setter: bool,
    type_name: &'static str,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const (),
) -> fmi2Status {
    let allowed = if setter { SETTERS } else { GETTERS };
    call::<M, V>(c, func, allowed, |_| {
        // SAFETY: the master passes arrays of length nvr.
        let vrs = unsafe { slice::<V, _>(vr, nvr, "vr") }?;
        // SAFETY: as above.
        unsafe { slice::<V, _>(value, nvr, "value") }?;
        match vrs.first() {
            None => Ok(fmi2OK),
            Some(&r) => Err(wrong_type::<M, V>(lookup::<M>(r)?, type_name)),
        }
    })
}

/// fmi2SetReal: all values checked, then set; none when the model rejects one.
///
/// # Safety
/// FMI 2.0 pointer rules (arrays of length `nvr`).
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    call::<M, V>(c, "fmi2SetReal", SETTERS, |inst| {
        // SAFETY: the master passes arrays of length nvr.
        let vrs = unsafe { slice::<V, _>(vr, nvr, "vr") }?;
        // SAFETY: as above.
        let values = unsafe { slice::<V, _>(value, nvr, "value") }?;
        set_all(inst, vrs, values, lookup::<M>, |var, v| {
            check_real::<M, V>(var, v, "Real")
        })
    })
}

/// fmi2SetInteger: the switches, each to one of its items.
///
/// # Safety
/// FMI 2.0 pointer rules (arrays of length `nvr`).
pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    call::<M, V>(c, "fmi2SetInteger", SETTERS, |inst| {
        // SAFETY: the master passes arrays of length nvr.
        let vrs = unsafe { slice::<V, _>(vr, nvr, "vr") }?;
        // SAFETY: as above.
        let values = unsafe { slice::<V, _>(value, nvr, "value") }?;
        set_all(inst, vrs, values, lookup::<M>, |var, v: i32| {
            check_switch::<M, V>(var, i64::from(v), "Integer or Enumeration")
        })
    })
}

// ---------------------------------------------------------------------------------------------
// Co-simulation

/// fmi2DoStep: a discarded step puts the instance in the step-failed state.
pub fn do_step<M: Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_set_fmu_state_prior: fmi2Boolean,
) -> fmi2Status {
    call::<M, V>(c, "fmi2DoStep", STEP_COMPLETE, |inst| {
        let Some(d) = advance(inst, "fmi2DoStep", t, h)? else {
            return Ok(fmi2OK);
        };
        inst.fsm = Fsm::StepFailed;
        let what = if d.terminate {
            "the model cannot continue"
        } else {
            "a smaller step may succeed"
        };
        let msg = format!(
            "fmi2DoStep: step from {t} discarded at {} ({what}): {}",
            inst.time, d.reason
        );
        inst.log(fmi2Discard, Category::StatusDiscard, &msg);
        Ok(fmi2Discard)
    })
}

/// The name of a valid `fmi2StatusKind`; other values are rejected (instance unchanged).
fn status_kind(kind: fmi2StatusKind) -> Result<&'static str, Fail> {
    const NAMES: [(fmi2StatusKind, &str); 4] = [
        (fmi2DoStepStatus, "fmi2DoStepStatus"),
        (fmi2PendingStatus, "fmi2PendingStatus"),
        (fmi2LastSuccessfulTime, "fmi2LastSuccessfulTime"),
        (fmi2Terminated, "fmi2Terminated"),
    ];
    NAMES
        .iter()
        .find(|(k, _)| *k == kind)
        .map(|(_, name)| *name)
        .ok_or_else(|| Fail::reject(Fmi2Error::NotStatusKind(kind)))
}

/// fmi2Discard, as FMI 2.0 defines it for status this slave cannot give (instance unchanged).
fn unavailable<M: Model>(inst: &Instance<M>, func: &str, kind: &str, why: &str) -> Fallible {
    let msg = format!("{func}: {kind} is not available: {why}");
    inst.log(fmi2Discard, Category::StatusDiscard, &msg);
    Ok(fmi2Discard)
}

/// fmi2GetStatus: never available (fmi2DoStep is synchronous).
///
/// # Safety
/// `value` points to writable memory.
pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    call::<M, V>(c, "fmi2GetStatus", STATUS, |inst| {
        let name = status_kind(kind)?;
        non_null(value, "value")?;
        let why = if kind == fmi2DoStepStatus || kind == fmi2PendingStatus {
            "fmi2DoStep never returns fmi2Pending"
        } else {
            "it is not an fmi2Status"
        };
        unavailable(inst, "fmi2GetStatus", name, why)
    })
}

/// fmi2GetRealStatus: fmi2LastSuccessfulTime.
///
/// # Safety
/// `value` points to writable memory.
pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    call::<M, V>(c, "fmi2GetRealStatus", STATUS, |inst| {
        let name = status_kind(kind)?;
        non_null(value, "value")?;
        if kind != fmi2LastSuccessfulTime {
            return unavailable(inst, "fmi2GetRealStatus", name, "it is not a Real status");
        }
        // SAFETY: checked non-NULL. The end of the last step, or where a discarded one stopped.
        unsafe { *value = inst.time };
        Ok(fmi2OK)
    })
}

/// fmi2GetBooleanStatus: fmi2Terminated.
///
/// # Safety
/// `value` points to writable memory.
pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    call::<M, V>(c, "fmi2GetBooleanStatus", STATUS, |inst| {
        let name = status_kind(kind)?;
        non_null(value, "value")?;
        if kind != fmi2Terminated {
            return unavailable(
                inst,
                "fmi2GetBooleanStatus",
                name,
                "it is not a Boolean status",
            );
        }
        // SAFETY: checked non-NULL.
        unsafe { *value = fmi2Boolean::from(inst.terminate_requested) };
        Ok(fmi2OK)
    })
}

/// The strings of fmi2GetTypesPlatform and fmi2GetVersion.
pub const TYPES_PLATFORM: &CStr = c"default";
/// See [`TYPES_PLATFORM`].
pub const VERSION: &CStr = c"2.0";

/// A pointer to a static string, for the C ABI.
pub fn static_str(s: &'static CStr) -> *const c_char {
    s.as_ptr()
}
