//! FMU states: get/set/free, serialize/deserialize, malformed bytes.

use crate::common::*;
use std::ptr;

fn serialize(fmu: &Fmu, s: fmi2FMUstate) -> Vec<u8> {
    let mut size = 0usize;
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(fmu.c, s, &mut size) },
        fmi2OK
    );
    let mut bytes = vec![0u8; size];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(fmu.c, s, bytes.as_mut_ptr() as *mut fmi2Byte, size) },
        fmi2OK
    );
    bytes
}

fn deserialize(fmu: &Fmu, bytes: &[u8], s: &mut fmi2FMUstate) -> fmi2Status {
    unsafe { fmi2DeSerializeFMUstate(fmu.c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), s) }
}

#[test]
fn get_set_reproduces_trajectory() {
    let fmu = Fmu::new("state");
    fmu.init();
    run(&fmu, 0, 300);
    let mut s: fmi2FMUstate = ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(fmu.c, &mut s) }, fmi2OK);
    assert!(!s.is_null());
    let first = run(&fmu, 300, 500);
    assert_eq!(unsafe { fmi2SetFMUstate(fmu.c, s) }, fmi2OK);
    assert_eq!(run(&fmu, 300, 500), first);

    // Update in place (the same pointer) at a later time, then restore it.
    let old = s;
    assert_eq!(unsafe { fmi2GetFMUstate(fmu.c, &mut s) }, fmi2OK);
    assert_eq!(s, old);
    let later = run(&fmu, 800, 100);
    assert_eq!(unsafe { fmi2SetFMUstate(fmu.c, s) }, fmi2OK);
    assert_eq!(run(&fmu, 800, 100), later);

    assert_eq!(unsafe { fmi2FreeFMUstate(fmu.c, &mut s) }, fmi2OK);
    assert!(s.is_null());
    assert_eq!(unsafe { fmi2FreeFMUstate(fmu.c, &mut s) }, fmi2OK); // NULL is ignored
}

#[test]
fn state_from_initialization_restores_trial_start() {
    // The learner's per-trial reset: snapshot after init, run a trial, restore, run again.
    let fmu = Fmu::new("trial");
    fmu.init();
    let mut s: fmi2FMUstate = ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(fmu.c, &mut s) }, fmi2OK);
    let a = run(&fmu, 0, 400);
    assert_eq!(fmi2Terminate(fmu.c), fmi2OK);
    assert_eq!(unsafe { fmi2SetFMUstate(fmu.c, s) }, fmi2OK); // back from Terminated
    assert_eq!(run(&fmu, 0, 400), a);
    assert_eq!(unsafe { fmi2FreeFMUstate(fmu.c, &mut s) }, fmi2OK);
}

#[test]
fn state_functions_work_in_the_error_state() {
    // FMI 2.0: after fmi2Error a master may restart from a stored state (fmi2SetFMUstate puts
    // the instance back into the state of the snapshot: here step complete).
    let fmu = Fmu::new("recover");
    fmu.init();
    run(&fmu, 0, 100);
    let mut s: fmi2FMUstate = ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(fmu.c, &mut s) }, fmi2OK);
    let bytes = serialize(&fmu, s);
    let tail = run(&fmu, 100, 200);

    fmu.expect_error(fmu.step(0.5, 1e-3), "does not continue");
    assert_eq!(
        unsafe { fmi2SetFMUstate(fmu.c, s) },
        fmi2OK,
        "{:?}",
        fmu.entries()
    );
    assert_eq!(run(&fmu, 100, 200), tail);

    fmu.expect_error(fmu.step(0.5, 1e-3), "does not continue");
    assert_eq!(serialize(&fmu, s), bytes);
    let mut t: fmi2FMUstate = ptr::null_mut();
    assert_eq!(
        deserialize(&fmu, &bytes, &mut t),
        fmi2OK,
        "{:?}",
        fmu.entries()
    );
    assert_eq!(unsafe { fmi2SetFMUstate(fmu.c, t) }, fmi2OK);
    assert_eq!(run(&fmu, 100, 200), tail);

    // A state taken in the error state restores the error state (and round-trips as bytes).
    fmu.expect_error(fmu.step(0.5, 1e-3), "does not continue");
    let mut e: fmi2FMUstate = ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(fmu.c, &mut e) }, fmi2OK);
    let error_bytes = serialize(&fmu, e);
    assert_eq!(deserialize(&fmu, &error_bytes, &mut e), fmi2OK);
    assert_eq!(unsafe { fmi2SetFMUstate(fmu.c, s) }, fmi2OK);
    assert_eq!(unsafe { fmi2SetFMUstate(fmu.c, e) }, fmi2OK);
    assert_eq!(fmi2EnterInitializationMode(fmu.c), fmi2Error);
    fmu.clear_log();
    for mut state in [s, t, e] {
        assert_eq!(unsafe { fmi2FreeFMUstate(fmu.c, &mut state) }, fmi2OK);
    }
}

#[test]
fn serialize_round_trip_across_instances() {
    let a = Fmu::new("a");
    a.init();
    run(&a, 0, 250);
    let mut s: fmi2FMUstate = ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(a.c, &mut s) }, fmi2OK);
    let bytes = serialize(&a, s);
    let expected = run(&a, 250, 400);

    let b = Fmu::new("b");
    let mut t: fmi2FMUstate = ptr::null_mut();
    assert_eq!(deserialize(&b, &bytes, &mut t), fmi2OK);
    assert_eq!(unsafe { fmi2SetFMUstate(b.c, t) }, fmi2OK);
    assert_eq!(run(&b, 250, 400), expected);
    // Serializing the deserialized state gives the same bytes.
    assert_eq!(serialize(&b, t), bytes);
    // Deserialize into an existing state updates it in place.
    let old = t;
    assert_eq!(deserialize(&b, &bytes, &mut t), fmi2OK);
    assert_eq!(t, old);
    unsafe {
        fmi2FreeFMUstate(a.c, &mut s);
        fmi2FreeFMUstate(b.c, &mut t);
    }
}

#[test]
fn malformed_serialized_states_are_rejected() {
    let fmu = Fmu::new("bytes");
    fmu.init();
    run(&fmu, 0, 20);
    let mut s: fmi2FMUstate = ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(fmu.c, &mut s) }, fmi2OK);
    let good = serialize(&fmu, s);
    let header = 16 + GUID.len();
    let value = |k: usize| header + 8 * k; // byte offset of f64 number k of the payload
    let mut cases: Vec<(Vec<u8>, &str)> = vec![
        (good[..good.len() - 1].to_vec(), "bytes, expected"),
        ([good.clone(), vec![0]].concat(), "bytes, expected"),
        (vec![], "bytes, expected"),
    ];
    let mut patch = |at: usize, bytes: &[u8], needle: &'static str| {
        let mut b = good.clone();
        b[at..at + bytes.len()].copy_from_slice(bytes);
        cases.push((b, needle));
    };
    patch(0, b"X", "magic");
    patch(8, &2u32.to_le_bytes(), "version");
    patch(12, &1u32.to_le_bytes(), "payload length");
    patch(17, b"x", "GUID"); // never a hex digit of the GUID
    patch(value(1), &f64::NAN.to_le_bytes(), "not finite");
    patch(value(6), &f64::INFINITY.to_le_bytes(), "not finite");
    patch(value(0), &3.0f64.to_le_bytes(), "FMU state code");
    patch(value(0), &64.0f64.to_le_bytes(), "FMU state code"); // codes are 1, 2, 4, .., 32
    patch(value(0), &0.0f64.to_le_bytes(), "FMU state code");
    patch(value(3), &0.5f64.to_le_bytes(), "stop-time flag");
    patch(value(5), &(-1.0f64).to_le_bytes(), "J must be"); // model value 0 = J
    patch(value(5 + 7), &9.0f64.to_le_bytes(), "friction model");
    patch(value(5 + 20 + 5), &0.5f64.to_le_bytes(), "direction"); // plant dir
    patch(value(5 + 20 + 8), &0.5f64.to_le_bytes(), "noise position");
    patch(value(5 + 19), &0.5f64.to_le_bytes(), "noise_stream");
    patch(value(5 + 16), &(-2.0f64).to_le_bytes(), "noise_seed");
    patch(value(5 + 17), &1.5f64.to_le_bytes(), "ripple_amplitude");
    for (bytes, needle) in &cases {
        let mut t: fmi2FMUstate = ptr::null_mut();
        let status = deserialize(&fmu, bytes, &mut t);
        fmu.expect_error(status, needle);
        assert!(t.is_null());
        assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    }
    // The good bytes still work and restore the instance.
    let mut t: fmi2FMUstate = ptr::null_mut();
    assert_eq!(deserialize(&fmu, &good, &mut t), fmi2OK);
    assert_eq!(unsafe { fmi2SetFMUstate(fmu.c, t) }, fmi2OK);
    assert_eq!(fmu.step(20e-3, 1e-3), fmi2OK);
}

#[test]
fn bad_state_pointers() {
    let fmu = Fmu::new("ptrs");
    fmu.init();
    let st = unsafe { fmi2GetFMUstate(fmu.c, ptr::null_mut()) };
    fmu.expect_error(st, "must not be NULL");
    assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    let st = unsafe { fmi2SetFMUstate(fmu.c, ptr::null_mut()) };
    fmu.expect_error(st, "not a state of this FMU");
    assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    let mut s: fmi2FMUstate = ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(fmu.c, &mut s) }, fmi2OK);
    let mut small = [0 as fmi2Byte; 8];
    let st = unsafe { fmi2SerializeFMUstate(fmu.c, s, small.as_mut_ptr(), small.len()) };
    fmu.expect_error(st, "needs");
    assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    let st = unsafe { fmi2SerializedFMUstateSize(fmu.c, s, ptr::null_mut()) };
    fmu.expect_error(st, "size must not be NULL");
    unsafe { fmi2FreeFMUstate(fmu.c, &mut s) };
}
