//! Cost of the exported FMI functions, called directly through the rlib (the same code as the
//! C ABI of the .so): a 1 ms fmi2DoStep with the default parameters (Dahl friction), logging
//! off and, for comparison, on with every category; the same step as fmi3DoStep; the plant's
//! `advance` for the same step as the anchor; the step on a reversal-heavy sine, through fmi2
//! and on the plant alone; and one fmi2SetReal + one fmi2GetReal.

use ballscrew_stage::*;
use criterion::{criterion_group, criterion_main, Criterion};
use fmu_export::fmi2::types::fmi2Status::fmi2OK;
use fmu_export::fmi2::types::*;
use fmu_export::fmi3::types::{fmi3Instance, fmi3Status};
use std::ffi::{c_char, c_void, CString};
use std::hint::black_box;

type Fixed =
    unsafe extern "C" fn(*mut c_void, *const c_char, fmi2Status, *const c_char, *const c_char);
type Variadic =
    unsafe extern "C" fn(*mut c_void, *const c_char, fmi2Status, *const c_char, *const c_char, ...);

unsafe extern "C" fn quiet(
    _: *mut c_void,
    _: *const c_char,
    _: fmi2Status,
    _: *const c_char,
    _: *const c_char,
) {
}

fn instance() -> fmi2Component {
    instance_logging(false)
}

fn instance_logging(logging_on: bool) -> fmi2Component {
    let cb = fmi2CallbackFunctions {
        // SAFETY: the FMU passes no variadic arguments; with none, a function with the same
        // fixed parameters is called correctly through the variadic pointer (x86-64, AArch64).
        logger: Some(unsafe { std::mem::transmute::<Fixed, Variadic>(quiet) }),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let name = CString::new("bench").unwrap();
    let guid = CString::new(GUID).unwrap();
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            fmi2Boolean::from(logging_on),
        )
    };
    assert!(!c.is_null());
    assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
    assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
    assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
    c
}

fn fmi3_instance() -> fmi3Instance {
    let name = CString::new("bench3").unwrap();
    let token = CString::new(GUID).unwrap();
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            0,
            0,
            0,
            0,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            None,
            None,
        )
    };
    assert!(!c.is_null());
    assert_eq!(
        fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0),
        fmi3Status::fmi3OK
    );
    assert_eq!(fmi3ExitInitializationMode(c), fmi3Status::fmi3OK);
    c
}

fn bench(crit: &mut Criterion) {
    const VR_I: u32 = 0;
    const VR_X: u32 = 2;
    let h = 1e-3;

    // Constant current: the stage accelerates to a steady speed, friction saturated.
    let c = instance();
    unsafe { fmi2SetReal(c, &VR_I, 1, &5.0) };
    let mut k = 0u64;
    crit.bench_function("fmi2DoStep 1 ms, i = 5 A", |b| {
        b.iter(|| {
            let s = fmi2DoStep(c, k as f64 * h, black_box(h), fmi2True);
            k += 1;
            s
        })
    });
    unsafe { fmi2FreeInstance(c) };

    // The same with logging on and every category (as a master that turns all on): each step
    // then formats and passes an event message.
    let c = instance_logging(true);
    unsafe { fmi2SetReal(c, &VR_I, 1, &5.0) };
    let mut k = 0u64;
    crit.bench_function(
        "fmi2DoStep 1 ms, i = 5 A, logging on (all categories)",
        |b| {
            b.iter(|| {
                let s = fmi2DoStep(c, k as f64 * h, black_box(h), fmi2True);
                k += 1;
                s
            })
        },
    );
    unsafe { fmi2FreeInstance(c) };

    // The same step through the FMI 3.0 functions of the library.
    let c = fmi3_instance();
    unsafe { fmi3SetFloat64(c, &VR_I, 1, &5.0, 1) };
    let mut k = 0u64;
    let (mut event, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
    crit.bench_function("fmi3DoStep 1 ms, i = 5 A", |b| {
        b.iter(|| {
            let s = unsafe {
                fmi3DoStep(
                    c,
                    k as f64 * h,
                    black_box(h),
                    1,
                    &mut event,
                    &mut terminate,
                    &mut early,
                    &mut last,
                )
            };
            k += 1;
            s
        })
    });
    unsafe { fmi3FreeInstance(c) };

    // The anchor: the same steps on the plant alone (the physics' share of the above).
    let mut plant = ballscrew_model::Plant::new(ballscrew_model::Params::default()).unwrap();
    crit.bench_function("Plant::advance 1 ms, i = 5 A (no FMI)", |b| {
        b.iter(|| plant.advance(5.0, 0.0, black_box(h)))
    });

    // A reversal-heavy input: the 1 Hz 6 A sine of `step_inputs` (the stage slides, reverses and
    // sticks in pre-sliding, the Dahl law in its transient), set before each step.
    let c = instance();
    let currents = ballscrew_model::step_inputs::sine(3000);
    let mut k = 0u64;
    crit.bench_function("fmi2SetReal + fmi2DoStep 1 ms, 1 Hz 6 A sine", |b| {
        b.iter(|| {
            let i = currents[(k % 3000) as usize];
            unsafe { fmi2SetReal(c, &VR_I, 1, &i) };
            let s = fmi2DoStep(c, k as f64 * h, black_box(h), fmi2True);
            k += 1;
            s
        })
    });
    unsafe { fmi2FreeInstance(c) };

    // The plant alone, for the glue's share of the above.
    let mut plant = ballscrew_model::Plant::new(ballscrew_model::Params::default()).unwrap();
    let mut k = 0usize;
    crit.bench_function("Plant::advance 1 ms, 1 Hz 6 A sine (no FMI)", |b| {
        b.iter(|| {
            let r = plant.advance(currents[k % 3000], 0.0, black_box(h));
            k += 1;
            r
        })
    });

    let c = instance();
    let mut x = 0.0;
    crit.bench_function("fmi2SetReal + fmi2GetReal (one value each)", |b| {
        b.iter(|| unsafe {
            fmi2SetReal(c, &VR_I, 1, &black_box(1.5));
            fmi2GetReal(c, &VR_X, 1, &mut x);
            black_box(x)
        })
    });
    unsafe { fmi2FreeInstance(c) };
}

criterion_group!(benches, bench);
criterion_main!(benches);
