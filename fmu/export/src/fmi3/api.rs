//! The FMI 3.0 bodies that are not the shared glue's ([`crate::glue`], whose rules they follow):
//! instantiation, the modes, Float64 and Int64 get/set, fmi3DoStep. [`crate::export_fmi3!`]
//! wraps them, and the shared ones, in `extern "C"` symbols.
//!
//! The FMI 3.0 mapping of the table: a Real is a `Float64` (fmi3Get/SetFloat64), a switch an
//! `Enumeration` (fmi3Get/SetInt64); the independent variable `time` ([`time_vr`]) reads the
//! current time. A discarded step that cannot continue puts the instance in the
//! step-discarded state.

use super::instance::{Fmi3, Fsm, Instance};
use super::time_vr;
use super::types::fmi3Status::*;
use super::types::*;
use crate::glue::args::{non_null, slice, slice_mut};
use crate::glue::instance::log_failed_instantiation;
use crate::glue::modes::{advance, exit_initialization, set_times};
use crate::glue::table::{self, check_real, check_switch, set_all, wrong_type};
use crate::glue::{call, log_event, Fail, GlueError, ANY};
use crate::log::{chain, Category};
use crate::model::vars::{Kind, Variable};
use crate::model::Model;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

type V = Fmi3;

/// The reasons only the FMI 3.0 glue gives.
#[derive(Debug, thiserror::Error)]
pub enum Fmi3Error {
    /// No instantiation token.
    #[error("the instantiation token must not be NULL")]
    NoToken,
    /// Another FMU's token.
    #[error("wrong instantiation token \"{given}\", this FMU has \"{expected}\"")]
    WrongToken {
        /// The token the master passed.
        given: String,
        /// The FMU's.
        expected: &'static str,
    },
    /// Event mode asked for.
    #[error("eventModeUsed: this FMU has no event mode (hasEventMode=false)")]
    EventMode,
    /// Intermediate variables asked for.
    #[error("requiredIntermediateVariables: this FMU provides none")]
    Intermediate,
    /// Model exchange or scheduled execution.
    #[error("this FMU supports co-simulation only")]
    CoSimulationOnly,
    /// Another number of values than of value references.
    #[error("nValues = {n_values} with nValueReferences = {nvr} (every variable is a scalar)")]
    Count {
        /// The values.
        n_values: usize,
        /// The value references.
        nvr: usize,
    },
    /// A setter of `time`.
    #[error("the independent variable time cannot be set")]
    TimeCannotBeSet,
    /// A getter of `time` of another type.
    #[error("variable time (value reference {vr}) is of type Float64, not {wanted}")]
    TimeType {
        /// Its value reference.
        vr: u32,
        /// The type of the call.
        wanted: &'static str,
    },
}

const INSTANTIATED: u8 = Fsm::Instantiated as u8;
const INITIALIZATION: u8 = Fsm::Initialization as u8;
const STEP_MODE: u8 = Fsm::StepMode as u8;
const TERMINATED: u8 = Fsm::Terminated as u8;
const ERROR: u8 = Fsm::Error as u8;
const STEP_DISCARDED: u8 = Fsm::StepDiscarded as u8;
const GETTERS: u8 = INITIALIZATION | STEP_MODE | STEP_DISCARDED | TERMINATED | ERROR;
const SETTERS: u8 = INSTANTIATED | INITIALIZATION | STEP_MODE;

/// Every variable here is a scalar: as many values as value references.
fn same_count(nvr: usize, n_values: usize) -> Result<(), Fail> {
    if nvr == n_values {
        Ok(())
    } else {
        Err(Fmi3Error::Count { n_values, nvr }.into())
    }
}

/// What a value reference names: a row of the table, or `time`.
enum Target<M: Model> {
    Var(&'static Variable<M>),
    Time,
}

fn lookup<M: Model>(vr: fmi3ValueReference) -> Result<Target<M>, Fail> {
    if vr == time_vr::<M>() {
        return Ok(Target::Time);
    }
    table::lookup::<M>(vr).map(Target::Var)
}

/// The row a setter sets: `time` cannot be set.
fn settable<M: Model>(vr: fmi3ValueReference) -> Result<&'static Variable<M>, Fail> {
    match lookup::<M>(vr)? {
        Target::Var(var) => Ok(var),
        Target::Time => Err(Fmi3Error::TimeCannotBeSet.into()),
    }
}

// ---------------------------------------------------------------------------------------------
// Creation

/// fmi3InstantiateCoSimulation: an instance of [`Model::new`], without event mode or
/// intermediate update.
///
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
        let fail = |e: &(dyn std::error::Error + 'static)| {
            if let Some(logger) = logger {
                let msg = format!("fmi3InstantiateCoSimulation: {}", chain(e));
                // SAFETY: the master's logger and environment.
                unsafe { log_failed_instantiation::<V>(logger, env, &log_name, &msg) };
            }
            ptr::null_mut()
        };
        let Some(name) = name.filter(|n| !n.is_empty()) else {
            return fail(&GlueError::NoName);
        };
        if token.is_null() {
            return fail(&Fmi3Error::NoToken);
        }
        // SAFETY: NUL-terminated string from the master.
        let token = unsafe { CStr::from_ptr(token) }.to_string_lossy();
        if token != M::GUID {
            return fail(&Fmi3Error::WrongToken {
                given: token.into_owned(),
                expected: M::GUID,
            });
        }
        if event_mode_used != 0 {
            return fail(&Fmi3Error::EventMode);
        }
        if n_required_intermediate > 0 {
            return fail(&Fmi3Error::Intermediate);
        }
        let inst = Box::new(Instance::<M>::new(
            name,
            env,
            logger,
            logging_on != 0,
            M::new(),
        ));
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
            let name = if name.is_null() {
                Default::default()
            } else {
                // SAFETY: NUL-terminated string from the master.
                unsafe { CStr::from_ptr(name) }.to_owned()
            };
            let msg = format!("{func}: {}", Fmi3Error::CoSimulationOnly);
            // SAFETY: the master's logger and environment.
            unsafe { log_failed_instantiation::<V>(logger, env, &name, &msg) };
        }
    }));
    ptr::null_mut()
}

// ---------------------------------------------------------------------------------------------
// Modes

/// fmi3EnterInitializationMode: the start and stop time (the tolerance is not used).
pub fn enter_initialization_mode<M: Model>(
    c: fmi3Instance,
    _tolerance_defined: fmi3Boolean,
    _tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    call::<M, V>(c, "fmi3EnterInitializationMode", INSTANTIATED, |inst| {
        set_times(inst, start_time, stop_time_defined != 0, stop_time)?;
        inst.fsm = Fsm::Initialization;
        log_event(inst, || {
            format!(
                "fmi3EnterInitializationMode: start {start_time}, stop {:?}",
                inst.stop_time
            )
        });
        Ok(fmi3OK)
    })
}

/// fmi3ExitInitializationMode: the model checks its parameters; step mode.
pub fn exit_initialization_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    call::<M, V>(c, "fmi3ExitInitializationMode", INITIALIZATION, |inst| {
        exit_initialization(inst, Fsm::StepMode)?;
        log_event(inst, || "fmi3ExitInitializationMode: step mode".into());
        Ok(fmi3OK)
    })
}

/// fmi3Terminate.
pub fn terminate<M: Model>(c: fmi3Instance) -> fmi3Status {
    call::<M, V>(c, "fmi3Terminate", STEP_MODE | STEP_DISCARDED, |inst| {
        inst.fsm = Fsm::Terminated;
        log_event(inst, || "fmi3Terminate".into());
        Ok(fmi3OK)
    })
}

/// fmi3Reset: back to a fresh model.
pub fn reset<M: Model>(c: fmi3Instance) -> fmi3Status {
    call::<M, V>(c, "fmi3Reset", ANY, |inst| {
        inst.reset();
        log_event(inst, || "fmi3Reset".into());
        Ok(fmi3OK)
    })
}

/// fmi3EnterStepMode: only after event mode, which this FMU does not have.
pub fn enter_step_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    call::<M, V>(c, "fmi3EnterStepMode", 0, |_| Ok(fmi3OK))
}

// ---------------------------------------------------------------------------------------------
// Get and set

/// fmi3GetFloat64: the reals and `time`.
///
/// # Safety
/// FMI 3.0 pointer rules (arrays of length `nvr` and `n_values`).
pub unsafe fn get_float64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    call::<M, V>(c, "fmi3GetFloat64", GETTERS, |inst| {
        same_count(nvr, n_values)?;
        // SAFETY: the master passes arrays of length nvr.
        let vrs = unsafe { slice::<V, _>(vr, nvr, "valueReferences") }?;
        // SAFETY: as above.
        let out = unsafe { slice_mut::<V, _>(values, nvr, "values") }?;
        for (&r, out) in vrs.iter().zip(out.iter_mut()) {
            *out = match lookup::<M>(r)? {
                Target::Time => inst.time,
                Target::Var(var) => match &var.kind {
                    Kind::Real { get, .. } => get(&inst.model),
                    _ => return Err(wrong_type::<M, V>(var, "Float64")),
                },
            };
        }
        Ok(fmi3OK)
    })
}

/// fmi3GetInt64: the switches.
///
/// # Safety
/// FMI 3.0 pointer rules (arrays of length `nvr` and `n_values`).
pub unsafe fn get_int64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Int64,
    n_values: usize,
) -> fmi3Status {
    call::<M, V>(c, "fmi3GetInt64", GETTERS, |inst| {
        same_count(nvr, n_values)?;
        // SAFETY: the master passes arrays of length nvr.
        let vrs = unsafe { slice::<V, _>(vr, nvr, "valueReferences") }?;
        // SAFETY: as above.
        let out = unsafe { slice_mut::<V, _>(values, nvr, "values") }?;
        for (&r, out) in vrs.iter().zip(out.iter_mut()) {
            *out = match lookup::<M>(r)? {
                Target::Time => {
                    return Err(Fmi3Error::TimeType {
                        vr: r,
                        wanted: "Int64",
                    }
                    .into())
                }
                Target::Var(var) => match &var.kind {
                    Kind::Switch { get, .. } => i64::from(get(&inst.model)),
                    _ => return Err(wrong_type::<M, V>(var, "Int64 or Enumeration")),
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
pub unsafe fn none_of_type<M: Model>(
    c: fmi3Instance,
    func: &str,
    setter: bool,
    ty: &'static str,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const (),
    n_values: Option<usize>,
) -> fmi3Status {
    let allowed = if setter { SETTERS } else { GETTERS };
    call::<M, V>(c, func, allowed, |_| {
        if let Some(n) = n_values {
            same_count(nvr, n)?;
        }
        // SAFETY: the master passes an array of length nvr.
        let vrs = unsafe { slice::<V, _>(vr, nvr, "valueReferences") }?;
        if nvr > 0 {
            non_null(values, "values")?;
        }
        if let Some(&r) = vrs.first() {
            return Err(match lookup::<M>(r)? {
                Target::Time => Fmi3Error::TimeType { vr: r, wanted: ty }.into(),
                Target::Var(var) => wrong_type::<M, V>(var, ty),
            });
        }
        Ok(fmi3OK)
    })
}

/// fmi3SetFloat64: all values checked, then set; none when the model rejects one.
///
/// # Safety
/// FMI 3.0 pointer rules (arrays of length `nvr` and `n_values`).
pub unsafe fn set_float64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    call::<M, V>(c, "fmi3SetFloat64", SETTERS, |inst| {
        same_count(nvr, n_values)?;
        // SAFETY: the master passes arrays of length nvr.
        let vrs = unsafe { slice::<V, _>(vr, nvr, "valueReferences") }?;
        // SAFETY: as above.
        let values = unsafe { slice::<V, _>(values, nvr, "values") }?;
        set_all(inst, vrs, values, settable::<M>, |var, v| {
            check_real::<M, V>(var, v, "Float64")
        })
    })
}

/// fmi3SetInt64: the switches, each to one of its items.
///
/// # Safety
/// FMI 3.0 pointer rules (arrays of length `nvr` and `n_values`).
pub unsafe fn set_int64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Int64,
    n_values: usize,
) -> fmi3Status {
    call::<M, V>(c, "fmi3SetInt64", SETTERS, |inst| {
        same_count(nvr, n_values)?;
        // SAFETY: the master passes arrays of length nvr.
        let vrs = unsafe { slice::<V, _>(vr, nvr, "valueReferences") }?;
        // SAFETY: as above.
        let values = unsafe { slice::<V, _>(values, nvr, "values") }?;
        set_all(inst, vrs, values, settable::<M>, |var, v| {
            check_switch::<M, V>(var, v, "Int64 or Enumeration")
        })
    })
}

// ---------------------------------------------------------------------------------------------
// Co-simulation

/// fmi3DoStep: never an event or an early return; a discard gives `lastSuccessfulTime` and
/// `terminateSimulation`.
///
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
    call::<M, V>(c, "fmi3DoStep", STEP_MODE, |inst| {
        non_null(event_handling_needed, "eventHandlingNeeded")?;
        non_null(terminate_simulation, "terminateSimulation")?;
        non_null(early_return, "earlyReturn")?;
        non_null(last_successful_time, "lastSuccessfulTime")?;
        let discard = advance(inst, "fmi3DoStep", t, h)?;
        let terminate = discard.as_ref().is_some_and(|d| d.terminate);
        // SAFETY: checked non-NULL above.
        unsafe {
            *event_handling_needed = fmi3False;
            *early_return = fmi3False;
            *terminate_simulation = fmi3Boolean::from(terminate);
            *last_successful_time = inst.time;
        }
        let Some(d) = discard else {
            return Ok(fmi3OK);
        };
        if d.terminate {
            inst.fsm = Fsm::StepDiscarded;
        }
        let msg = format!(
            "fmi3DoStep: step from {t} discarded at {}: {}",
            inst.time, d.reason
        );
        inst.log(fmi3Discard, Category::StatusDiscard, &msg);
        Ok(fmi3Discard)
    })
}

/// The string of fmi3GetVersion.
pub const VERSION: &CStr = c"3.0";

/// A pointer to a static string, for the C ABI.
pub fn static_str(s: &'static CStr) -> *const c_char {
    s.as_ptr()
}
