//! Normal use through the C ABI, compared bit for bit with `ballscrew_model::Plant`.

use crate::common::*;
use ballscrew_model::{FrictionModel, Params, Plant};

fn bits(v: [f64; 3]) -> [u64; 3] {
    v.map(f64::to_bits)
}

fn plant_outputs(p: &Plant) -> [f64; 3] {
    [p.x(), p.v(), p.friction_torque()]
}

/// Runs `n` steps of 1 ms on the FMU and on a Plant with the same params and inputs.
fn compare(fmu: &Fmu, params: Params, n: usize, t_ext: f64) {
    let mut plant = Plant::new(params).unwrap();
    assert_eq!(bits(fmu.outputs()), bits(plant_outputs(&plant)));
    assert_eq!(fmu.set_real(VR_T_EXT, t_ext), fmi2OK);
    for k in 0..n {
        let i = current(k);
        assert_eq!(fmu.set_real(VR_I, i), fmi2OK);
        assert_eq!(
            fmu.step(k as f64 * 1e-3, 1e-3),
            fmi2OK,
            "{:?}",
            fmu.entries()
        );
        plant.advance(i, t_ext, 1e-3).unwrap();
        assert_eq!(bits(fmu.outputs()), bits(plant_outputs(&plant)), "step {k}");
    }
}

#[test]
fn versions() {
    let s = |p: *const std::ffi::c_char| unsafe { std::ffi::CStr::from_ptr(p) }.to_str().unwrap();
    assert_eq!(s(fmi2GetVersion()), "2.0");
    assert_eq!(s(fmi2GetTypesPlatform()), "default");
}

#[test]
fn default_trajectory_matches_plant_bitwise() {
    let fmu = Fmu::new("seq");
    fmu.init();
    compare(&fmu, Params::default(), 1500, 0.0);
    let mut t = 0.0;
    assert_eq!(
        unsafe { fmi2GetRealStatus(fmu.c, fmi2LastSuccessfulTime, &mut t) },
        fmi2OK
    );
    assert!((t - 1.5).abs() < 1e-9, "{t}");
    let mut term = 7;
    assert_eq!(
        unsafe { fmi2GetBooleanStatus(fmu.c, fmi2Terminated, &mut term) },
        fmi2OK
    );
    assert_eq!(term, fmi2False);
    assert_eq!(fmi2Terminate(fmu.c), fmi2OK);
    assert!(fmu.real(VR_X).is_finite());
}

#[test]
fn moves_and_has_friction() {
    let fmu = Fmu::new("moves");
    fmu.init();
    fmu.set_real(VR_I, 10.0);
    for k in 0..100 {
        assert_eq!(fmu.step(k as f64 * 1e-3, 1e-3), fmi2OK);
    }
    let [x, v, t_f] = fmu.outputs();
    assert!(x > 0.0 && v > 0.0 && t_f > 0.0, "{x} {v} {t_f}");
}

#[test]
fn parameters_inputs_before_setup_and_approx_model() {
    let fmu = Fmu::new("params");
    // Inputs and parameters before fmi2SetupExperiment (as the FMI Compliance Checker does).
    assert_eq!(fmu.set_real(VR_T_EXT, 0.3), fmi2OK);
    let vrs = [VR_J, VR_T_C, VR_X_MU];
    let vals = [0.02, 2.5, 4e-6];
    assert_eq!(
        unsafe { fmi2SetReal(fmu.c, vrs.as_ptr(), 3, vals.as_ptr()) },
        fmi2OK
    );
    let approx = FrictionModel::Approx as i32;
    assert_eq!(
        unsafe { fmi2SetInteger(fmu.c, &VR_FRICTION, 1, &approx) },
        fmi2OK
    );
    assert_eq!(
        fmi2SetupExperiment(fmu.c, fmi2True, 1e-6, 0.0, fmi2False, 0.0),
        fmi2OK
    );
    assert_eq!(fmi2EnterInitializationMode(fmu.c), fmi2OK);
    let mut f = -1;
    assert_eq!(
        unsafe { fmi2GetInteger(fmu.c, &VR_FRICTION, 1, &mut f) },
        fmi2OK
    );
    assert_eq!(f, approx);
    assert_eq!(fmu.real(VR_J), 0.02);
    assert_eq!(fmu.real(VR_T_EXT), 0.3);
    assert_eq!(fmi2ExitInitializationMode(fmu.c), fmi2OK);
    let params = Params {
        j: 0.02,
        t_c: 2.5,
        x_mu: 4e-6,
        friction: FrictionModel::Approx,
        ..Params::default()
    };
    compare(&fmu, params, 400, 0.3);
}

#[test]
fn reset_restores_start_values_and_time() {
    let fmu = Fmu::new("reset");
    fmu.set_real(VR_D, 0.5);
    fmu.init();
    fmu.set_real(VR_I, 3.0);
    for k in 0..50 {
        assert_eq!(fmu.step(k as f64 * 1e-3, 1e-3), fmi2OK);
    }
    assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    fmu.init();
    assert_eq!(fmu.real(VR_D), Params::default().d);
    assert_eq!(fmu.real(VR_I), 0.0);
    compare(&fmu, Params::default(), 100, 0.0);
    // Reset works from the terminated state too.
    assert_eq!(fmi2Terminate(fmu.c), fmi2OK);
    assert_eq!(fmi2Reset(fmu.c), fmi2OK);
    fmu.init();
    compare(&fmu, Params::default(), 10, 0.0);
}

#[test]
fn stop_time_defined_allows_reaching_it() {
    let fmu = Fmu::new("stop");
    fmu.init_with_stop(Some(0.01));
    for k in 0..10 {
        assert_eq!(fmu.step(k as f64 * 1e-3, 1e-3), fmi2OK, "{k}");
    }
}

#[test]
fn variable_step_sizes_and_start_time() {
    let fmu = Fmu::new("var");
    assert_eq!(
        fmi2SetupExperiment(fmu.c, fmi2False, 0.0, 2.0, fmi2False, 0.0),
        fmi2OK
    );
    assert_eq!(fmi2EnterInitializationMode(fmu.c), fmi2OK);
    assert_eq!(fmi2ExitInitializationMode(fmu.c), fmi2OK);
    let mut plant = Plant::new(Params::default()).unwrap();
    fmu.set_real(VR_I, 6.0);
    let mut t = 2.0;
    for h in [1e-3, 2.5e-3, 1e-4, 0.05, 1e-3] {
        assert_eq!(fmu.step(t, h), fmi2OK);
        plant.advance(6.0, 0.0, h).unwrap();
        t += h;
        assert_eq!(bits(fmu.outputs()), bits(plant_outputs(&plant)));
    }
}

#[test]
fn instances_are_independent_across_threads() {
    let handles: Vec<_> = (0..4)
        .map(|n| {
            std::thread::spawn(move || {
                let fmu = Fmu::new(&format!("thread{n}"));
                fmu.init();
                let mut plant = Plant::new(Params::default()).unwrap();
                for k in 0..300 {
                    let i = current(k) * (n as f64 + 1.0);
                    fmu.set_real(VR_I, i);
                    assert_eq!(fmu.step(k as f64 * 1e-3, 1e-3), fmi2OK);
                    plant.advance(i, 0.0, 1e-3).unwrap();
                }
                assert_eq!(fmu.real(VR_X).to_bits(), plant.x().to_bits());
                fmu.real(VR_X)
            })
        })
        .collect();
    let xs: Vec<f64> = handles.into_iter().map(|h| h.join().unwrap()).collect();
    assert!(xs.windows(2).all(|w| w[0] != w[1]), "{xs:?}");
}

#[test]
fn debug_logging_categories() {
    let fmu = Fmu::with_logging("logs", false);
    fmu.init();
    assert!(fmu.entries().is_empty(), "{:?}", fmu.entries());
    let cat = std::ffi::CString::new("logEvents").unwrap();
    let cats = [cat.as_ptr()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(fmu.c, fmi2True, 1, cats.as_ptr()) },
        fmi2OK
    );
    assert_eq!(fmu.step(0.0, 1e-3), fmi2OK);
    let e = fmu.entries();
    assert!(
        e.iter().any(|e| e.category == "logEvents"
            && e.message.contains("fmi2DoStep")
            && e.name == "logs"),
        "{e:?}"
    );
    assert_eq!(
        unsafe { fmi2SetDebugLogging(fmu.c, fmi2False, 0, std::ptr::null()) },
        fmi2OK
    );
    fmu.clear_log();
    assert_eq!(fmu.step(1e-3, 1e-3), fmi2OK);
    assert!(fmu.entries().is_empty());
    // Errors are logged even with logging off.
    let s = fmu.step(5.0, 1e-3);
    fmu.expect_error(s, "does not continue");
}
