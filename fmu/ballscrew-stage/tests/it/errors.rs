//! Bad input: fmi2Error (or NULL) with a logged message, never a crash or a corrupted instance.

use crate::common::*;
use std::ffi::CString;
use std::ptr;

fn instantiate(
    name: Option<&str>,
    guid: Option<&str>,
    cb: Option<&fmi2CallbackFunctions>,
    ty: fmi2Type,
) -> fmi2Component {
    let name = name.map(|n| CString::new(n).unwrap());
    let guid = guid.map(|g| CString::new(g).unwrap());
    unsafe {
        fmi2Instantiate(
            name.as_ref().map_or(ptr::null(), |n| n.as_ptr()),
            ty,
            guid.as_ref().map_or(ptr::null(), |g| g.as_ptr()),
            ptr::null(),
            cb.map_or(ptr::null(), |c| c as *const _),
            fmi2False,
            fmi2False,
        )
    }
}

#[test]
fn instantiate_rejects_bad_arguments() {
    let log = Log::default();
    let cb = callbacks(&log);
    let errors = |needle: &str| {
        let e = log.entries.lock().unwrap().drain(..).collect::<Vec<_>>();
        assert!(
            e.iter()
                .any(|e| e.message.contains(needle) && e.status == fmi2Error as i32),
            "{needle}: {e:?}"
        );
    };
    assert!(instantiate(
        Some("a"),
        Some("{00000000-0000-0000-0000-000000000000}"),
        Some(&cb),
        fmi2CoSimulation
    )
    .is_null());
    errors("wrong GUID");
    assert!(instantiate(Some("a"), Some(""), Some(&cb), fmi2CoSimulation).is_null());
    errors("wrong GUID");
    assert!(instantiate(Some("a"), None, Some(&cb), fmi2CoSimulation).is_null());
    errors("GUID must not be NULL");
    assert!(instantiate(Some(""), Some(GUID), Some(&cb), fmi2CoSimulation).is_null());
    errors("instance name");
    assert!(instantiate(None, Some(GUID), Some(&cb), fmi2CoSimulation).is_null());
    errors("instance name");
    assert!(instantiate(Some("a"), Some(GUID), Some(&cb), fmi2ModelExchange).is_null());
    errors("co-simulation");
    assert!(instantiate(Some("a"), Some(GUID), None, fmi2CoSimulation).is_null());
    let no_logger = fmi2CallbackFunctions { logger: None, ..cb };
    assert!(instantiate(Some("a"), Some(GUID), Some(&no_logger), fmi2CoSimulation).is_null());
    // The right arguments work.
    let c = instantiate(Some("a"), Some(GUID), Some(&cb), fmi2CoSimulation);
    assert!(!c.is_null());
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn null_component_is_an_error() {
    let c = ptr::null_mut();
    let mut v = 0.0;
    assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2Error);
    assert_eq!(fmi2EnterInitializationMode(c), fmi2Error);
    assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 0), fmi2Error);
    assert_eq!(unsafe { fmi2GetReal(c, &VR_X, 1, &mut v) }, fmi2Error);
    assert_eq!(fmi2Reset(c), fmi2Error);
    assert_eq!(fmi2EnterEventMode(c), fmi2Error);
    unsafe { fmi2FreeInstance(c) }; // ignored
}

#[test]
fn null_arrays_with_nvr_are_errors() {
    let fmu = Fmu::new("nulls");
    fmu.init();
    let v = 1.0;
    let s = unsafe { fmi2SetReal(fmu.c, ptr::null(), 1, &v) };
    fmu.expect_error(s, "vr is NULL");
    assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    fmu.init();
    let s = unsafe { fmi2GetReal(fmu.c, &VR_X, 1, ptr::null_mut()) };
    fmu.expect_error(s, "value is NULL");
    // nvr = 0 with NULL arrays is fine.
    assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    fmu.init();
    assert_eq!(
        unsafe { fmi2GetReal(fmu.c, ptr::null(), 0, ptr::null_mut()) },
        fmi2OK
    );
    assert_eq!(
        unsafe { fmi2SetReal(fmu.c, ptr::null(), 0, ptr::null()) },
        fmi2OK
    );
}

#[test]
fn unknown_and_mistyped_value_references() {
    let fmu = Fmu::new("unknown");
    fmu.init();
    let (s, _) = fmu.get_real(999);
    fmu.expect_error(s, "unknown value reference 999");
    assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    let s = fmu.set_real(VR_FRICTION, 1.0);
    fmu.expect_error(s, "not Real");
    assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    fmu.init();
    let mut b = 0;
    let s = unsafe { fmi2GetBoolean(fmu.c, &VR_X, 1, &mut b) };
    fmu.expect_error(s, "not Boolean");
    assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    fmu.init();
    let mut i = 0;
    let s = unsafe { fmi2GetInteger(fmu.c, &VR_X, 1, &mut i) };
    fmu.expect_error(s, "not Integer");
}

#[test]
fn wrong_state_calls() {
    let fmu = Fmu::new("fsm");
    // doStep before initialization
    let s = fmu.step(0.0, 1e-3);
    fmu.expect_error(s, "illegal call sequence");
    // after an error only getters, reset and free work
    let s = fmi2SetupExperiment(fmu.c, 0, 0.0, 0.0, 0, 0.0);
    fmu.expect_error(s, "illegal call sequence");
    assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    // getter in Instantiated is not allowed
    let (s, _) = fmu.get_real(VR_X);
    fmu.expect_error(s, "illegal call sequence");
    assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    // exit without enter
    let s = fmi2ExitInitializationMode(fmu.c);
    fmu.expect_error(s, "illegal call sequence");
    assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    fmu.init();
    let s = fmi2EnterInitializationMode(fmu.c);
    fmu.expect_error(s, "illegal call sequence");
    assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    fmu.init();
    assert_eq!(fmi2Terminate(fmu.c), fmi2OK);
    let s = fmu.step(0.0, 1e-3);
    fmu.expect_error(s, "illegal call sequence");
    // getters still work in the error state
    assert!(fmu.get_real(VR_X).0 == fmi2OK);
    assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    fmu.init();
    assert_eq!(fmu.step(0.0, 1e-3), fmi2OK);
}

#[test]
fn non_finite_inputs_and_bad_parameters() {
    let fmu = Fmu::new("values");
    fmu.init();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let s = fmu.set_real(VR_I, bad);
        fmu.expect_error(s, "not finite");
        assert_eq!(fmi2Reset(fmu.c), fmi2OK);
        fmu.init();
        assert_eq!(fmu.real(VR_I), 0.0, "the bad value must not be applied");
    }
    assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    for (vr, bad, needle) in [
        (VR_J, 0.0, "J must be finite and > 0"),
        (VR_K_T, -1.0, "outside"),
        (VR_R, 0.0, "R must be"),
        (VR_T_C, -1e-300, "outside"),
        (VR_T_C, f64::NAN, "not finite"),
        (VR_T_C, f64::INFINITY, "not finite"),
        (VR_X_REGION, 0.0, "x_region must be"),
        (VR_X_MU, 0.0, "x_mu must be"),
        (VR_MAX_SUBSTEP, 0.0, "max_substep must be"),
        (VR_D, -0.1, "outside"),
        (VR_J, f64::NAN, "not finite"),
    ] {
        let s = fmu.set_real(vr, bad);
        fmu.expect_error(s, needle);
        assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    }
    let bad = 7;
    let s = unsafe { fmi2SetInteger(fmu.c, &VR_FRICTION, 1, &bad) };
    fmu.expect_error(s, "value 7 is not one of 0 = none, 1 = dahl, 2 = approx");
    assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    // A multi-value set that fails part-way sets nothing.
    let vrs = [VR_D, VR_J];
    let vals = [0.7, 0.0];
    let s = unsafe { fmi2SetReal(fmu.c, vrs.as_ptr(), 2, vals.as_ptr()) };
    fmu.expect_error(s, "J must be");
    assert_eq!(fmi2EnterInitializationMode(fmu.c), fmi2Error); // error state
    fmu.clear_log();
    assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    // Outputs cannot be set.
    let s = fmu.set_real(VR_X, 1.0);
    fmu.expect_error(s, "cannot be set");
}

#[test]
fn rollback_of_partial_set() {
    let fmu = Fmu::new("rollback");
    let vrs = [VR_D, VR_J];
    let vals = [0.7, 0.0];
    // both pass the table checks (min 0), the model rejects J = 0 after D was set
    let s = unsafe { fmi2SetReal(fmu.c, vrs.as_ptr(), 2, vals.as_ptr()) };
    fmu.expect_error(s, "J must be");
    // getters work in the error state: D must still be its start value
    assert_eq!(fmu.real(VR_D), ballscrew_model::Params::default().d);
}

#[test]
fn fixed_parameter_after_initialization() {
    let fmu = Fmu::new("fixed");
    fmu.init();
    let s = fmu.set_real(VR_J, 0.02);
    fmu.expect_error(s, "fixed parameter J cannot be set after initialization");
    assert_eq!(fmu.real(VR_J), ballscrew_model::Params::default().j);
    assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    fmu.init();
    let m = 0;
    let s = unsafe { fmi2SetInteger(fmu.c, &VR_FRICTION, 1, &m) };
    fmu.expect_error(s, "fixed parameter friction_model");
}

#[test]
fn bad_communication_points_and_steps() {
    let fmu = Fmu::new("steps");
    let reinit = || {
        assert_eq!(fmi2Reset(fmu.c), fmi2OK);
        fmu.init();
        assert_eq!(fmu.step(0.0, 1e-3), fmi2OK);
    };
    reinit();
    let x = fmu.real(VR_X);
    for (t, h, needle) in [
        (2e-3, 1e-3, "does not continue"),
        (0.0, 1e-3, "does not continue"),
        (f64::NAN, 1e-3, "not finite"),
        (1e-3, 0.0, "not positive"),
        (1e-3, -1e-3, "not positive"),
        (1e-3, f64::NAN, "not positive"),
        (1e-3, f64::INFINITY, "not positive"),
    ] {
        let s = fmu.step(t, h);
        fmu.expect_error(s, needle);
        assert_eq!(fmu.real(VR_X).to_bits(), x.to_bits(), "state unchanged");
        reinit();
    }
    // Within the tolerance is accepted: k*Ts style points.
    assert_eq!(fmu.step(1e-3 + 1e-13, 1e-3), fmi2OK);
    let t = 2e-3 * (1.0 + 5e-10);
    assert_eq!(fmu.step(t, 1e-3), fmi2OK);
}

#[test]
fn step_past_stop_time() {
    let fmu = Fmu::new("stop");
    fmu.init_with_stop(Some(2e-3));
    assert_eq!(fmu.step(0.0, 1e-3), fmi2OK);
    assert_eq!(fmu.step(1e-3, 1e-3), fmi2OK);
    let s = fmu.step(2e-3, 1e-3);
    fmu.expect_error(s, "past the stop time");
    assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    let s = fmi2SetupExperiment(fmu.c, 0, 0.0, 1.0, 1, 0.5);
    fmu.expect_error(s, "stopTime");
}

#[test]
fn unsupported_functions_and_status_queries() {
    let fmu = Fmu::new("unsupported");
    fmu.init();
    let s = fmi2CancelStep(fmu.c);
    fmu.expect_error(s, "not supported");
    let s = fmi2SetRealInputDerivatives(fmu.c, &VR_I, 1, &1, &0.0);
    fmu.expect_error(s, "not supported");
    let mut v = 0.0;
    let s = fmi2GetRealOutputDerivatives(fmu.c, &VR_X, 1, &1, &mut v);
    fmu.expect_error(s, "not supported");
    let s = fmi2GetDirectionalDerivative(fmu.c, &VR_X, 1, &VR_I, 1, &1.0, &mut v);
    fmu.expect_error(s, "not supported");
    let s = fmi2EnterEventMode(fmu.c);
    fmu.expect_error(s, "co-simulation only");
    let s = fmi2GetDerivatives(fmu.c, &mut v, 1);
    fmu.expect_error(s, "co-simulation only");
    // Status the slave cannot give is fmi2Discard (FMI 2.0); a value that is no status kind is
    // an error.
    let mut st = fmi2OK;
    assert_eq!(
        unsafe { fmi2GetStatus(fmu.c, fmi2DoStepStatus, &mut st) },
        fmi2Discard
    );
    assert_eq!(
        unsafe { fmi2GetRealStatus(fmu.c, fmi2DoStepStatus, &mut v) },
        fmi2Discard
    );
    let mut b = 0;
    assert_eq!(
        unsafe { fmi2GetBooleanStatus(fmu.c, fmi2LastSuccessfulTime, &mut b) },
        fmi2Discard
    );
    let s = unsafe { fmi2GetRealStatus(fmu.c, 7, &mut v) };
    fmu.expect_error(s, "not an fmi2StatusKind");
    let mut i = 0;
    let s = fmi2GetIntegerStatus(fmu.c, fmi2DoStepStatus, &mut i);
    fmu.expect_error(s, "not supported");
    let mut p = ptr::null();
    let s = fmi2GetStringStatus(fmu.c, fmi2PendingStatus, &mut p);
    fmu.expect_error(s, "not supported");
    let bad = CString::new("logNothing").unwrap();
    let cats = [bad.as_ptr()];
    let s = unsafe { fmi2SetDebugLogging(fmu.c, fmi2True, 1, cats.as_ptr()) };
    fmu.expect_error(s, "unknown log category");
    // Rejected queries leave the instance usable.
    assert_eq!(fmu.step(0.0, 1e-3), fmi2OK);
}

#[test]
fn messages_with_percent_are_escaped() {
    // An unknown category containing a format directive must arrive literally.
    let fmu = Fmu::new("pct");
    let bad = CString::new("log%s%n").unwrap();
    let cats = [bad.as_ptr()];
    let s = unsafe { fmi2SetDebugLogging(fmu.c, fmi2True, 1, cats.as_ptr()) };
    fmu.expect_error(s, "log%s%n");
}

/// `T_c = 0` is accepted with every friction law and makes the axis frictionless: T_f reads 0
/// and 1 A from rest follows the closed form of `J th'' + D th' = K_T i` to 1e-12 m (RK4's error
/// at the default sub-step is ~2e-13 relative, see the model's no-friction test).
#[test]
fn zero_coulomb_friction_is_accepted_for_every_law() {
    let p = ballscrew_model::Params::default();
    for law in 0..3 {
        let fmu = Fmu::new("frictionless");
        assert_eq!(fmu.set_real(VR_T_C, 0.0), fmi2OK);
        assert_eq!(
            unsafe { fmi2SetInteger(fmu.c, &VR_FRICTION, 1, &law) },
            fmi2OK
        );
        fmu.init();
        assert_eq!(fmu.real(VR_T_C), 0.0);
        assert_eq!(fmu.set_real(VR_I, 1.0), fmi2OK);
        let tau = p.j / p.d;
        let mut worst: f64 = 0.0;
        for k in 0..3000 {
            assert_eq!(fmu.step(k as f64 * 1e-3, 1e-3), fmi2OK);
            let t = (k + 1) as f64 * 1e-3;
            let x = p.r * p.k_t / p.d * (t - tau * (1.0 - (-t / tau).exp()));
            let [xf, _, tf] = fmu.outputs();
            assert_eq!(tf, 0.0, "law {law}: T_f at step {k}");
            worst = worst.max((xf - x).abs());
        }
        assert!(
            worst < 1e-12,
            "law {law}: max |x - closed form| = {worst:e} m"
        );
    }
}
