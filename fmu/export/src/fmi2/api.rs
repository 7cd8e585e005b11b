//! Generic bodies of the FMI 2.0 functions: pointer and argument checks, the state machine,
//! table-driven get/set, FMU states. [`crate::export_fmi2!`] wraps them in `extern "C"` symbols.
//!
//! Rules: every body runs inside `catch_unwind` (a panic returns fmi2Fatal and never unwinds
//! into the master). A call in a state that does not allow it logs "illegal call sequence". Any
//! fmi2Error puts the instance in the error state (only getters, the FMU-state functions,
//! fmi2Reset and fmi2FreeInstance work then: a master may restart from a stored state with
//! fmi2SetFMUstate, which puts the instance back into the state the snapshot was taken in),
//! except for rejected queries of unsupported functions, which leave it as it was. Every error is logged, with the instance name and componentEnvironment.
//! An fmi2Discard of fmi2DoStep puts it in the step-failed state: getters, status queries, the
//! FMU-state functions, fmi2Terminate, fmi2Reset and fmi2FreeInstance work then.

use super::instance::*;
use super::model::{Model, StepEnd};
use super::state::{FmuState, STATE_MAGIC};
use super::types::fmi2Status::*;
use super::types::*;
use super::vars::{Causality, Kind, Variability, Variable};
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

pub enum Fail {
    /// The instance goes to the error state.
    Error(String),
    /// fmi2Error, the instance stays as it was (unsupported functions and queries).
    Reject(String),
}

impl From<String> for Fail {
    fn from(s: String) -> Self {
        Fail::Error(s)
    }
}

type Fallible = Result<fmi2Status, Fail>;

const INSTANTIATED: u8 = Fsm::Instantiated as u8;
const INITIALIZATION: u8 = Fsm::Initialization as u8;
const STEP_COMPLETE: u8 = Fsm::StepComplete as u8;
const TERMINATED: u8 = Fsm::Terminated as u8;
const ERROR: u8 = Fsm::Error as u8;
const STEP_FAILED: u8 = Fsm::StepFailed as u8;
const ANY: u8 = INSTANTIATED | INITIALIZATION | STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR;
const GETTERS: u8 = INITIALIZATION | STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR;
/// fmi2GetStatus, fmi2GetRealStatus, fmi2GetBooleanStatus: the states FMI 2.0 allows, and the
/// error state too (where the last step ended is worth knowing after fmi2Error).
const STATUS: u8 = STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR;
const SETTERS: u8 = INSTANTIATED | INITIALIZATION | STEP_COMPLETE;
/// The FMU-state functions (as in the Reference FMUs, the error state included: FMI 2.0 lets a
/// master restart from a formerly stored FMU state after fmi2Error).
const STATES: u8 = ANY;

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

fn instance_ptr<M: Model>(c: fmi2Component) -> Option<*mut Instance<M>> {
    let p = c as *mut Instance<M>;
    // SAFETY: a non-NULL component is one we returned from fmi2Instantiate (best-effort check
    // of the magic against stale or foreign pointers).
    (!p.is_null() && unsafe { (*p).magic } == INSTANCE_MAGIC).then_some(p)
}

/// Runs `body` on the instance behind `c` if its current state is one of `allowed`.
fn call<M: Model>(
    c: fmi2Component,
    func: &str,
    allowed: u8,
    body: impl FnOnce(&mut Instance<M>) -> Fallible,
) -> fmi2Status {
    let Some(p) = instance_ptr::<M>(c) else {
        return fmi2Error;
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: checked live instance; the master must not call one instance concurrently.
        let inst = unsafe { &mut *p };
        if inst.fsm.code() & allowed == 0 {
            inst.log_error(&format!(
                "{func}: illegal call sequence: not allowed in state {:?}",
                inst.fsm
            ));
            inst.fsm = Fsm::Error;
            return fmi2Error;
        }
        match body(inst) {
            Ok(status) => status,
            Err(Fail::Error(msg)) => {
                inst.log_error(&format!("{func}: {msg}"));
                inst.fsm = Fsm::Error;
                fmi2Error
            }
            Err(Fail::Reject(msg)) => {
                inst.log_error(&format!("{func}: {msg}"));
                fmi2Error
            }
        }
    }));
    result.unwrap_or_else(|payload| {
        let text = panic_text(payload.as_ref());
        let _ = catch_unwind(AssertUnwindSafe(|| {
            // SAFETY: as above; the panicking borrow has ended.
            let inst = unsafe { &mut *p };
            inst.fsm = Fsm::Error;
            let msg = format!("{func}: internal error (panic): {text}");
            inst.log(fmi2Fatal, Category::StatusFatal, &msg);
        }));
        fmi2Fatal
    })
}

/// A slice from a C array; NULL is an error unless `n` is 0.
unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], Fail> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(Fail::Error(format!(
            "argument {what} is NULL with nvr = {n}"
        )))
    } else {
        // SAFETY: the master passes arrays of length n.
        Ok(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], Fail> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(Fail::Error(format!(
            "argument {what} is NULL with nvr = {n}"
        )))
    } else {
        // SAFETY: the master passes arrays of length n.
        Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

fn non_null<T>(p: *const T, what: &str) -> Result<(), Fail> {
    if p.is_null() {
        Err(Fail::Error(format!("argument {what} must not be NULL")))
    } else {
        Ok(())
    }
}

fn lookup<M: Model>(vr: fmi2ValueReference) -> Result<&'static Variable<M>, Fail> {
    let vars = M::variables();
    vars.get(vr as usize)
        .filter(|v| v.vr == vr)
        .or_else(|| vars.iter().find(|v| v.vr == vr))
        .ok_or_else(|| Fail::Error(format!("unknown value reference {vr}")))
}

fn wrong_type<M>(var: &Variable<M>, wanted: &str) -> Fail {
    Fail::Error(format!(
        "variable {} (value reference {}) is of type {}, not {wanted}",
        var.name,
        var.vr,
        var.type_name()
    ))
}

/// Whether `var` may be set in state `fsm` (the call's mask already limits `fsm` to setters).
fn check_settable<M>(var: &Variable<M>, fsm: Fsm) -> Result<(), Fail> {
    match (var.causality, var.variability) {
        (Causality::Input, _) | (Causality::Parameter, Variability::Tunable) => Ok(()),
        (Causality::Parameter, Variability::Fixed) => {
            if matches!(fsm, Fsm::Instantiated | Fsm::Initialization) {
                Ok(())
            } else {
                Err(Fail::Error(format!(
                    "fixed parameter {} cannot be set after initialization",
                    var.name
                )))
            }
        }
        (causality, _) => Err(Fail::Error(format!(
            "variable {} ({}) cannot be set",
            var.name,
            causality.as_str()
        ))),
    }
}

fn log_event<M: Model>(inst: &Instance<M>, msg: impl FnOnce() -> String) {
    if inst.wants(Category::Events) {
        inst.log(fmi2OK, Category::Events, &msg());
    }
}

// ---------------------------------------------------------------------------------------------
// Creation, destruction, logging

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
        let fail = |msg: String| {
            let msg = format!("fmi2Instantiate: {msg}");
            // SAFETY: the master's logger and environment.
            unsafe {
                call_logger(
                    logger,
                    env,
                    &log_name,
                    fmi2Error,
                    Category::StatusError,
                    &msg,
                )
            };
            ptr::null_mut()
        };
        let Some(name) = name.filter(|n| !n.is_empty()) else {
            return fail("the instance name must not be NULL or empty".into());
        };
        if fmu_type != fmi2CoSimulation {
            return fail(format!(
                "fmuType {fmu_type}: this FMU supports co-simulation (fmi2CoSimulation = 1) only"
            ));
        }
        if guid.is_null() {
            return fail("the GUID must not be NULL".into());
        }
        // SAFETY: NUL-terminated string from the master.
        let guid = unsafe { CStr::from_ptr(guid) }.to_string_lossy();
        // SAFETY: NUL-terminated string from the master (or NULL).
        let resources = (!resource_location.is_null())
            .then(|| unsafe { CStr::from_ptr(resource_location) }.to_string_lossy())
            .and_then(|uri| super::starts::resources_dir(&uri));
        let model = match M::instantiate(&guid, resources.as_deref()) {
            Ok(m) => m,
            Err(msg) => return fail(msg),
        };
        let inst = Box::new(Instance::<M>::new(
            name,
            env,
            logger,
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

/// # Safety
/// `c` from fmi2Instantiate (or NULL), not used afterwards.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    let Some(p) = instance_ptr::<M>(c) else {
        return;
    };
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: live instance created by Box::into_raw in instantiate.
        unsafe {
            log_event(&*p, || "fmi2FreeInstance".into());
            (*p).magic = 0;
            drop(Box::from_raw(p));
        }
    }));
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    call::<M>(c, "fmi2SetDebugLogging", ANY, |inst| {
        let cats = unsafe { slice(categories, n, "categories") }.map_err(reject)?;
        let mut names = Vec::with_capacity(n);
        for &p in cats {
            non_null(p, "categories[k]").map_err(reject)?;
            // SAFETY: NUL-terminated string from the master.
            names.push(unsafe { CStr::from_ptr(p) });
        }
        let names = (n > 0).then_some(names.as_slice());
        inst.set_debug_logging(logging_on != 0, names)
            .map_err(Fail::Reject)?;
        Ok(fmi2OK)
    })
}

fn reject(f: Fail) -> Fail {
    match f {
        Fail::Error(m) | Fail::Reject(m) => Fail::Reject(m),
    }
}

// ---------------------------------------------------------------------------------------------
// Modes

pub fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    call::<M>(c, "fmi2SetupExperiment", INSTANTIATED, |inst| {
        if !start_time.is_finite() {
            return Err(format!("startTime {start_time} is not finite").into());
        }
        let stop = if stop_time_defined != 0 {
            if !stop_time.is_finite() || stop_time < start_time {
                return Err(format!("stopTime {stop_time} is not finite or < startTime").into());
            }
            Some(stop_time)
        } else {
            None
        };
        inst.start_time = start_time;
        inst.time = start_time;
        inst.stop_time = stop;
        log_event(inst, || {
            format!("fmi2SetupExperiment: start {start_time}, stop {stop:?}")
        });
        Ok(fmi2OK)
    })
}

pub fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, "fmi2EnterInitializationMode", INSTANTIATED, |inst| {
        inst.fsm = Fsm::Initialization;
        log_event(inst, || "fmi2EnterInitializationMode".into());
        Ok(fmi2OK)
    })
}

pub fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, "fmi2ExitInitializationMode", INITIALIZATION, |inst| {
        inst.model.exit_initialization()?;
        inst.fsm = Fsm::StepComplete;
        log_event(inst, || "fmi2ExitInitializationMode".into());
        Ok(fmi2OK)
    })
}

pub fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, "fmi2Terminate", STEP_COMPLETE | STEP_FAILED, |inst| {
        inst.fsm = Fsm::Terminated;
        log_event(inst, || "fmi2Terminate".into());
        Ok(fmi2OK)
    })
}

pub fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, "fmi2Reset", ANY, |inst| {
        inst.reset();
        log_event(inst, || "fmi2Reset".into());
        Ok(fmi2OK)
    })
}

// ---------------------------------------------------------------------------------------------
// Get and set

/// # Safety
/// FMI 2.0 pointer rules (arrays of length `nvr`).
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    call::<M>(c, "fmi2GetReal", GETTERS, |inst| {
        let vrs = unsafe { slice(vr, nvr, "vr") }?;
        let values = unsafe { slice_mut(value, nvr, "value") }?;
        for (&r, out) in vrs.iter().zip(values.iter_mut()) {
            let var = lookup::<M>(r)?;
            match &var.kind {
                Kind::Real { get, .. } => *out = get(&inst.model),
                _ => return Err(wrong_type(var, "Real")),
            }
        }
        Ok(fmi2OK)
    })
}

/// # Safety
/// FMI 2.0 pointer rules (arrays of length `nvr`).
pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    call::<M>(c, "fmi2GetInteger", GETTERS, |inst| {
        let vrs = unsafe { slice(vr, nvr, "vr") }?;
        let values = unsafe { slice_mut(value, nvr, "value") }?;
        for (&r, out) in vrs.iter().zip(values.iter_mut()) {
            let var = lookup::<M>(r)?;
            match &var.kind {
                Kind::Switch { get, .. } => *out = get(&inst.model),
                _ => return Err(wrong_type(var, "Integer or Enumeration")),
            }
        }
        Ok(fmi2OK)
    })
}

/// Checks every value reference of a type the model has no variable of.
fn none_of_type<M: Model>(vrs: &[fmi2ValueReference], type_name: &str) -> Fallible {
    match vrs.first() {
        None => Ok(fmi2OK),
        Some(&r) => Err(wrong_type(lookup::<M>(r)?, type_name)),
    }
}

/// # Safety
/// FMI 2.0 pointer rules (arrays of length `nvr`).
pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    call::<M>(c, "fmi2GetBoolean", GETTERS, |_| {
        let vrs = unsafe { slice(vr, nvr, "vr") }?;
        unsafe { slice_mut(value, nvr, "value") }?;
        none_of_type::<M>(vrs, "Boolean")
    })
}

/// # Safety
/// FMI 2.0 pointer rules (arrays of length `nvr`).
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    call::<M>(c, "fmi2GetString", GETTERS, |_| {
        let vrs = unsafe { slice(vr, nvr, "vr") }?;
        unsafe { slice_mut(value, nvr, "value") }?;
        none_of_type::<M>(vrs, "String")
    })
}

/// Sets `values` through the table: all checked first, then applied; if the model rejects one,
/// the model is rolled back so that nothing was set. (No allocation: this is on the hot path.)
fn set_all<M: Model, T: Copy>(
    inst: &mut Instance<M>,
    vrs: &[fmi2ValueReference],
    values: &[T],
    check: impl Fn(&'static Variable<M>, T) -> Result<Setter<M, T>, Fail>,
) -> Fallible {
    for (&r, &v) in vrs.iter().zip(values) {
        let var = lookup::<M>(r)?;
        check_settable(var, inst.fsm)?;
        check(var, v)?;
    }
    let backup = (vrs.len() > 1).then(|| inst.model.snapshot());
    for (&r, &v) in vrs.iter().zip(values) {
        let var = lookup::<M>(r)?;
        let set = check(var, v)?;
        if let Err(msg) = set(&mut inst.model, v) {
            if let Some(b) = &backup {
                inst.model.restore(b)?;
            }
            return Err(format!("{}: {msg}", var.name).into());
        }
    }
    Ok(fmi2OK)
}

use super::vars::Setter;

/// # Safety
/// FMI 2.0 pointer rules (arrays of length `nvr`).
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    call::<M>(c, "fmi2SetReal", SETTERS, |inst| {
        let vrs = unsafe { slice(vr, nvr, "vr") }?;
        let values = unsafe { slice(value, nvr, "value") }?;
        set_all(inst, vrs, values, |var, v: f64| {
            let Kind::Real { min, max, set, .. } = &var.kind else {
                return Err(wrong_type(var, "Real"));
            };
            let name = var.name;
            if !v.is_finite() {
                return Err(Fail::Error(format!("{name}: value {v} is not finite")));
            }
            if min.is_some_and(|m| v < m) || max.is_some_and(|m| v > m) {
                return Err(Fail::Error(format!(
                    "{name}: value {v} is outside [{}, {}]",
                    min.unwrap_or(f64::NEG_INFINITY),
                    max.unwrap_or(f64::INFINITY)
                )));
            }
            set.ok_or_else(|| Fail::Error(format!("{name} cannot be set")))
        })
    })
}

/// # Safety
/// FMI 2.0 pointer rules (arrays of length `nvr`).
pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    call::<M>(c, "fmi2SetInteger", SETTERS, |inst| {
        let vrs = unsafe { slice(vr, nvr, "vr") }?;
        let values = unsafe { slice(value, nvr, "value") }?;
        set_all(inst, vrs, values, |var, v: i32| match &var.kind {
            Kind::Switch {
                declared_type, set, ..
            } => {
                let items = M::INFO.enum_type(declared_type);
                if !items.items.iter().any(|item| item.value == v) {
                    return Err(Fail::Error(format!(
                        "{}: value {v} is not one of {}",
                        var.name,
                        items.listing()
                    )));
                }
                set.ok_or_else(|| Fail::Error(format!("{} cannot be set", var.name)))
            }
            _ => Err(wrong_type(var, "Integer or Enumeration")),
        })
    })
}

/// # Safety
/// FMI 2.0 pointer rules (arrays of length `nvr`).
pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    call::<M>(c, "fmi2SetBoolean", SETTERS, |_| {
        let vrs = unsafe { slice(vr, nvr, "vr") }?;
        unsafe { slice(value, nvr, "value") }?;
        none_of_type::<M>(vrs, "Boolean")
    })
}

/// # Safety
/// FMI 2.0 pointer rules (arrays of length `nvr`).
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    call::<M>(c, "fmi2SetString", SETTERS, |_| {
        let vrs = unsafe { slice(vr, nvr, "vr") }?;
        unsafe { slice(value, nvr, "value") }?;
        none_of_type::<M>(vrs, "String")
    })
}

// ---------------------------------------------------------------------------------------------
// Co-simulation

pub fn do_step<M: Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_set_fmu_state_prior: fmi2Boolean,
) -> fmi2Status {
    call::<M>(c, "fmi2DoStep", STEP_COMPLETE, |inst| {
        if !t.is_finite() {
            return Err(format!("currentCommunicationPoint {t} is not finite").into());
        }
        if !(h > 0.0 && h.is_finite()) {
            return Err(format!("communicationStepSize {h} is not positive and finite").into());
        }
        let last = inst.time;
        if (t - last).abs() > (1e-9 * last.abs()).max(1e-12) {
            return Err(format!(
                "currentCommunicationPoint {t} does not continue the last step, which ended at {last}"
            )
            .into());
        }
        let end = t + h;
        if !end.is_finite() {
            return Err(format!("the step from {t} by {h} ends beyond the largest time").into());
        }
        if let Some(stop) = inst.stop_time {
            if end > stop + (1e-9 * stop.abs()).max(1e-12) {
                return Err(format!("step to {end} goes past the stop time {stop}").into());
            }
        }
        log_event(inst, || format!("fmi2DoStep: t = {t}, h = {h}"));
        match inst.model.step(t, h)? {
            StepEnd::Complete => {
                inst.time = end;
                inst.terminate_requested = false;
                Ok(fmi2OK)
            }
            StepEnd::Discard(d) => {
                if !(0.0..=h).contains(&d.advanced) {
                    return Err(format!(
                        "the model discarded the step after advancing {} s, not within [0, {h}] s",
                        d.advanced
                    )
                    .into());
                }
                inst.time = if d.advanced == h { end } else { t + d.advanced };
                inst.terminate_requested = d.terminate;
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
            }
        }
    })
}

pub fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    unsupported::<M>(c, "fmi2CancelStep", "fmi2DoStep never returns fmi2Pending")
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
        .ok_or_else(|| Fail::Reject(format!("{kind} is not an fmi2StatusKind")))
}

/// fmi2Discard, as FMI 2.0 defines it for status this slave cannot give (instance unchanged).
fn unavailable<M: Model>(inst: &Instance<M>, func: &str, kind: &str, why: &str) -> Fallible {
    let msg = format!("{func}: {kind} is not available: {why}");
    inst.log(fmi2Discard, Category::StatusDiscard, &msg);
    Ok(fmi2Discard)
}

/// # Safety
/// `value` points to writable memory.
pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    call::<M>(c, "fmi2GetStatus", STATUS, |inst| {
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

/// # Safety
/// `value` points to writable memory.
pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    call::<M>(c, "fmi2GetRealStatus", STATUS, |inst| {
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

/// # Safety
/// `value` points to writable memory.
pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    call::<M>(c, "fmi2GetBooleanStatus", STATUS, |inst| {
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

/// A function this FMU does not support: logs and returns fmi2Error, instance unchanged.
pub fn unsupported<M: Model>(c: fmi2Component, func: &str, why: &str) -> fmi2Status {
    call::<M>(c, func, ANY, |_| {
        Err(Fail::Reject(format!("not supported: {why}")))
    })
}

// ---------------------------------------------------------------------------------------------
// FMU states

unsafe fn state_ref<'a, M: Model>(s: fmi2FMUstate) -> Result<&'a mut FmuState<M>, Fail> {
    let p = s as *mut FmuState<M>;
    // SAFETY: a non-NULL state is one this library allocated (best-effort magic check).
    if p.is_null() || unsafe { (*p).magic } != STATE_MAGIC {
        return Err(Fail::Error(
            "FMUstate is NULL or not a state of this FMU".into(),
        ));
    }
    Ok(unsafe { &mut *p })
}

/// # Safety
/// `state` points to an `fmi2FMUstate` that is NULL or from this library.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    call::<M>(c, "fmi2GetFMUstate", STATES, |inst| {
        non_null(state, "FMUstate")?;
        let snapshot = FmuState::capture(inst);
        // SAFETY: checked non-NULL; *state is NULL (new state) or one of ours (updated in place).
        unsafe {
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snapshot)) as fmi2FMUstate;
            } else {
                *state_ref::<M>(*state)? = snapshot;
            }
        }
        Ok(fmi2OK)
    })
}

/// # Safety
/// `state` NULL or from this library.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    call::<M>(c, "fmi2SetFMUstate", STATES, |inst| {
        let s = unsafe { state_ref::<M>(state) }?;
        // Also restores the FSM state of the snapshot (e.g. step complete after an error).
        s.restore(inst)?;
        inst.terminate_requested = false; // fmi2Terminated describes the last fmi2DoStep only
        log_event(inst, || format!("fmi2SetFMUstate: t = {}", inst.time));
        Ok(fmi2OK)
    })
}

/// # Safety
/// `state` points to an `fmi2FMUstate` that is NULL or from this library.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    call::<M>(c, "fmi2FreeFMUstate", STATES, |_| {
        non_null(state, "FMUstate")?;
        // SAFETY: checked non-NULL; a NULL *state is ignored, as the standard says.
        unsafe {
            if (*state).is_null() {
                return Ok(fmi2OK);
            }
            let s = state_ref::<M>(*state)?;
            s.magic = 0;
            drop(Box::from_raw(s as *mut FmuState<M>));
            *state = ptr::null_mut();
        }
        Ok(fmi2OK)
    })
}

/// # Safety
/// `size` writable, `state` from this library.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    call::<M>(c, "fmi2SerializedFMUstateSize", STATES, |_| {
        unsafe { state_ref::<M>(state) }?;
        non_null(size, "size")?;
        // SAFETY: checked non-NULL.
        unsafe { *size = FmuState::<M>::serialized_size() };
        Ok(fmi2OK)
    })
}

/// # Safety
/// `bytes` holds `size` writable bytes, `state` from this library.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    call::<M>(c, "fmi2SerializeFMUstate", STATES, |_| {
        let s = unsafe { state_ref::<M>(state) }?;
        let need = FmuState::<M>::serialized_size();
        if size < need {
            return Err(format!("buffer of {size} bytes, the state needs {need}").into());
        }
        let out = unsafe { slice_mut(bytes as *mut u8, size, "serializedState") }?;
        s.serialize(out);
        Ok(fmi2OK)
    })
}

/// # Safety
/// `bytes` holds `size` bytes; `state` points to an `fmi2FMUstate` NULL or from this library.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    call::<M>(c, "fmi2DeSerializeFMUstate", STATES, |_| {
        non_null(state, "FMUstate")?;
        non_null(bytes, "serializedState")?;
        let input = unsafe { slice(bytes as *const u8, size, "serializedState") }?;
        let snapshot = FmuState::<M>::deserialize(input)?;
        // SAFETY: checked non-NULL; *state is NULL (new state) or one of ours (updated in place).
        unsafe {
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snapshot)) as fmi2FMUstate;
            } else {
                *state_ref::<M>(*state)? = snapshot;
            }
        }
        Ok(fmi2OK)
    })
}

/// The strings of fmi2GetTypesPlatform and fmi2GetVersion.
pub const TYPES_PLATFORM: &CStr = c"default";
pub const VERSION: &CStr = c"2.0";

pub fn static_str(s: &'static CStr) -> *const c_char {
    s.as_ptr()
}
