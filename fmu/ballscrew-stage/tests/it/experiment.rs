//! The experiment-like effects through the FMI 2.0 functions: the preset set by name (in an
//! order that is consistent only at the end), bitwise the embedded model's run with noise, the
//! state round trip with the noise generator and the flexible drive train, bad values.

use crate::common::*;
use ballscrew_model::{Params, Plant};
use std::ptr;

/// The value reference of `name` in THE variable table.
fn vr(name: &str) -> u32 {
    stage::VARIABLES
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .vr
}

/// Writes every Real parameter of `p` by its FMU name (f_res before J_m: the set is
/// inconsistent until J_m is written, which must be accepted), and the seed.
fn set_params(fmu: &Fmu, p: &Params) {
    let mut reals = p.reals().to_vec();
    reals.sort_by_key(|(n, _)| *n != "f_res");
    for (name, v) in reals {
        assert_eq!(
            fmu.set_real(vr(name), v),
            fmi2OK,
            "{name}: {:?}",
            fmu.entries()
        );
    }
    assert_eq!(
        fmu.set_real(vr("noise_seed"), f64::from(p.noise_seed)),
        fmi2OK
    );
}

fn experiment_fmu(name: &str, p: &Params) -> Fmu {
    let fmu = Fmu::new(name);
    assert_eq!(
        fmi2SetupExperiment(fmu.c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
        fmi2OK
    );
    assert_eq!(fmi2EnterInitializationMode(fmu.c), fmi2OK);
    set_params(&fmu, p);
    assert_eq!(
        fmi2ExitInitializationMode(fmu.c),
        fmi2OK,
        "{:?}",
        fmu.entries()
    );
    fmu
}

/// The FMU and the model crate give bitwise the same x, v and T_f over 1.5 s with noise,
/// and the start values read back are the preset's.
#[test]
fn fmu_equals_embedded_model_with_noise() {
    let p = Params::experiment();
    let fmu = experiment_fmu("exp", &p);
    for (name, v) in p.reals() {
        assert_eq!(fmu.real(vr(name)), v, "{name}");
    }
    let got = run(&fmu, 0, 1500);
    let mut plant = Plant::new(p).unwrap();
    let want: Vec<[u64; 3]> = (0..1500)
        .map(|k| {
            plant.advance(current(k), 0.0, 1e-3).unwrap();
            [plant.x(), plant.v(), plant.friction_torque()].map(f64::to_bits)
        })
        .collect();
    assert_eq!(got, want);
    // The noise is on: without it the run differs.
    let quiet = experiment_fmu(
        "quiet",
        &Params {
            noise_std: 0.0,
            ..p
        },
    );
    assert_ne!(run(&quiet, 0, 1500), got);
}

/// A state taken mid-run, serialized and restored in another instance, continues bitwise the
/// same (the noise generator's position and the motor side are in the state).
#[test]
fn experiment_state_round_trip() {
    let p = Params::experiment();
    let a = experiment_fmu("a", &p);
    run(&a, 0, 600);
    let mut s: fmi2FMUstate = ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(a.c, &mut s) }, fmi2OK);
    let mut size = 0usize;
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(a.c, s, &mut size) },
        fmi2OK
    );
    let mut bytes = vec![0u8; size];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(a.c, s, bytes.as_mut_ptr() as *mut fmi2Byte, size) },
        fmi2OK
    );
    let expected = run(&a, 600, 700);
    // Same instance, restored.
    assert_eq!(unsafe { fmi2SetFMUstate(a.c, s) }, fmi2OK);
    assert_eq!(run(&a, 600, 700), expected);
    // Another instance, default parameters, from the bytes.
    let b = Fmu::new("b");
    let mut t: fmi2FMUstate = ptr::null_mut();
    assert_eq!(
        unsafe {
            fmi2DeSerializeFMUstate(b.c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut t)
        },
        fmi2OK,
        "{:?}",
        b.entries()
    );
    assert_eq!(unsafe { fmi2SetFMUstate(b.c, t) }, fmi2OK);
    assert_eq!(run(&b, 600, 700), expected);
    unsafe {
        fmi2FreeFMUstate(a.c, &mut s);
        fmi2FreeFMUstate(b.c, &mut t);
    }
}

/// Each bad value is fmi2Error with a logged line naming it, and changes nothing; J_m >= J
/// with f_res > 0 fails when initialisation ends.
#[test]
fn bad_effect_values_are_errors() {
    let fmu = Fmu::new("bad");
    assert_eq!(
        fmi2SetupExperiment(fmu.c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
        fmi2OK
    );
    assert_eq!(fmi2EnterInitializationMode(fmu.c), fmi2OK);
    let cases = [
        ("q_enc", -1e-9, "q_enc"),
        ("f_res", -1.0, "f_res"),
        ("f_res", f64::NAN, "f_res"),
        ("zeta_res", -0.01, "zeta_res"),
        ("noise_std", -0.1, "noise_std"),
        ("noise_std", f64::INFINITY, "noise_std"),
        ("ripple_amplitude", 1.0, "ripple_amplitude"),
        ("ripple_wavelength", 0.0, "ripple_wavelength"),
        ("J_m", -0.001, "J_m"),
        ("noise_seed", 0.5, "noise_seed"),
        ("noise_seed", -1.0, "noise_seed"),
        ("noise_seed", 3e9, "noise_seed"),
    ];
    for (name, v, needle) in cases {
        let before = fmu.real(vr(name));
        fmu.expect_error(fmu.set_real(vr(name), v), needle);
        // fmi2Error leaves the instance usable only through Reset (FMI 2.0).
        assert_eq!(fmi2Reset(fmu.c), fmi2OK);
        assert_eq!(
            fmi2SetupExperiment(fmu.c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
            fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode(fmu.c), fmi2OK);
        assert_eq!(fmu.real(vr(name)).to_bits(), before.to_bits(), "{name}");
    }
    assert_eq!(fmu.set_real(vr("f_res"), 150.0), fmi2OK);
    assert_eq!(fmu.set_real(vr("J_m"), 0.015), fmi2OK); // = J: caught at the end
    fmu.expect_error(fmi2ExitInitializationMode(fmu.c), "J_m must be");
}
