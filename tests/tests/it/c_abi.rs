//! Negative and concurrency tests through the real C ABI of the packaged shared library
//! (`binaries/linux64/BallScrewStage.so` from the unzipped FMU, loaded with libloading, the
//! FMI 2.0 function types declared in `cross_tests::capi`).
//!
//! Every rejected call must return fmi2Error (3) and log a message through the callback that
//! carries the instance name; afterwards the instance must still work: reset, initialise, and a
//! fresh simulation matches `ballscrew_model::Plant` bit for bit (same calls with the same
//! arguments, so no tolerance).

use std::ffi::{c_int, CString};
use std::ptr::{null, null_mut};

use ballscrew_model::FrictionModel;
use cross_tests::capi::{
    self, callbacks, CallbackFunctions, Instance, Loaded, LogSink, CO_SIMULATION, ERROR, FALSE,
    MODEL_EXCHANGE, OK, TRUE,
};
use cross_tests::{assert_bitwise_eq, params, reference, t_k, Drive, H, N};

/// Steps of the fresh simulation after an error (0.5 s: past the first reversal).
const N_AFTER: usize = 500;

/// After an error: reset, initialise, simulate, compare with the plant.
fn recovers(inst: &Instance, what: &str) {
    assert_eq!(inst.reset(), OK, "{what}: fmi2Reset after the error");
    inst.init();
    let got = inst.trajectory(Drive::default(), N_AFTER);
    let want = reference(params(FrictionModel::Dahl), Drive::default(), N_AFTER);
    assert_bitwise_eq(&format!("{what}: fresh run after reset"), &got, &want);
    inst.take_logs();
}

fn initialised<'a>(fmu: &'a Loaded, name: &str) -> Instance<'a> {
    let inst = fmu.instance(name, true);
    inst.init();
    inst
}

#[test]
fn exports_every_fmi2_cs_function() {
    let fmu = Loaded::new();
    // SAFETY: the library is loaded again only to look symbols up.
    let lib = unsafe { libloading::Library::new(&fmu.lib_path) }.unwrap();
    let missing: Vec<_> = capi::ALL_CS_SYMBOLS
        .iter()
        .filter(|name| unsafe { lib.get::<*const ()>(**name) }.is_err())
        .collect();
    assert!(missing.is_empty(), "missing FMI 2.0 symbols: {missing:?}");
    let version = unsafe { std::ffi::CStr::from_ptr((fmu.api.get_version)()) };
    assert_eq!(version.to_str().unwrap(), "2.0");
    let platform = unsafe { std::ffi::CStr::from_ptr((fmu.api.get_types_platform)()) };
    assert_eq!(platform.to_str().unwrap(), "default");
}

#[test]
fn c_abi_run_matches_plant() {
    let fmu = Loaded::new();
    let inst = initialised(&fmu, "plain");
    let got = inst.trajectory(Drive::default(), N);
    assert_bitwise_eq(
        "C ABI vs Plant",
        &got,
        &reference(params(FrictionModel::Dahl), Drive::default(), N),
    );
    assert_eq!(inst.terminate(), OK);
    let errors: Vec<_> = inst
        .take_logs()
        .into_iter()
        .filter(|r| r.status >= ERROR)
        .collect();
    assert!(
        errors.is_empty(),
        "errors logged in a clean run: {errors:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// fmi2Instantiate

fn instantiate_raw(
    fmu: &Loaded,
    name: Option<&str>,
    kind: c_int,
    guid: Option<&str>,
    callbacks: *const CallbackFunctions,
) -> capi::Component {
    let name = name.map(|n| CString::new(n).unwrap());
    let guid = guid.map(|g| CString::new(g).unwrap());
    unsafe {
        (fmu.api.instantiate)(
            name.as_ref().map_or(null(), |n| n.as_ptr()),
            kind,
            guid.as_ref().map_or(null(), |g| g.as_ptr()),
            fmu.resource_uri.as_ptr(),
            callbacks,
            FALSE,
            TRUE,
        )
    }
}

#[test]
fn instantiate_rejects_bad_arguments() {
    let fmu = Loaded::new();
    let guid = fmu.guid.to_str().unwrap().to_owned();
    let sink = LogSink::default();
    let cbs = callbacks(&sink);

    let c = instantiate_raw(
        &fmu,
        Some("wrong-guid"),
        CO_SIMULATION,
        Some("{bad}"),
        &*cbs,
    );
    assert!(
        c.is_null(),
        "wrong GUID: fmi2Instantiate did not return NULL"
    );
    let logs = std::mem::take(&mut *sink.0.lock().unwrap());
    assert!(
        logs.iter()
            .any(|r| r.status == ERROR && r.instance == "wrong-guid"),
        "wrong GUID: no error logged with the instance name: {logs:?}"
    );

    for (what, name, kind, g) in [
        ("empty GUID", Some("x"), CO_SIMULATION, Some("")),
        ("NULL GUID", Some("x"), CO_SIMULATION, None),
        (
            "empty instance name",
            Some(""),
            CO_SIMULATION,
            Some(guid.as_str()),
        ),
        (
            "NULL instance name",
            None,
            CO_SIMULATION,
            Some(guid.as_str()),
        ),
        (
            "ModelExchange from a CS-only FMU",
            Some("x"),
            MODEL_EXCHANGE,
            Some(guid.as_str()),
        ),
        ("unknown fmi2Type", Some("x"), 7, Some(guid.as_str())),
    ] {
        let c = instantiate_raw(&fmu, name, kind, g, &*cbs);
        assert!(c.is_null(), "{what}: fmi2Instantiate did not return NULL");
    }

    let c = instantiate_raw(&fmu, Some("x"), CO_SIMULATION, Some(&guid), null());
    assert!(
        c.is_null(),
        "NULL callbacks: fmi2Instantiate did not return NULL"
    );

    let no_logger = CallbackFunctions {
        logger: None,
        ..*callbacks(&sink)
    };
    let c = instantiate_raw(&fmu, Some("x"), CO_SIMULATION, Some(&guid), &no_logger);
    assert!(
        c.is_null(),
        "NULL logger: fmi2Instantiate did not return NULL"
    );

    // And the right arguments work (so the NULLs above are not an accident of this harness).
    let c = instantiate_raw(&fmu, Some("fine"), CO_SIMULATION, Some(&guid), &*cbs);
    assert!(
        !c.is_null(),
        "valid arguments: fmi2Instantiate returned NULL"
    );
    unsafe { (fmu.api.free_instance)(c) };
}

#[test]
fn resource_location_may_be_null() {
    // Masters such as the FMI Compliance Checker may pass NULL; the FMU has no resources.
    let fmu = Loaded::new();
    let sink = LogSink::default();
    let cbs = callbacks(&sink);
    let name = CString::new("no-resources").unwrap();
    let c = unsafe {
        (fmu.api.instantiate)(
            name.as_ptr(),
            CO_SIMULATION,
            fmu.guid.as_ptr(),
            null(),
            &*cbs,
            FALSE,
            FALSE,
        )
    };
    assert!(
        !c.is_null(),
        "fmi2Instantiate with a NULL resource location"
    );
    unsafe { (fmu.api.free_instance)(c) };
}

// ---------------------------------------------------------------------------------------------
// NULL arguments

#[test]
fn null_component_is_an_error() {
    let fmu = Loaded::new();
    let api = &fmu.api;
    let vr = [fmu.vrs.x];
    let mut value = [0.0];
    let mut state: capi::FmuState = null_mut();
    unsafe {
        assert_eq!((api.do_step)(null_mut(), 0.0, H, TRUE), ERROR, "doStep");
        assert_eq!(
            (api.setup_experiment)(null_mut(), FALSE, 0.0, 0.0, FALSE, 0.0),
            ERROR,
            "setupExperiment"
        );
        assert_eq!((api.enter_initialization_mode)(null_mut()), ERROR);
        assert_eq!((api.exit_initialization_mode)(null_mut()), ERROR);
        assert_eq!((api.terminate)(null_mut()), ERROR, "terminate");
        assert_eq!((api.reset)(null_mut()), ERROR, "reset");
        assert_eq!(
            (api.get_real)(null_mut(), vr.as_ptr(), 1, value.as_mut_ptr()),
            ERROR,
            "getReal"
        );
        assert_eq!(
            (api.set_real)(null_mut(), vr.as_ptr(), 1, value.as_ptr()),
            ERROR,
            "setReal"
        );
        assert_eq!((api.get_fmu_state)(null_mut(), &mut state), ERROR);
        assert_eq!((api.set_fmu_state)(null_mut(), null_mut()), ERROR);
        assert_eq!(
            (api.set_debug_logging)(null_mut(), TRUE, 0, null()),
            ERROR,
            "setDebugLogging"
        );
        // Freeing NULL is a no-op (must not crash).
        (api.free_instance)(null_mut());
    }
}

type Call = Box<dyn Fn(&Instance) -> c_int>;

/// Runs each call on a fresh, initialised instance (10 steps in): it must be rejected, then the
/// instance must recover.
fn each_rejected(fmu: &Loaded, name: &str, cases: Vec<(&str, Call)>) {
    for (what, call) in cases {
        let inst = initialised(fmu, name);
        inst.run(Drive::default(), 0, 10);
        inst.take_logs();
        inst.expect_error(call(&inst), what);
        recovers(&inst, what);
    }
}

#[test]
fn null_arrays_with_positive_count_are_errors() {
    let fmu = Loaded::new();
    let vrs = fmu.vrs;
    let cases: Vec<(&str, Call)> = vec![
        (
            "getReal NULL vr",
            Box::new(|i| unsafe { (i.api().get_real)(i.c, null(), 1, [0.0].as_mut_ptr()) }),
        ),
        (
            "getReal NULL value",
            Box::new(move |i| unsafe { (i.api().get_real)(i.c, [vrs.x].as_ptr(), 1, null_mut()) }),
        ),
        (
            "setReal NULL vr",
            Box::new(|i| unsafe { (i.api().set_real)(i.c, null(), 1, [0.0].as_ptr()) }),
        ),
        (
            "setReal NULL value",
            Box::new(move |i| unsafe { (i.api().set_real)(i.c, [vrs.i].as_ptr(), 1, null()) }),
        ),
        (
            "getInteger NULL vr",
            Box::new(|i| unsafe { (i.api().get_integer)(i.c, null(), 1, [0].as_mut_ptr()) }),
        ),
        (
            "getInteger NULL value",
            Box::new(move |i| unsafe {
                (i.api().get_integer)(i.c, [vrs.friction_model].as_ptr(), 1, null_mut())
            }),
        ),
        (
            "setInteger NULL value",
            Box::new(move |i| unsafe {
                (i.api().set_integer)(i.c, [vrs.friction_model].as_ptr(), 1, null())
            }),
        ),
        (
            "getFMUstate NULL out pointer",
            Box::new(|i| unsafe { (i.api().get_fmu_state)(i.c, null_mut()) }),
        ),
        (
            "setFMUstate NULL state",
            Box::new(|i| unsafe { (i.api().set_fmu_state)(i.c, null_mut()) }),
        ),
        (
            "serializedFMUstateSize NULL size",
            Box::new(|i| {
                let s = i.get_state();
                let status = unsafe { (i.api().serialized_fmu_state_size)(i.c, s, null_mut()) };
                i.free_state(s);
                status
            }),
        ),
        (
            "serializeFMUstate NULL buffer",
            Box::new(|i| {
                let s = i.get_state();
                let size = i.serialize(s).len();
                let status = unsafe { (i.api().serialize_fmu_state)(i.c, s, null_mut(), size) };
                i.free_state(s);
                status
            }),
        ),
        (
            "serializeFMUstate buffer too small",
            Box::new(|i| {
                let s = i.get_state();
                let mut buf = vec![0u8; i.serialize(s).len() - 1];
                let status = unsafe {
                    (i.api().serialize_fmu_state)(i.c, s, buf.as_mut_ptr().cast(), buf.len())
                };
                i.free_state(s);
                status
            }),
        ),
        (
            "deSerializeFMUstate NULL bytes",
            Box::new(|i| {
                let mut out: capi::FmuState = null_mut();
                unsafe { (i.api().de_serialize_fmu_state)(i.c, null(), 64, &mut out) }
            }),
        ),
    ];
    each_rejected(&fmu, "null-arrays", cases);

    // Zero elements with NULL arrays are fine.
    let inst = initialised(&fmu, "zero-elements");
    unsafe {
        assert_eq!((inst.api().get_real)(inst.c, null(), 0, null_mut()), OK);
        assert_eq!((inst.api().set_real)(inst.c, null(), 0, null()), OK);
    }
}

#[test]
fn unknown_value_reference_is_an_error() {
    let fmu = Loaded::new();
    let vrs = fmu.vrs;
    let cases: Vec<(&str, Call)> = vec![
        (
            "getReal unknown vr",
            Box::new(move |i| i.get_real(&[vrs.x, vrs.unknown]).0),
        ),
        (
            "setReal unknown vr",
            Box::new(move |i| i.set_real(&[vrs.unknown], &[1.0])),
        ),
        (
            "getInteger unknown vr",
            Box::new(move |i| i.get_integer(&[vrs.unknown]).0),
        ),
        (
            "setInteger unknown vr",
            Box::new(move |i| i.set_integer(&[vrs.unknown], &[1])),
        ),
        (
            "getReal vr u32::MAX",
            Box::new(|i| i.get_real(&[u32::MAX]).0),
        ),
    ];
    each_rejected(&fmu, "unknown-vr", cases);
}

#[test]
fn outputs_cannot_be_set() {
    let fmu = Loaded::new();
    let vrs = fmu.vrs;
    let cases: Vec<(&str, Call)> = vec![
        (
            "setReal on the output x",
            Box::new(move |i| i.set_real(&[vrs.x], &[1.0])),
        ),
        (
            "setReal on the output T_f",
            Box::new(move |i| i.set_real(&[vrs.t_f], &[0.0])),
        ),
    ];
    each_rejected(&fmu, "set-output", cases);
}

// ---------------------------------------------------------------------------------------------
// Call sequence

#[test]
fn do_step_before_initialization_is_an_error() {
    let fmu = Loaded::new();
    let inst = fmu.instance("early-step", true);
    inst.expect_error(inst.do_step(0.0, H), "doStep in Instantiated");
    recovers(&inst, "doStep before init");

    let inst = fmu.instance("step-in-init", true);
    assert_eq!(inst.setup(), OK);
    assert_eq!(inst.enter_init(), OK);
    inst.expect_error(inst.do_step(0.0, H), "doStep in Initialization Mode");
    recovers(&inst, "doStep in init mode");
}

#[test]
fn setup_experiment_after_initialization_is_an_error() {
    let fmu = Loaded::new();
    let inst = initialised(&fmu, "late-setup");
    inst.expect_error(inst.setup(), "setupExperiment in Step Mode");
    recovers(&inst, "late setupExperiment");
}

#[test]
fn exit_initialization_without_enter_is_an_error() {
    let fmu = Loaded::new();
    let inst = fmu.instance("exit-first", true);
    assert_eq!(inst.setup(), OK);
    inst.expect_error(inst.exit_init(), "exitInitializationMode in Instantiated");
    recovers(&inst, "exit before enter");

    let inst = initialised(&fmu, "enter-twice");
    inst.expect_error(inst.enter_init(), "enterInitializationMode in Step Mode");
    recovers(&inst, "enter twice");
}

#[test]
fn do_step_after_terminate_is_an_error() {
    let fmu = Loaded::new();
    let inst = initialised(&fmu, "after-terminate");
    inst.run(Drive::default(), 0, 10);
    assert_eq!(inst.terminate(), OK);
    inst.expect_error(inst.do_step(t_k(10), H), "doStep after terminate");
    recovers(&inst, "doStep after terminate");
}

#[test]
fn fixed_parameters_cannot_change_after_initialization() {
    let fmu = Loaded::new();
    let vrs = fmu.vrs;
    let mut cases: Vec<(&str, Call)> = [
        ("setReal J after initialization", vrs.j),
        ("setReal D after initialization", vrs.d),
        ("setReal K_T after initialization", vrs.k_t),
        ("setReal R after initialization", vrs.r),
        ("setReal T_c after initialization", vrs.t_c),
        ("setReal x_region after initialization", vrs.x_region),
        ("setReal x_mu after initialization", vrs.x_mu),
    ]
    .into_iter()
    .map(|(what, vr)| {
        let call: Call = Box::new(move |i: &Instance| {
            let (_, before) = i.get_real(&[vr]);
            i.set_real(&[vr], &[before[0] * 2.0])
        });
        (what, call)
    })
    .collect();
    cases.push((
        "setInteger friction_model after initialization",
        Box::new(move |i| i.set_integer(&[vrs.friction_model], &[2])),
    ));
    each_rejected(&fmu, "late-param", cases);
}

#[test]
fn invalid_parameter_values_are_rejected() {
    let fmu = Loaded::new();
    let vrs = fmu.vrs;
    // Each may be refused by the setter or, at the latest, by initialization; never accepted.
    let cases: [(&str, Call); 5] = [
        ("J = -1", Box::new(move |i| i.set_real(&[vrs.j], &[-1.0]))),
        (
            "T_c = NaN",
            Box::new(move |i| i.set_real(&[vrs.t_c], &[f64::NAN])),
        ),
        ("R = 0", Box::new(move |i| i.set_real(&[vrs.r], &[0.0]))),
        (
            "x_region = inf",
            Box::new(move |i| i.set_real(&[vrs.x_region], &[f64::INFINITY])),
        ),
        (
            "friction_model = 7",
            Box::new(move |i| i.set_integer(&[vrs.friction_model], &[7])),
        ),
    ];
    for (what, set) in cases {
        let inst = fmu.instance("bad-param", true);
        let mut statuses = vec![set(&inst)];
        if statuses[0] == OK {
            statuses.push(inst.setup());
            statuses.push(inst.enter_init());
            statuses.push(inst.exit_init());
        }
        let first_error = statuses.iter().copied().find(|&s| s != OK);
        inst.expect_error(
            first_error.unwrap_or(OK),
            &format!("{what}: statuses {statuses:?}"),
        );
        recovers(&inst, what);
    }
}

// ---------------------------------------------------------------------------------------------
// Inputs

#[test]
fn non_finite_inputs_are_errors() {
    let fmu = Loaded::new();
    let vrs = fmu.vrs;
    for (what, vr, value) in [
        ("i = NaN", vrs.i, f64::NAN),
        ("i = +inf", vrs.i, f64::INFINITY),
        ("i = -inf", vrs.i, f64::NEG_INFINITY),
        ("T_ext = NaN", vrs.t_ext, f64::NAN),
        ("T_ext = inf", vrs.t_ext, f64::INFINITY),
    ] {
        let inst = initialised(&fmu, "non-finite");
        inst.run(Drive::default(), 0, 100);
        let (_, before) = inst.get_real(&[vr]);
        inst.expect_error(inst.set_real(&[vr], &[value]), what);
        // The rejected value was not stored: reading the input back gives the last good value.
        let (status, after) = inst.get_real(&[vr]);
        if status == OK {
            assert_eq!(
                after[0].to_bits(),
                before[0].to_bits(),
                "{what}: input read back"
            );
        }
        recovers(&inst, what);
    }

    // In Initialization Mode, and as the second element of a longer array.
    let inst = fmu.instance("non-finite-init", true);
    assert_eq!(inst.setup(), OK);
    assert_eq!(inst.enter_init(), OK);
    inst.expect_error(inst.set_real(&[vrs.i], &[f64::NAN]), "i = NaN in init mode");
    recovers(&inst, "NaN in init mode");
    let inst = initialised(&fmu, "non-finite-array");
    let status = inst.set_real(&[vrs.i, vrs.t_ext], &[1.0, f64::NAN]);
    inst.expect_error(status, "[i, T_ext] = [1, NaN]");
    recovers(&inst, "NaN second element");
}

// ---------------------------------------------------------------------------------------------
// fmi2DoStep arguments

#[test]
fn do_step_rejects_bad_communication_points_and_steps() {
    let fmu = Loaded::new();
    let cases = [
        ("jump ahead", 0.5, H),
        ("go back", 0.0, H),
        ("step 0", t_k(10), 0.0),
        ("negative step", t_k(10), -H),
        ("NaN step", t_k(10), f64::NAN),
        ("infinite step", t_k(10), f64::INFINITY),
        ("NaN time", f64::NAN, H),
        ("infinite time", f64::INFINITY, H),
        ("off by 1e-6 s", t_k(10) + 1e-6, H),
    ];
    for (what, t, h) in cases {
        let inst = initialised(&fmu, "bad-step");
        inst.run(Drive::default(), 0, 10);
        inst.expect_error(
            inst.do_step(t, h),
            &format!("doStep {what} (t = {t}, h = {h})"),
        );
        recovers(&inst, what);
    }
}

#[test]
fn do_step_accepts_a_master_s_rounding() {
    // docs/protocol.md: a communication point continuing the last step within 1e-9 (relative) or
    // 1e-12 s is accepted. A master computing k*Ts lands within a few ulps of the FMU's sum.
    let fmu = Loaded::new();
    let inst = initialised(&fmu, "rounding");
    inst.run(Drive::default(), 0, 10);
    assert_eq!(inst.do_step(t_k(10) + 4e-13, H), OK, "t + 4e-13 s");
    assert_eq!(
        inst.do_step(t_k(11) * (1.0 - 5e-10), H),
        OK,
        "t (1 - 5e-10)"
    );
    assert!(inst.take_logs().iter().all(|r| r.status < ERROR));
}

// ---------------------------------------------------------------------------------------------
// Serialized FMU state

#[test]
fn malformed_serialized_state_is_an_error() {
    let fmu = Loaded::new();
    let bytes = {
        let inst = initialised(&fmu, "good-bytes");
        inst.run(Drive::default(), 0, 700);
        let s = inst.get_state();
        let bytes = inst.serialize(s);
        inst.free_state(s);
        bytes
    };
    let mut wrong_magic = bytes.clone();
    wrong_magic[0] ^= 0xff;
    let mut longer = bytes.clone();
    longer.push(0);
    let garbage: Vec<u8> = (0..bytes.len())
        .map(|k| (k as u32).wrapping_mul(2_654_435_761).to_le_bytes()[3])
        .collect();
    for (what, b) in [
        ("empty", Vec::new()),
        ("one byte", bytes[..1].to_vec()),
        ("truncated by one byte", bytes[..bytes.len() - 1].to_vec()),
        ("half", bytes[..bytes.len() / 2].to_vec()),
        ("one byte too long", longer),
        ("wrong magic", wrong_magic),
        ("garbage", garbage),
    ] {
        // A fresh instance per case, so that each case reaches the decoder.
        let inst = initialised(&fmu, "bad-bytes");
        inst.run(Drive::default(), 0, 10);
        let (status, state) = inst.deserialize(&b);
        inst.expect_error(status, &format!("deSerializeFMUstate of {what} bytes"));
        assert!(
            state.is_null(),
            "{what}: a state was returned with the error"
        );
        recovers(&inst, what);
    }
}

#[test]
fn a_stored_state_recovers_from_an_error() {
    // FMI 2.0: "If one of the functions returns fmi2Error, it can be tried to restart the
    // simulation from a formerly stored FMU state by calling fmi2SetFMUstate": the FMU-state
    // functions are allowed in the Error state (as in the Reference FMUs' state masks).
    let fmu = Loaded::new();
    let inst = initialised(&fmu, "recover");
    inst.run(Drive::default(), 0, 700);
    let s = inst.get_state();
    let bytes = inst.serialize(s);
    let tail = inst.run(Drive::default(), 700, N);

    inst.expect_error(inst.do_step(0.5, H), "doStep that does not continue");
    let status = unsafe { (inst.api().set_fmu_state)(inst.c, s) };
    assert_eq!(
        status,
        OK,
        "fmi2SetFMUstate after an error; log: {:?}",
        inst.take_logs()
    );
    assert_bitwise_eq(
        "remainder after set_fmu_state",
        &inst.run(Drive::default(), 700, N),
        &tail,
    );

    inst.expect_error(inst.do_step(0.5, H), "doStep that does not continue");
    let (status, restored) = inst.deserialize(&bytes);
    assert_eq!(
        status,
        OK,
        "fmi2DeSerializeFMUstate after an error; log: {:?}",
        inst.take_logs()
    );
    assert_eq!(unsafe { (inst.api().set_fmu_state)(inst.c, restored) }, OK);
    assert_bitwise_eq(
        "remainder after deserialize",
        &inst.run(Drive::default(), 700, N),
        &tail,
    );
    inst.free_state(restored);
    inst.free_state(s);
}

#[test]
fn fmu_state_round_trip_through_c_abi() {
    let fmu = Loaded::new();
    let drive = Drive {
        gain: 0.9,
        with_ext_torque: true,
    };
    let inst = fmu.instance("state-c", true);
    assert_eq!(inst.set_integer(&[fmu.vrs.friction_model], &[2]), OK);
    inst.init();
    let head = inst.trajectory(drive, 900);
    let s = inst.get_state();
    let tail = inst.run(drive, 900, N);
    assert_eq!(unsafe { (inst.api().set_fmu_state)(inst.c, s) }, OK);
    assert_eq!(inst.outputs(), head[900]);
    assert_bitwise_eq("remainder", &inst.run(drive, 900, N), &tail);
    inst.free_state(s);
    let mut whole = head;
    whole.extend(tail);
    assert_bitwise_eq(
        "whole",
        &whole,
        &reference(params(FrictionModel::Approx), drive, N),
    );
}

#[test]
fn errors_are_logged_even_with_logging_off() {
    // fmpy and most masters instantiate with loggingOn = false: an error must still be
    // reported through the logger, or the user never learns why a call failed.
    let fmu = Loaded::new();
    let inst = fmu.instance("quiet", false);
    inst.expect_error(
        inst.do_step(0.0, H),
        "doStep before init, loggingOn = false",
    );
}

// ---------------------------------------------------------------------------------------------
// Many instances

fn drive_of(j: usize) -> (FrictionModel, Drive) {
    let friction = [
        FrictionModel::Dahl,
        FrictionModel::Approx,
        FrictionModel::None,
    ][j % 3];
    let drive = Drive {
        gain: 0.7 + 0.1 * j as f64,
        with_ext_torque: j % 2 == 1,
    };
    (friction, drive)
}

fn run_one(
    fmu: &Loaded,
    j: usize,
    barrier: Option<&std::sync::Barrier>,
) -> Vec<cross_tests::Sample> {
    let (friction, drive) = drive_of(j);
    let inst = fmu.instance(&format!("instance-{j}"), false);
    assert_eq!(
        inst.set_integer(&[fmu.vrs.friction_model], &[friction as c_int]),
        OK
    );
    inst.init();
    let mut out = vec![inst.outputs()];
    for chunk in 0..N / 100 {
        if let Some(b) = barrier {
            b.wait();
        }
        out.extend(inst.run(drive, chunk * 100, (chunk + 1) * 100));
    }
    out
}

#[test]
fn eight_concurrent_instances_equal_sequential_ones() {
    const M: usize = 8;
    let fmu = Loaded::new();
    let sequential: Vec<_> = (0..M).map(|j| run_one(&fmu, j, None)).collect();
    let barrier = std::sync::Barrier::new(M);
    let concurrent: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..M)
            .map(|j| {
                let (fmu, barrier) = (&fmu, &barrier);
                scope.spawn(move || run_one(fmu, j, Some(barrier)))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for j in 0..M {
        let (friction, drive) = drive_of(j);
        assert_bitwise_eq(
            &format!("instance {j}: sequential vs Plant"),
            &sequential[j],
            &reference(params(friction), drive, N),
        );
        assert_bitwise_eq(
            &format!("instance {j}: concurrent vs sequential"),
            &concurrent[j],
            &sequential[j],
        );
    }
}

#[test]
fn interleaved_instances_do_not_share_state() {
    let fmu = Loaded::new();
    let a = fmu.instance("a", false);
    let b = fmu.instance("b", false);
    assert_eq!(a.set_integer(&[fmu.vrs.friction_model], &[2]), OK);
    a.init();
    b.init();
    let (da, db) = (
        Drive::default(),
        Drive {
            gain: -0.8,
            with_ext_torque: true,
        },
    );
    let (mut ta, mut tb) = (vec![a.outputs()], vec![b.outputs()]);
    for k in 0..N {
        ta.extend(a.run(da, k, k + 1));
        tb.extend(b.run(db, k, k + 1));
    }
    assert_bitwise_eq("a", &ta, &reference(params(FrictionModel::Approx), da, N));
    assert_bitwise_eq("b", &tb, &reference(params(FrictionModel::Dahl), db, N));
}
