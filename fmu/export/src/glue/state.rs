//! The FMU-state functions of both versions (Get, Set, Free, SerializedSize, Serialize,
//! Deserialize): [`crate::snapshot`] of an instance.

use std::ffi::c_void;
use std::ptr;

use super::args::{non_null, slice, slice_mut};
use super::call::{call, log_event, ANY};
use super::fail::{Fail, GlueError};
use super::instance::Instance;
use super::version::Version;
use crate::model::Model;
use crate::snapshot::{Snapshot, StateMachine};

/// An FMU state of version `V`.
pub type FmuState<M, V> = Snapshot<M, <V as Version>::Fsm>;

/// A snapshot of the instance.
pub fn capture<M: Model, V: Version>(inst: &Instance<M, V>) -> FmuState<M, V> {
    Snapshot::new(
        inst.fsm,
        inst.time,
        inst.start_time,
        inst.stop_time,
        &inst.model,
    )
}

/// Copies `state` into the instance, its state-machine state included; on error the instance
/// is unchanged. fmi2Terminated describes the last step only, so it is cleared.
pub fn restore<M: Model, V: Version>(
    state: &FmuState<M, V>,
    inst: &mut Instance<M, V>,
) -> Result<(), Fail> {
    inst.model.restore(&state.model)?;
    inst.fsm = state.fsm;
    inst.time = state.time;
    inst.start_time = state.start_time;
    inst.stop_time = state.stop_time;
    inst.terminate_requested = false;
    Ok(())
}

unsafe fn state_ref<'a, M: Model, V: Version>(
    s: *mut c_void,
) -> Result<&'a mut FmuState<M, V>, Fail> {
    let p = s as *mut FmuState<M, V>;
    // SAFETY: a non-NULL state is one this library allocated (best-effort magic check).
    if p.is_null() || unsafe { (*p).magic } != <V::Fsm as StateMachine>::LIVE_MAGIC {
        return Err(GlueError::NotAState(V::FMU_STATE).into());
    }
    // SAFETY: checked above.
    Ok(unsafe { &mut *p })
}

/// Stores `snapshot` in `*state`: a new state when it is NULL, else the one it points to.
///
/// # Safety
/// `state` is non-NULL; `*state` is NULL or from this library.
unsafe fn store<M: Model, V: Version>(
    state: *mut *mut c_void,
    snapshot: FmuState<M, V>,
) -> Result<(), Fail> {
    // SAFETY: as the caller promises.
    unsafe {
        if (*state).is_null() {
            *state = Box::into_raw(Box::new(snapshot)) as *mut c_void;
        } else {
            *state_ref::<M, V>(*state)? = snapshot;
        }
    }
    Ok(())
}

/// GetFMUstate.
///
/// # Safety
/// `state` points to an FMU state that is NULL or from this library.
pub unsafe fn get_fmu_state<M: Model, V: Version>(
    c: *mut c_void,
    func: &str,
    state: *mut *mut c_void,
) -> V::Status {
    call::<M, V>(c, func, ANY, |inst| {
        non_null(state, V::FMU_STATE)?;
        // SAFETY: checked non-NULL.
        unsafe { store::<M, V>(state, capture(inst)) }?;
        Ok(V::OK)
    })
}

/// SetFMUstate: also restores the state-machine state of the snapshot (e.g. step complete
/// after an error).
///
/// # Safety
/// `state` NULL or from this library.
pub unsafe fn set_fmu_state<M: Model, V: Version>(
    c: *mut c_void,
    func: &str,
    state: *mut c_void,
) -> V::Status {
    call::<M, V>(c, func, ANY, |inst| {
        // SAFETY: as the caller promises.
        let s = unsafe { state_ref::<M, V>(state) }?;
        restore(s, inst)?;
        log_event(inst, || format!("{func}: t = {}", inst.time));
        Ok(V::OK)
    })
}

/// FreeFMUstate; a NULL `*state` is ignored, as the standard says.
///
/// # Safety
/// `state` points to an FMU state that is NULL or from this library.
pub unsafe fn free_fmu_state<M: Model, V: Version>(
    c: *mut c_void,
    func: &str,
    state: *mut *mut c_void,
) -> V::Status {
    call::<M, V>(c, func, ANY, |_| {
        non_null(state, V::FMU_STATE)?;
        // SAFETY: checked non-NULL.
        unsafe {
            if (*state).is_null() {
                return Ok(V::OK);
            }
            let s = state_ref::<M, V>(*state)?;
            s.magic = 0;
            drop(Box::from_raw(s as *mut FmuState<M, V>));
            *state = ptr::null_mut();
        }
        Ok(V::OK)
    })
}

/// SerializedFMUstateSize.
///
/// # Safety
/// `size` writable, `state` from this library.
pub unsafe fn serialized_size<M: Model, V: Version>(
    c: *mut c_void,
    func: &str,
    state: *mut c_void,
    size: *mut usize,
) -> V::Status {
    call::<M, V>(c, func, ANY, |_| {
        // SAFETY: as the caller promises.
        unsafe { state_ref::<M, V>(state) }?;
        non_null(size, "size")?;
        // SAFETY: checked non-NULL.
        unsafe { *size = FmuState::<M, V>::serialized_size() };
        Ok(V::OK)
    })
}

/// SerializeFMUstate.
///
/// # Safety
/// `bytes` holds `size` writable bytes, `state` from this library.
pub unsafe fn serialize<M: Model, V: Version>(
    c: *mut c_void,
    func: &str,
    state: *mut c_void,
    bytes: *mut u8,
    size: usize,
) -> V::Status {
    call::<M, V>(c, func, ANY, |_| {
        // SAFETY: as the caller promises.
        let s = unsafe { state_ref::<M, V>(state) }?;
        let need = FmuState::<M, V>::serialized_size();
        if size < need {
            return Err(GlueError::Buffer { size, need }.into());
        }
        // SAFETY: as the caller promises.
        let out = unsafe { slice_mut::<V, _>(bytes, size, "serializedState") }?;
        s.serialize(out);
        Ok(V::OK)
    })
}

/// DeSerializeFMUstate.
///
/// # Safety
/// `bytes` holds `size` bytes; `state` points to an FMU state NULL or from this library.
pub unsafe fn deserialize<M: Model, V: Version>(
    c: *mut c_void,
    func: &str,
    bytes: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> V::Status {
    call::<M, V>(c, func, ANY, |_| {
        non_null(state, V::FMU_STATE)?;
        non_null(bytes, "serializedState")?;
        // SAFETY: as the caller promises.
        let input = unsafe { slice::<V, _>(bytes, size, "serializedState") }?;
        let snapshot = FmuState::<M, V>::deserialize(input)?;
        // SAFETY: checked non-NULL.
        unsafe { store::<M, V>(state, snapshot) }?;
        Ok(V::OK)
    })
}
