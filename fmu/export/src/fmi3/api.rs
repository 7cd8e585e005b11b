//! Generic bodies of the FMI 3.0 co-simulation functions, on the same [`Model`] and variable
//! table as the FMI 2.0 glue. [`crate::export_fmi3!`] wraps them in `extern "C"` symbols.
//!
//! The rules are the FMI 2.0 glue's (see `fmi2::api`): every body runs inside `catch_unwind`; a
//! call in a state that does not allow it logs "illegal call sequence" and returns fmi3Error;
//! an fmi3Error puts the instance in the error state (getters, the FMU-state functions,
//! fmi3Reset and fmi3FreeInstance work then), except for rejected calls of unsupported
//! functions, which leave it as it was. The FMI 3.0 mapping of the table: a Real is a
//! `Float64` (fmi3Get/SetFloat64), a switch an `Enumeration` (fmi3Get/SetInt64); the
//! independent variable `time` ([`time_vr`]) reads the current time.

use super::instance::*;
use super::types::fmi3Status::*;
use super::types::*;
use crate::fmi2::instance::Category;
use crate::fmi2::vars::{Causality, Kind, Variability, Variable};
use crate::fmi2::{Model, StepEnd};
use crate::snapshot::Snapshot;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

pub enum Fail {
    /// The instance goes to the error state.
    Error(String),
    /// fmi3Error, the instance stays as it was (unsupported functions and queries).
    Reject(String),
}

impl From<String> for Fail {
    fn from(s: String) -> Self {
        Fail::Error(s)
    }
}

type Fallible = Result<fmi3Status, Fail>;
type FmuState<M> = Snapshot<M, Fsm>;

const INSTANTIATED: u8 = Fsm::Instantiated as u8;
const INITIALIZATION: u8 = Fsm::Initialization as u8;
const STEP_MODE: u8 = Fsm::StepMode as u8;
const TERMINATED: u8 = Fsm::Terminated as u8;
const ERROR: u8 = Fsm::Error as u8;
const STEP_DISCARDED: u8 = Fsm::StepDiscarded as u8;
const ANY: u8 = INSTANTIATED | INITIALIZATION | STEP_MODE | TERMINATED | ERROR | STEP_DISCARDED;
const GETTERS: u8 = INITIALIZATION | STEP_MODE | STEP_DISCARDED | TERMINATED | ERROR;
const SETTERS: u8 = INSTANTIATED | INITIALIZATION | STEP_MODE;

/// The value reference of the independent variable `time`: one past the table's largest.
pub fn time_vr<M: Model>() -> u32 {
    M::variables()
        .iter()
        .map(|v| v.vr)
        .max()
        .map_or(0, |m| m + 1)
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

fn instance_ptr<M: Model>(c: fmi3Instance) -> Option<*mut Instance<M>> {
    let p = c as *mut Instance<M>;
    // SAFETY: a non-NULL instance is one we returned from fmi3InstantiateCoSimulation
    // (best-effort check of the magic against stale or foreign pointers).
    (!p.is_null() && unsafe { (*p).magic } == INSTANCE_MAGIC).then_some(p)
}

/// Runs `body` on the instance behind `c` if its current state is one of `allowed`.
fn call<M: Model>(
    c: fmi3Instance,
    func: &str,
    allowed: u8,
    body: impl FnOnce(&mut Instance<M>) -> Fallible,
) -> fmi3Status {
    let Some(p) = instance_ptr::<M>(c) else {
        return fmi3Error;
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: checked live instance; the master must not call one instance concurrently.
        let inst = unsafe { &mut *p };
        if inst.fsm as u8 & allowed == 0 {
            inst.log_error(&format!(
                "{func}: illegal call sequence: not allowed in state {:?}",
                inst.fsm
            ));
            inst.fsm = Fsm::Error;
            return fmi3Error;
        }
        match body(inst) {
            Ok(status) => status,
            Err(Fail::Error(msg)) => {
                inst.log_error(&format!("{func}: {msg}"));
                inst.fsm = Fsm::Error;
                fmi3Error
            }
            Err(Fail::Reject(msg)) => {
                inst.log_error(&format!("{func}: {msg}"));
                fmi3Error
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
            inst.log(fmi3Fatal, Category::StatusFatal, &msg);
        }));
        fmi3Fatal
    })
}

/// A slice from a C array; NULL is an error unless `n` is 0.
unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], Fail> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(Fail::Error(format!("argument {what} is NULL with n = {n}")))
    } else {
        // SAFETY: the master passes arrays of length n.
        Ok(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], Fail> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(Fail::Error(format!("argument {what} is NULL with n = {n}")))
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

/// Every variable here is a scalar: as many values as value references.
fn same_count(nvr: usize, n_values: usize) -> Result<(), Fail> {
    if nvr == n_values {
        Ok(())
    } else {
        Err(Fail::Error(format!(
            "nValues = {n_values} with nValueReferences = {nvr} (every variable is a scalar)"
        )))
    }
}

/// What a value reference names: a row of the table, or `time`.
enum Target<M: 'static> {
    Var(&'static Variable<M>),
    Time,
}

fn lookup<M: Model>(vr: fmi3ValueReference) -> Result<Target<M>, Fail> {
    if vr == time_vr::<M>() {
        return Ok(Target::Time);
    }
    let vars = M::variables();
    vars.get(vr as usize)
        .filter(|v| v.vr == vr)
        .or_else(|| vars.iter().find(|v| v.vr == vr))
        .map(Target::Var)
        .ok_or_else(|| Fail::Error(format!("unknown value reference {vr}")))
}

/// The FMI 3.0 type of a table row.
pub fn type_name<M>(var: &Variable<M>) -> &'static str {
    match var.kind {
        Kind::Real { .. } => "Float64",
        Kind::Switch { .. } => "Enumeration",
    }
}

fn wrong_type(name: &str, vr: u32, is: &str, wanted: &str) -> Fail {
    Fail::Error(format!(
        "variable {name} (value reference {vr}) is of type {is}, not {wanted}"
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
        inst.log(fmi3OK, Category::Events, &msg());
    }
}

fn reject(f: Fail) -> Fail {
    match f {
        Fail::Error(m) | Fail::Reject(m) => Fail::Reject(m),
    }
}

// ---------------------------------------------------------------------------------------------
// Creation, destruction, logging

/// # Safety
/// Pointers as the FMI 3.0 standard defines them for fmi3InstantiateCoSimulation.
#[allow(clippy::too_many_arguments, reason = "the FMI 3.0 signature")]
pub unsafe fn instantiate_co_simulation<M: Model>(
    name: fmi3String,
    token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    _required_intermediate: *const fmi3ValueReference,
    n_required_intermediate: usize,
    env: fmi3InstanceEnvironment,
    logger: fmi3LogMessageCallback,
    _intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let result = catch_unwind(|| {
        // SAFETY: NUL-terminated strings from the master.
        let name = (!name.is_null()).then(|| unsafe { CStr::from_ptr(name) }.to_owned());
        let log_name = name.clone().unwrap_or_default();
        let fail = |msg: String| {
            if let Some(logger) = logger {
                let inst = Instance::<M>::new(log_name.clone(), env, Some(logger), true);
                inst.log_error(&format!("fmi3InstantiateCoSimulation: {msg}"));
            }
            ptr::null_mut()
        };
        let Some(name) = name.filter(|n| !n.is_empty()) else {
            return fail("the instance name must not be NULL or empty".into());
        };
        if token.is_null() {
            return fail("the instantiation token must not be NULL".into());
        }
        // SAFETY: NUL-terminated string from the master.
        let token = unsafe { CStr::from_ptr(token) }.to_string_lossy();
        if token != M::GUID {
            return fail(format!(
                "wrong instantiation token \"{token}\", this FMU has \"{}\"",
                M::GUID
            ));
        }
        if event_mode_used != 0 {
            return fail("eventModeUsed: this FMU has no event mode (hasEventMode=false)".into());
        }
        if n_required_intermediate > 0 {
            return fail("requiredIntermediateVariables: this FMU provides none".into());
        }
        let inst = Box::new(Instance::<M>::new(name, env, logger, logging_on != 0));
        log_event(&inst, || {
            format!(
                "fmi3InstantiateCoSimulation: {} ({})",
                M::MODEL_IDENTIFIER,
                M::GUID
            )
        });
        Box::into_raw(inst) as fmi3Instance
    });
    result.unwrap_or(ptr::null_mut())
}

/// fmi3InstantiateModelExchange and fmi3InstantiateScheduledExecution: this FMU has neither.
///
/// # Safety
/// `name` NULL or NUL-terminated.
pub unsafe fn instantiate_other<M: Model>(
    func: &str,
    name: fmi3String,
    env: fmi3InstanceEnvironment,
    logger: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if let Some(logger) = logger {
            // SAFETY: NUL-terminated string from the master.
            let name = if name.is_null() {
                Default::default()
            } else {
                unsafe { CStr::from_ptr(name) }.to_owned()
            };
            let inst = Instance::<M>::new(name, env, Some(logger), true);
            inst.log_error(&format!("{func}: this FMU supports co-simulation only"));
        }
    }));
    ptr::null_mut()
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation (or NULL), not used afterwards.
pub unsafe fn free_instance<M: Model>(c: fmi3Instance) {
    let Some(p) = instance_ptr::<M>(c) else {
        return;
    };
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: live instance created by Box::into_raw at instantiation.
        unsafe {
            log_event(&*p, || "fmi3FreeInstance".into());
            (*p).magic = 0;
            drop(Box::from_raw(p));
        }
    }));
}

/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi3Instance,
    logging_on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    call::<M>(c, "fmi3SetDebugLogging", ANY, |inst| {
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
        Ok(fmi3OK)
    })
}

// ---------------------------------------------------------------------------------------------
// Modes

pub fn enter_initialization_mode<M: Model>(
    c: fmi3Instance,
    _tolerance_defined: fmi3Boolean,
    _tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    call::<M>(c, "fmi3EnterInitializationMode", INSTANTIATED, |inst| {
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
        inst.fsm = Fsm::Initialization;
        log_event(inst, || {
            format!("fmi3EnterInitializationMode: start {start_time}, stop {stop:?}")
        });
        Ok(fmi3OK)
    })
}

pub fn exit_initialization_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    call::<M>(c, "fmi3ExitInitializationMode", INITIALIZATION, |inst| {
        inst.model.exit_initialization()?;
        inst.fsm = Fsm::StepMode;
        log_event(inst, || "fmi3ExitInitializationMode: step mode".into());
        Ok(fmi3OK)
    })
}

pub fn terminate<M: Model>(c: fmi3Instance) -> fmi3Status {
    call::<M>(c, "fmi3Terminate", STEP_MODE | STEP_DISCARDED, |inst| {
        inst.fsm = Fsm::Terminated;
        log_event(inst, || "fmi3Terminate".into());
        Ok(fmi3OK)
    })
}

pub fn reset<M: Model>(c: fmi3Instance) -> fmi3Status {
    call::<M>(c, "fmi3Reset", ANY, |inst| {
        inst.reset();
        log_event(inst, || "fmi3Reset".into());
        Ok(fmi3OK)
    })
}

// ---------------------------------------------------------------------------------------------
// Get and set

/// # Safety
/// FMI 3.0 pointer rules (arrays of length `nvr` and `n_values`).
pub unsafe fn get_float64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    call::<M>(c, "fmi3GetFloat64", GETTERS, |inst| {
        same_count(nvr, n_values)?;
        let vrs = unsafe { slice(vr, nvr, "valueReferences") }?;
        let out = unsafe { slice_mut(values, nvr, "values") }?;
        for (&r, out) in vrs.iter().zip(out.iter_mut()) {
            *out = match lookup::<M>(r)? {
                Target::Time => inst.time,
                Target::Var(var) => match &var.kind {
                    Kind::Real { get, .. } => get(&inst.model),
                    _ => return Err(wrong_type(var.name, r, type_name(var), "Float64")),
                },
            };
        }
        Ok(fmi3OK)
    })
}

/// # Safety
/// FMI 3.0 pointer rules (arrays of length `nvr` and `n_values`).
pub unsafe fn get_int64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Int64,
    n_values: usize,
) -> fmi3Status {
    call::<M>(c, "fmi3GetInt64", GETTERS, |inst| {
        same_count(nvr, n_values)?;
        let vrs = unsafe { slice(vr, nvr, "valueReferences") }?;
        let out = unsafe { slice_mut(values, nvr, "values") }?;
        for (&r, out) in vrs.iter().zip(out.iter_mut()) {
            *out = match lookup::<M>(r)? {
                Target::Time => return Err(wrong_type("time", r, "Float64", "Int64")),
                Target::Var(var) => match &var.kind {
                    Kind::Switch { get, .. } => i64::from(get(&inst.model)),
                    _ => {
                        return Err(wrong_type(
                            var.name,
                            r,
                            type_name(var),
                            "Int64 or Enumeration",
                        ))
                    }
                },
            };
        }
        Ok(fmi3OK)
    })
}

/// Getters and setters of the types the model has no variable of (Float32, the other integer
/// types, Boolean, String, Binary, Clock): every value reference is unknown or of another type.
///
/// # Safety
/// `vr` points to `nvr` value references (or is NULL with `nvr = 0`); `values` is non-NULL
/// where `nvr > 0` (it is only checked, never read or written).
#[allow(
    clippy::too_many_arguments,
    reason = "the FMI 3.0 arguments and what to say"
)]
pub unsafe fn none_of_type<M: Model, T>(
    c: fmi3Instance,
    func: &str,
    allowed_setter: bool,
    ty: &str,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const T,
    n_values: Option<usize>,
) -> fmi3Status {
    let allowed = if allowed_setter { SETTERS } else { GETTERS };
    call::<M>(c, func, allowed, |_| {
        if let Some(n) = n_values {
            same_count(nvr, n)?;
        }
        let vrs = unsafe { slice(vr, nvr, "valueReferences") }?;
        if nvr > 0 {
            non_null(values, "values")?;
        }
        if let Some(&r) = vrs.first() {
            return Err(match lookup::<M>(r)? {
                Target::Time => wrong_type("time", r, "Float64", ty),
                Target::Var(var) => wrong_type(var.name, r, type_name(var), ty),
            });
        }
        Ok(fmi3OK)
    })
}

/// Sets `values` through the table: all checked first (`check`), then applied (`apply`); if
/// the model rejects one, the model is rolled back so that nothing was set.
fn set_all<M: Model, T: Copy>(
    inst: &mut Instance<M>,
    vrs: &[fmi3ValueReference],
    values: &[T],
    check: impl Fn(&'static Variable<M>, T) -> Result<(), Fail>,
    apply: impl Fn(&'static Variable<M>, &mut M, T) -> Result<(), String>,
) -> Fallible {
    let var_of = |r: u32| match lookup::<M>(r)? {
        Target::Var(var) => Ok(var),
        Target::Time => Err(Fail::Error(
            "the independent variable time cannot be set".into(),
        )),
    };
    for (&r, &v) in vrs.iter().zip(values) {
        let var = var_of(r)?;
        check_settable(var, inst.fsm)?;
        check(var, v)?;
    }
    let backup = (vrs.len() > 1).then(|| inst.model.snapshot());
    for (&r, &v) in vrs.iter().zip(values) {
        let var = var_of(r)?;
        if let Err(msg) = apply(var, &mut inst.model, v) {
            if let Some(b) = &backup {
                inst.model.restore(b)?;
            }
            return Err(format!("{}: {msg}", var.name).into());
        }
    }
    Ok(fmi3OK)
}

fn cannot_set(name: &str) -> String {
    format!("{name} cannot be set")
}

/// # Safety
/// FMI 3.0 pointer rules (arrays of length `nvr` and `n_values`).
pub unsafe fn set_float64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    call::<M>(c, "fmi3SetFloat64", SETTERS, |inst| {
        same_count(nvr, n_values)?;
        let vrs = unsafe { slice(vr, nvr, "valueReferences") }?;
        let values = unsafe { slice(values, nvr, "values") }?;
        let check = |var: &'static Variable<M>, v: f64| {
            let Kind::Real { min, max, set, .. } = &var.kind else {
                return Err(wrong_type(var.name, var.vr, type_name(var), "Float64"));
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
            set.map(|_| ()).ok_or_else(|| Fail::Error(cannot_set(name)))
        };
        let apply = |var: &'static Variable<M>, m: &mut M, v: f64| match &var.kind {
            Kind::Real { set: Some(set), .. } => set(m, v),
            _ => Err(cannot_set(var.name)),
        };
        set_all(inst, vrs, values, check, apply)
    })
}

/// # Safety
/// FMI 3.0 pointer rules (arrays of length `nvr` and `n_values`).
pub unsafe fn set_int64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Int64,
    n_values: usize,
) -> fmi3Status {
    call::<M>(c, "fmi3SetInt64", SETTERS, |inst| {
        same_count(nvr, n_values)?;
        let vrs = unsafe { slice(vr, nvr, "valueReferences") }?;
        let values = unsafe { slice(values, nvr, "values") }?;
        let check = |var: &'static Variable<M>, v: i64| match &var.kind {
            Kind::Switch {
                declared_type, set, ..
            } => {
                let items = M::INFO.enum_type(declared_type);
                if !items.items.iter().any(|item| i64::from(item.value) == v) {
                    return Err(Fail::Error(format!(
                        "{}: value {v} is not one of {}",
                        var.name,
                        items.listing()
                    )));
                }
                set.map(|_| ())
                    .ok_or_else(|| Fail::Error(cannot_set(var.name)))
            }
            _ => Err(wrong_type(
                var.name,
                var.vr,
                type_name(var),
                "Int64 or Enumeration",
            )),
        };
        // `check` let only item values (each an i32) through.
        let apply = |var: &'static Variable<M>, m: &mut M, v: i64| match &var.kind {
            Kind::Switch { set: Some(set), .. } => set(m, v as i32),
            _ => Err(cannot_set(var.name)),
        };
        set_all(inst, vrs, values, check, apply)
    })
}

// ---------------------------------------------------------------------------------------------
// Co-simulation

/// # Safety
/// The four output pointers point to writable memory.
#[allow(clippy::too_many_arguments, reason = "the FMI 3.0 signature")]
pub unsafe fn do_step<M: Model>(
    c: fmi3Instance,
    t: fmi3Float64,
    h: fmi3Float64,
    _no_set_fmu_state_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    call::<M>(c, "fmi3DoStep", STEP_MODE, |inst| {
        non_null(event_handling_needed, "eventHandlingNeeded")?;
        non_null(terminate_simulation, "terminateSimulation")?;
        non_null(early_return, "earlyReturn")?;
        non_null(last_successful_time, "lastSuccessfulTime")?;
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
        log_event(inst, || format!("fmi3DoStep: t = {t}, h = {h}"));
        let outcome = inst.model.step(t, h)?;
        // SAFETY: checked non-NULL above.
        unsafe {
            *event_handling_needed = fmi3False;
            *early_return = fmi3False;
        }
        match outcome {
            StepEnd::Complete => {
                inst.time = end;
                // SAFETY: checked non-NULL above.
                unsafe {
                    *terminate_simulation = fmi3False;
                    *last_successful_time = end;
                }
                Ok(fmi3OK)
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
                if d.terminate {
                    inst.fsm = Fsm::StepDiscarded;
                }
                // SAFETY: checked non-NULL above.
                unsafe {
                    *terminate_simulation = fmi3Boolean::from(d.terminate);
                    *last_successful_time = inst.time;
                }
                let msg = format!(
                    "fmi3DoStep: step from {t} discarded at {}: {}",
                    inst.time, d.reason
                );
                inst.log(fmi3Discard, Category::StatusDiscard, &msg);
                Ok(fmi3Discard)
            }
        }
    })
}

/// A function this FMU does not support: logs and returns fmi3Error, instance unchanged.
pub fn unsupported<M: Model>(c: fmi3Instance, func: &str, why: &str) -> fmi3Status {
    call::<M>(c, func, ANY, |_| {
        Err(Fail::Reject(format!("not supported: {why}")))
    })
}

/// fmi3EnterStepMode: only after event mode, which this FMU does not have.
pub fn enter_step_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    call::<M>(c, "fmi3EnterStepMode", 0, |_| Ok(fmi3OK))
}

// ---------------------------------------------------------------------------------------------
// FMU states

unsafe fn state_ref<'a, M: Model>(s: fmi3FMUState) -> Result<&'a mut FmuState<M>, Fail> {
    let p = s as *mut FmuState<M>;
    // SAFETY: a non-NULL state is one this library allocated (best-effort magic check).
    if p.is_null() || unsafe { (*p).magic } != <Fsm as crate::snapshot::StateMachine>::LIVE_MAGIC {
        return Err(Fail::Error(
            "FMUState is NULL or not a state of this FMU".into(),
        ));
    }
    Ok(unsafe { &mut *p })
}

fn capture<M: Model>(inst: &Instance<M>) -> FmuState<M> {
    Snapshot::new(
        inst.fsm,
        inst.time,
        inst.start_time,
        inst.stop_time,
        &inst.model,
    )
}

/// # Safety
/// `state` points to an `fmi3FMUState` that is NULL or from this library.
pub unsafe fn get_fmu_state<M: Model>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    call::<M>(c, "fmi3GetFMUState", ANY, |inst| {
        non_null(state, "FMUState")?;
        let snapshot = capture(inst);
        // SAFETY: checked non-NULL; *state is NULL (new state) or one of ours (updated in place).
        unsafe {
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snapshot)) as fmi3FMUState;
            } else {
                *state_ref::<M>(*state)? = snapshot;
            }
        }
        Ok(fmi3OK)
    })
}

/// # Safety
/// `state` NULL or from this library.
pub unsafe fn set_fmu_state<M: Model>(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    call::<M>(c, "fmi3SetFMUState", ANY, |inst| {
        let s = unsafe { state_ref::<M>(state) }?;
        // Restores the FSM state of the snapshot too (e.g. step mode after an error).
        inst.model.restore(&s.model)?;
        inst.fsm = s.fsm;
        inst.time = s.time;
        inst.start_time = s.start_time;
        inst.stop_time = s.stop_time;
        log_event(inst, || format!("fmi3SetFMUState: t = {}", inst.time));
        Ok(fmi3OK)
    })
}

/// # Safety
/// `state` points to an `fmi3FMUState` that is NULL or from this library.
pub unsafe fn free_fmu_state<M: Model>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    call::<M>(c, "fmi3FreeFMUState", ANY, |_| {
        non_null(state, "FMUState")?;
        // SAFETY: checked non-NULL; a NULL *state is ignored, as the standard says.
        unsafe {
            if (*state).is_null() {
                return Ok(fmi3OK);
            }
            let s = state_ref::<M>(*state)?;
            s.magic = 0;
            drop(Box::from_raw(s as *mut FmuState<M>));
            *state = ptr::null_mut();
        }
        Ok(fmi3OK)
    })
}

/// # Safety
/// `size` writable, `state` from this library.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    call::<M>(c, "fmi3SerializedFMUStateSize", ANY, |_| {
        unsafe { state_ref::<M>(state) }?;
        non_null(size, "size")?;
        // SAFETY: checked non-NULL.
        unsafe { *size = FmuState::<M>::serialized_size() };
        Ok(fmi3OK)
    })
}

/// # Safety
/// `bytes` holds `size` writable bytes, `state` from this library.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi3Instance,
    state: fmi3FMUState,
    bytes: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    call::<M>(c, "fmi3SerializeFMUState", ANY, |_| {
        let s = unsafe { state_ref::<M>(state) }?;
        let need = FmuState::<M>::serialized_size();
        if size < need {
            return Err(format!("buffer of {size} bytes, the state needs {need}").into());
        }
        let out = unsafe { slice_mut(bytes, size, "serializedState") }?;
        s.serialize(out);
        Ok(fmi3OK)
    })
}

/// # Safety
/// `bytes` holds `size` bytes; `state` points to an `fmi3FMUState` NULL or from this library.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi3Instance,
    bytes: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    call::<M>(c, "fmi3DeserializeFMUState", ANY, |_| {
        non_null(state, "FMUState")?;
        non_null(bytes, "serializedState")?;
        let input = unsafe { slice(bytes, size, "serializedState") }?;
        let snapshot = FmuState::<M>::deserialize(input)?;
        // SAFETY: checked non-NULL; *state is NULL (new state) or one of ours (updated in place).
        unsafe {
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snapshot)) as fmi3FMUState;
            } else {
                *state_ref::<M>(*state)? = snapshot;
            }
        }
        Ok(fmi3OK)
    })
}

/// The string of fmi3GetVersion.
pub const VERSION: &CStr = c"3.0";

pub fn static_str(s: &'static CStr) -> *const c_char {
    s.as_ptr()
}
