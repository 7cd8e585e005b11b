//! The frame of every call: the handle check, the state machine, `catch_unwind`, the log line of
//! a failure.

use std::ffi::c_void;
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::fail::{Fail, GlueError};
use super::instance::Instance;
use super::version::Version;
use crate::log::{chain, Category};
use crate::model::Model;
use crate::snapshot::StateMachine;

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

fn instance_ptr<M: Model, V: Version>(c: *mut c_void) -> Option<*mut Instance<M, V>> {
    let p = c as *mut Instance<M, V>;
    // SAFETY: a non-NULL handle is one we returned at instantiation (best-effort check of the
    // magic against stale or foreign pointers).
    (!p.is_null() && unsafe { (*p).magic } == V::INSTANCE_MAGIC).then_some(p)
}

/// Runs `body` on the instance behind `c` if its current state is one of `allowed` (a mask of
/// state codes); logs a failure as `func: reason`.
pub fn call<M: Model, V: Version>(
    c: *mut c_void,
    func: &str,
    allowed: u8,
    body: impl FnOnce(&mut Instance<M, V>) -> Result<V::Status, Fail>,
) -> V::Status {
    let Some(p) = instance_ptr::<M, V>(c) else {
        return V::ERROR;
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: checked live instance; the master must not call one instance concurrently.
        let inst = unsafe { &mut *p };
        if inst.fsm.code() & allowed == 0 {
            inst.log_error(&format!(
                "{func}: illegal call sequence: not allowed in state {:?}",
                inst.fsm
            ));
            inst.fsm = V::ERROR_STATE;
            return V::ERROR;
        }
        match body(inst) {
            Ok(status) => status,
            Err(Fail::Error(e)) => {
                inst.log_error(&format!("{func}: {}", chain(&*e)));
                inst.fsm = V::ERROR_STATE;
                V::ERROR
            }
            Err(Fail::Reject(e)) => {
                inst.log_error(&format!("{func}: {}", chain(&*e)));
                V::ERROR
            }
        }
    }));
    result.unwrap_or_else(|payload| {
        let text = panic_text(payload.as_ref());
        let _ = catch_unwind(AssertUnwindSafe(|| {
            // SAFETY: as above; the panicking borrow has ended.
            let inst = unsafe { &mut *p };
            inst.fsm = V::ERROR_STATE;
            let msg = format!("{func}: internal error (panic): {text}");
            inst.log(V::FATAL, Category::StatusFatal, &msg);
        }));
        V::FATAL
    })
}

/// Logs a call or mode change (the text is only made when the category is on).
pub fn log_event<M: Model, V: Version>(inst: &Instance<M, V>, msg: impl FnOnce() -> String) {
    if inst.wants(Category::Events) {
        inst.log(V::OK, Category::Events, &msg());
    }
}

/// Every state, as a mask of `call`.
pub const ANY: u8 = u8::MAX;

/// A function this FMU does not support: logs and returns the Error status, instance unchanged.
pub fn unsupported<M: Model, V: Version>(
    c: *mut c_void,
    func: &str,
    why: &'static str,
) -> V::Status {
    call::<M, V>(c, func, ANY, |_| {
        Err(Fail::reject(GlueError::Unsupported(why)))
    })
}

/// FreeInstance: logs, clears the magic and frees the instance behind `c` (NULL: nothing).
///
/// # Safety
/// `c` from this version's instantiation (or NULL), not used afterwards.
pub unsafe fn free_instance<M: Model, V: Version>(c: *mut c_void, func: &'static str) {
    let Some(p) = instance_ptr::<M, V>(c) else {
        return;
    };
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: live instance created by Box::into_raw at instantiation.
        unsafe {
            log_event(&*p, || func.into());
            (*p).magic = 0;
            drop(Box::from_raw(p));
        }
    }));
}
