//! The shared bodies of the mode changes: debug logging, the experiment's times, the end of
//! initialization and the checks and bookkeeping of a step.

use std::ffi::{c_char, c_void, CStr};

use super::args::{non_null, slice};
use super::call::{call, log_event, ANY};
use super::fail::{Fail, GlueError};
use super::instance::Instance;
use super::version::Version;
use crate::model::{Discard, Model, StepEnd};

/// SetDebugLogging: `categories` (`n` names; none: every category) switched `on` or off, in
/// FMI 2.0's order (`in_order`, [`crate::log::LogSettings::set_in_order`]) or FMI 3.0's.
///
/// # Safety
/// `categories` points to `n` NUL-terminated strings (or is NULL with `n` = 0).
pub unsafe fn set_debug_logging<M: Model, V: Version>(
    c: *mut c_void,
    func: &str,
    on: bool,
    n: usize,
    categories: *const *const c_char,
    in_order: bool,
) -> V::Status {
    call::<M, V>(c, func, ANY, |inst| {
        // SAFETY: the master passes n strings.
        let cats = unsafe { slice::<V, _>(categories, n, "categories") }.map_err(Fail::rejected)?;
        let mut names = Vec::with_capacity(n);
        for &p in cats {
            non_null(p, "categories[k]").map_err(Fail::rejected)?;
            // SAFETY: NUL-terminated string from the master.
            names.push(unsafe { CStr::from_ptr(p) });
        }
        let names = (n > 0).then_some(names.as_slice());
        let set = if in_order {
            inst.logging.set_in_order(on, names)
        } else {
            inst.logging.set_all_or_none(on, names)
        };
        set.map_err(Fail::reject)?;
        Ok(V::OK)
    })
}

/// Checks and sets the experiment's start and stop time (and the time to the start).
pub fn set_times<M: Model, V: Version>(
    inst: &mut Instance<M, V>,
    start_time: f64,
    stop_time_defined: bool,
    stop_time: f64,
) -> Result<(), Fail> {
    if !start_time.is_finite() {
        return Err(GlueError::StartTime(start_time).into());
    }
    let stop = if stop_time_defined {
        if !stop_time.is_finite() || stop_time < start_time {
            return Err(GlueError::StopTime(stop_time).into());
        }
        Some(stop_time)
    } else {
        None
    };
    inst.start_time = start_time;
    inst.time = start_time;
    inst.stop_time = stop;
    Ok(())
}

/// ExitInitializationMode: the model checks its parameters; the instance goes to `next`.
pub fn exit_initialization<M: Model, V: Version>(
    inst: &mut Instance<M, V>,
    next: V::Fsm,
) -> Result<(), Fail> {
    inst.model.exit_initialization()?;
    inst.fsm = next;
    Ok(())
}

/// Relative (and absolute) slack of a communication point against the last step's end, and of
/// a step's end against the stop time.
fn slack(t: f64) -> f64 {
    (1e-9 * t.abs()).max(1e-12)
}

/// DoStep from `t` by `h`: checks the times, steps the model and moves the time to where it
/// ended. `Some` is the model's discard (the time where it stopped, `terminate_requested` set).
pub fn advance<M: Model, V: Version>(
    inst: &mut Instance<M, V>,
    func: &str,
    t: f64,
    h: f64,
) -> Result<Option<Discard>, Fail> {
    if !t.is_finite() {
        return Err(GlueError::CommunicationPoint(t).into());
    }
    if !(h > 0.0 && h.is_finite()) {
        return Err(GlueError::StepSize(h).into());
    }
    let last = inst.time;
    if (t - last).abs() > slack(last) {
        return Err(GlueError::Discontinuous { t, last }.into());
    }
    let end = t + h;
    if !end.is_finite() {
        return Err(GlueError::EndsBeyond { t, h }.into());
    }
    if let Some(stop) = inst.stop_time {
        if end > stop + slack(stop) {
            return Err(GlueError::PastStop { end, stop }.into());
        }
    }
    log_event(inst, || format!("{func}: t = {t}, h = {h}"));
    match inst.model.step(t, h)? {
        StepEnd::Complete => {
            inst.time = end;
            inst.terminate_requested = false;
            Ok(None)
        }
        StepEnd::Discard(d) => {
            if !(0.0..=h).contains(&d.advanced) {
                return Err(GlueError::Advanced {
                    advanced: d.advanced,
                    h,
                }
                .into());
            }
            inst.time = if d.advanced == h { end } else { t + d.advanced };
            inst.terminate_requested = d.terminate;
            Ok(Some(d))
        }
    }
}
