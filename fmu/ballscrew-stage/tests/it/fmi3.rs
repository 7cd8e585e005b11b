//! The FMI 3.0 functions of the library, called through the rlib (the same code as the C ABI of
//! the .so): the same trajectory as FMI 2.0 and as the plant, and the FMI 2.0 glue's bad-input
//! checks (state machine, NaN, NULL, wrong instantiation token) with a log line each.

use ballscrew_model::{FrictionModel, Params, Plant};
use ballscrew_stage::*;
use fmu_export::fmi3::time_vr;
use fmu_export::fmi3::types::fmi3Status::*;
use fmu_export::fmi3::types::*;
use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

use crate::common::{VR_FRICTION, VR_I, VR_J, VR_T_C, VR_T_F, VR_V, VR_X};

const H: f64 = 1e-3;

/// Messages the FMU logged: (status, category, message).
#[derive(Default)]
struct Log(Mutex<Vec<(fmi3Status, String, String)>>);

unsafe extern "C" fn logger(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    let log = unsafe { &*(env as *const Log) };
    let text = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    log.0
        .lock()
        .unwrap()
        .push((status, text(category), text(message)));
}

struct Fmu {
    c: fmi3Instance,
    log: Box<Log>,
}

fn instantiate(name: &str, token: &str, log: &Log) -> fmi3Instance {
    let name = CString::new(name).unwrap();
    let token = CString::new(token).unwrap();
    unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            null(),
            fmi3False,
            fmi3False,
            fmi3False,
            fmi3False,
            null(),
            0,
            log as *const Log as *mut c_void,
            Some(logger),
            None,
        )
    }
}

impl Fmu {
    fn new(name: &str) -> Fmu {
        let log = Box::<Log>::default();
        let c = instantiate(name, GUID, &log);
        assert!(
            !c.is_null(),
            "instantiation failed: {:?}",
            log.0.lock().unwrap()
        );
        Fmu { c, log }
    }
    fn init(&self) {
        assert_eq!(
            fmi3EnterInitializationMode(self.c, 0, 0.0, 0.0, 0, 0.0),
            fmi3OK
        );
        assert_eq!(fmi3ExitInitializationMode(self.c), fmi3OK);
    }
    fn set(&self, vr: u32, v: f64) -> fmi3Status {
        unsafe { fmi3SetFloat64(self.c, &vr, 1, &v, 1) }
    }
    fn get(&self, vr: u32) -> f64 {
        let mut v = f64::NAN;
        assert_eq!(unsafe { fmi3GetFloat64(self.c, &vr, 1, &mut v, 1) }, fmi3OK);
        v
    }
    fn step(&self, t: f64, h: f64) -> fmi3Status {
        let (mut event, mut terminate, mut early, mut last) = (9u8, 9u8, 9u8, f64::NAN);
        let s = unsafe {
            fmi3DoStep(
                self.c,
                t,
                h,
                fmi3True,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        if s == fmi3OK {
            assert_eq!((event, terminate, early), (0, 0, 0));
            assert_eq!(last, t + h);
        }
        s
    }
    /// Asserts fmi3Error and a logged error containing `needle`, then clears the log.
    fn expect_error(&self, status: fmi3Status, needle: &str) {
        let mut log = self.log.0.lock().unwrap();
        assert_eq!(
            status, fmi3Error,
            "expected fmi3Error ({needle}), log: {log:?}"
        );
        assert!(
            log.iter().any(|(s, cat, m)| *s == fmi3Error
                && cat == "logStatusError"
                && m.contains(needle)
                && m.starts_with("test3: ")),
            "no logged error with {needle:?} (and the instance name): {log:?}"
        );
        log.clear();
    }
    fn reinit(&self) {
        assert_eq!(fmi3Reset(self.c), fmi3OK);
        self.init();
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.c) };
    }
}

fn current(k: usize) -> f64 {
    6.0 * (2.0 * std::f64::consts::PI * 1.5 * k as f64 * H).sin()
}

/// 3000 steps of a reversing current: every output bit for bit the plant's and the FMI 2.0
/// path's (the same `Plant::advance` calls), for each friction law set through fmi3SetInt64.
#[test]
fn trajectory_equals_the_plant_and_fmi2() {
    for law in FrictionModel::ALL {
        let fmu = Fmu::new("test3");
        let index = law as i64;
        assert_eq!(
            unsafe { fmi3SetInt64(fmu.c, &VR_FRICTION, 1, &index, 1) },
            fmi3OK
        );
        fmu.init();
        let mut back = -1i64;
        assert_eq!(
            unsafe { fmi3GetInt64(fmu.c, &VR_FRICTION, 1, &mut back, 1) },
            fmi3OK
        );
        assert_eq!(back, index);

        let fmu2 = crate::common::Fmu::new("test2");
        let i = law as i32;
        assert_eq!(
            unsafe { fmi2SetInteger(fmu2.c, &VR_FRICTION, 1, &i) },
            crate::common::fmi2OK
        );
        fmu2.init();
        let c2 = fmu2.c;
        let mut plant = Plant::new(Params {
            friction: law,
            ..Params::default()
        })
        .unwrap();
        let mut reversals = 0;
        let mut last_v: f64 = 0.0;
        for k in 0..3000 {
            let t = k as f64 * H;
            assert_eq!(fmu.set(VR_I, current(k)), fmi3OK);
            unsafe { fmi2SetReal(c2, &VR_I, 1, &current(k)) };
            assert_eq!(fmu.step(t, H), fmi3OK, "step {k}");
            fmi2DoStep(c2, t, H, 1);
            plant.advance(current(k), 0.0, H).unwrap();
            let vrs = [VR_X, VR_V, VR_T_F];
            let (mut out3, mut out2) = ([0.0; 3], [0.0; 3]);
            assert_eq!(
                unsafe { fmi3GetFloat64(fmu.c, vrs.as_ptr(), 3, out3.as_mut_ptr(), 3) },
                fmi3OK
            );
            unsafe { fmi2GetReal(c2, vrs.as_ptr(), 3, out2.as_mut_ptr()) };
            let want = [plant.x(), plant.v(), plant.friction_torque()];
            assert_eq!(
                out3.map(f64::to_bits),
                want.map(f64::to_bits),
                "{}: step {k}",
                law.name()
            );
            assert_eq!(
                out2.map(f64::to_bits),
                want.map(f64::to_bits),
                "{}: step {k}",
                law.name()
            );
            assert_eq!(fmu.get(time_vr::<stage::Stage>()), t + H, "time");
            if out3[1] * last_v < 0.0 {
                reversals += 1;
            }
            if out3[1] != 0.0 {
                last_v = out3[1];
            }
        }
        assert!(reversals >= 3, "{}: {reversals} reversals", law.name());
    }
}

#[test]
fn wrong_token_empty_name_and_unsupported_kinds_do_not_instantiate() {
    let log = Log::default();
    assert!(instantiate("a", "{00000000-0000-8000-8000-000000000000}", &log).is_null());
    assert!(instantiate("", GUID, &log).is_null());
    let null_name = unsafe {
        fmi3InstantiateCoSimulation(
            null(),
            CString::new(GUID).unwrap().as_ptr(),
            null(),
            0,
            0,
            0,
            0,
            null(),
            0,
            &log as *const Log as *mut c_void,
            Some(logger),
            None,
        )
    };
    assert!(null_name.is_null());
    let me = unsafe {
        fmi3InstantiateModelExchange(
            CString::new("me").unwrap().as_ptr(),
            CString::new(GUID).unwrap().as_ptr(),
            null(),
            0,
            0,
            &log as *const Log as *mut c_void,
            Some(logger),
        )
    };
    assert!(me.is_null());
    let entries = log.0.lock().unwrap();
    let errors: Vec<&str> = entries
        .iter()
        .filter(|(s, ..)| *s == fmi3Error)
        .map(|(_, _, m)| m.as_str())
        .collect();
    assert_eq!(errors.len(), 4, "{errors:?}");
    assert!(
        errors[0].contains("wrong instantiation token"),
        "{errors:?}"
    );
    assert!(
        errors[1].contains("must not be NULL or empty"),
        "{errors:?}"
    );
    assert!(
        errors[2].contains("must not be NULL or empty"),
        "{errors:?}"
    );
    assert!(errors[3].contains("co-simulation only"), "{errors:?}");
}

#[test]
fn state_machine() {
    let fmu = Fmu::new("test3");
    // Step before initialization.
    let s = fmu.step(0.0, H);
    fmu.expect_error(s, "illegal call sequence");
    // In the error state getters still work, and reset recovers.
    let mut x = f64::NAN;
    assert_eq!(
        unsafe { fmi3GetFloat64(fmu.c, &VR_X, 1, &mut x, 1) },
        fmi3OK
    );
    fmu.reinit();
    assert_eq!(fmu.step(0.0, H), fmi3OK);
    // Exit twice, enter after initialization, event mode, step mode.
    let s = fmi3ExitInitializationMode(fmu.c);
    fmu.expect_error(s, "illegal call sequence");
    fmu.reinit();
    let s = fmi3EnterInitializationMode(fmu.c, 0, 0.0, 0.0, 0, 0.0);
    fmu.expect_error(s, "illegal call sequence");
    fmu.reinit();
    let s = fmi3EnterStepMode(fmu.c);
    fmu.expect_error(s, "illegal call sequence");
    fmu.reinit();
    // Unsupported functions are rejected, the instance stays usable.
    let s = fmi3EnterEventMode(fmu.c);
    fmu.expect_error(s, "not supported");
    assert_eq!(fmu.step(0.0, H), fmi3OK);
    // A fixed parameter after initialization.
    let s = fmu.set(VR_J, 0.02);
    fmu.expect_error(s, "fixed parameter J cannot be set after initialization");
    fmu.reinit();
    // Terminate, then no more steps.
    assert_eq!(fmi3Terminate(fmu.c), fmi3OK);
    let s = fmu.step(0.0, H);
    fmu.expect_error(s, "illegal call sequence");
}

#[test]
fn nan_bad_values_and_null_pointers() {
    let fmu = Fmu::new("test3");
    for bad in [f64::NAN, f64::INFINITY] {
        let s = fmu.set(VR_I, bad);
        fmu.expect_error(s, "not finite");
        assert_eq!(fmi3Reset(fmu.c), fmi3OK);
    }
    let s = fmu.set(VR_T_C, -1.0);
    fmu.expect_error(s, "outside");
    assert_eq!(fmi3Reset(fmu.c), fmi3OK);
    assert_eq!(fmu.set(VR_T_C, 0.0), fmi3OK, "T_c = 0 is accepted");
    let bad = 7i64;
    let s = unsafe { fmi3SetInt64(fmu.c, &VR_FRICTION, 1, &bad, 1) };
    fmu.expect_error(s, "value 7 is not one of 0 = none, 1 = dahl, 2 = approx");
    assert_eq!(fmi3Reset(fmu.c), fmi3OK);
    // Wrong types, unknown references, time, counts.
    let s = unsafe { fmi3SetInt64(fmu.c, &VR_J, 1, &bad, 1) };
    fmu.expect_error(s, "is of type Float64, not Int64");
    assert_eq!(fmi3Reset(fmu.c), fmi3OK);
    let v = 1i32;
    let s = unsafe { fmi3SetInt32(fmu.c, &VR_FRICTION, 1, &v, 1) };
    fmu.expect_error(s, "is of type Enumeration, not Int32");
    assert_eq!(fmi3Reset(fmu.c), fmi3OK);
    let s = fmu.set(999, 1.0);
    fmu.expect_error(s, "unknown value reference 999");
    assert_eq!(fmi3Reset(fmu.c), fmi3OK);
    let s = fmu.set(time_vr::<stage::Stage>(), 1.0);
    fmu.expect_error(s, "time cannot be set");
    assert_eq!(fmi3Reset(fmu.c), fmi3OK);
    let vals = [1.0, 2.0];
    let s = unsafe { fmi3SetFloat64(fmu.c, &VR_I, 1, vals.as_ptr(), 2) };
    fmu.expect_error(s, "nValues = 2 with nValueReferences = 1");
    assert_eq!(fmi3Reset(fmu.c), fmi3OK);
    // NULL arrays.
    let s = unsafe { fmi3SetFloat64(fmu.c, null(), 1, vals.as_ptr(), 1) };
    fmu.expect_error(s, "valueReferences is NULL");
    assert_eq!(fmi3Reset(fmu.c), fmi3OK);
    let s = unsafe { fmi3GetFloat64(fmu.c, &VR_X, 1, null_mut(), 1) };
    fmu.expect_error(s, "illegal call sequence"); // not yet initialized
    fmu.reinit();
    let s = unsafe { fmi3GetFloat64(fmu.c, &VR_X, 1, null_mut(), 1) };
    fmu.expect_error(s, "values is NULL");
    fmu.reinit();
    let (mut e, mut t, mut r) = (0u8, 0u8, 0u8);
    let s = unsafe { fmi3DoStep(fmu.c, 0.0, H, 1, &mut e, &mut t, &mut r, null_mut()) };
    fmu.expect_error(s, "lastSuccessfulTime must not be NULL");
    fmu.reinit();
    // Bad steps.
    for (t, h, needle) in [
        (0.0, f64::NAN, "not positive and finite"),
        (0.0, -H, "not positive and finite"),
        (f64::NAN, H, "not finite"),
        (1.0, H, "does not continue"),
    ] {
        let s = fmu.step(t, h);
        fmu.expect_error(s, needle);
        fmu.reinit();
    }
    // NULL and foreign instances are errors, not crashes.
    let mut last = 0.0;
    let s = unsafe { fmi3DoStep(null_mut(), 0.0, H, 1, &mut e, &mut t, &mut r, &mut last) };
    assert_eq!(s, fmi3Error);
    let mut junk = [0u64; 8];
    assert_eq!(fmi3Reset(junk.as_mut_ptr() as fmi3Instance), fmi3Error);
}

#[test]
fn fmu_states_round_trip_and_reject_garbage() {
    let fmu = Fmu::new("test3");
    fmu.init();
    for k in 0..500 {
        fmu.set(VR_I, current(k));
        assert_eq!(fmu.step(k as f64 * H, H), fmi3OK);
    }
    let mut state: fmi3FMUState = null_mut();
    assert_eq!(unsafe { fmi3GetFMUState(fmu.c, &mut state) }, fmi3OK);
    let mut size = 0usize;
    assert_eq!(
        unsafe { fmi3SerializedFMUStateSize(fmu.c, state, &mut size) },
        fmi3OK
    );
    let mut bytes = vec![0u8; size];
    assert_eq!(
        unsafe { fmi3SerializeFMUState(fmu.c, state, bytes.as_mut_ptr(), size) },
        fmi3OK
    );
    let run = |from: usize| -> Vec<u64> {
        (from..from + 300)
            .map(|k| {
                fmu.set(VR_I, current(k));
                assert_eq!(fmu.step(k as f64 * H, H), fmi3OK);
                fmu.get(VR_X).to_bits()
            })
            .collect()
    };
    let first = run(500);
    assert_eq!(unsafe { fmi3SetFMUState(fmu.c, state) }, fmi3OK);
    assert_eq!(run(500), first, "restored state continues bit for bit");
    let mut restored: fmi3FMUState = null_mut();
    assert_eq!(
        unsafe { fmi3DeserializeFMUState(fmu.c, bytes.as_ptr(), size, &mut restored) },
        fmi3OK
    );
    assert_eq!(unsafe { fmi3SetFMUState(fmu.c, restored) }, fmi3OK);
    assert_eq!(run(500), first, "deserialized state continues bit for bit");
    // Garbage: a flipped magic byte, a short buffer, a foreign pointer.
    let mut bad = bytes.clone();
    bad[0] ^= 1;
    let mut junk_state: fmi3FMUState = null_mut();
    let s = unsafe { fmi3DeserializeFMUState(fmu.c, bad.as_ptr(), size, &mut junk_state) };
    fmu.expect_error(s, "wrong magic");
    assert_eq!(
        unsafe { fmi3SetFMUState(fmu.c, state) },
        fmi3OK,
        "a good state restores"
    );
    let s = unsafe { fmi3SerializeFMUState(fmu.c, state, bytes.as_mut_ptr(), size - 1) };
    fmu.expect_error(s, "the state needs");
    let mut junk = [0u64; 8];
    let s = unsafe { fmi3SetFMUState(fmu.c, junk.as_mut_ptr() as fmi3FMUState) };
    fmu.expect_error(s, "not a state of this FMU");
    for mut s in [state, restored] {
        assert_eq!(unsafe { fmi3FreeFMUState(fmu.c, &mut s) }, fmi3OK);
        assert!(s.is_null());
    }
}

#[test]
fn logging_is_off_unless_asked_and_events_when_on() {
    let fmu = Fmu::new("test3"); // loggingOn = false
    fmu.init();
    assert_eq!(fmu.step(0.0, H), fmi3OK);
    assert!(
        fmu.log.0.lock().unwrap().is_empty(),
        "nothing logged with logging off"
    );
    let cat = CString::new("logEvents").unwrap();
    let cats = [cat.as_ptr()];
    assert_eq!(
        unsafe { fmi3SetDebugLogging(fmu.c, fmi3True, 1, cats.as_ptr()) },
        fmi3OK
    );
    assert_eq!(fmu.step(H, H), fmi3OK);
    let log = fmu.log.0.lock().unwrap();
    assert!(
        log.iter()
            .any(|(s, c, m)| *s == fmi3OK && c == "logEvents" && m.contains("fmi3DoStep")),
        "{log:?}"
    );
    drop(log);
    let bogus = CString::new("logNothing").unwrap();
    let cats = [bogus.as_ptr()];
    let s = unsafe { fmi3SetDebugLogging(fmu.c, fmi3True, 1, cats.as_ptr()) };
    fmu.expect_error(s, "unknown log category");
    assert_eq!(
        fmu.step(2.0 * H, H),
        fmi3OK,
        "a rejected query leaves the instance usable"
    );
}
