//! The cost of one 1 ms step at 5 A with Dahl friction, logging off, as the minimum over blocks
//! of consecutive steps: fmi2DoStep, fmi3DoStep and the plant's own `advance` (the anchor), in
//! one run. A minimum is what the code costs on this CPU whatever else the machine does (a
//! block that another process interrupts only counts when it is the fastest), where a
//! criterion median on a loaded machine measures the load too; `cargo bench -p
//! ballscrew-stage` gives the medians.
//!
//! `cargo run --release -p ballscrew-stage --example step_cost`

use ballscrew_model::{Params, Plant};
use ballscrew_stage::*;
use fmu_export::fmi2::types::*;
use fmu_export::fmi3::types::fmi3Status;
use std::ffi::{c_char, c_void, CString};
use std::hint::black_box;
use std::time::Instant;

const H: f64 = 1e-3;
const BLOCK: usize = 2000;
const BLOCKS: usize = 300;

type Fixed =
    unsafe extern "C" fn(*mut c_void, *const c_char, fmi2Status, *const c_char, *const c_char);

unsafe extern "C" fn quiet(
    _: *mut c_void,
    _: *const c_char,
    _: fmi2Status,
    _: *const c_char,
    _: *const c_char,
) {
}

/// ns per call of `step(k)`: the minimum over `BLOCKS` blocks of `BLOCK` calls, after a warm-up.
fn min_ns(mut step: impl FnMut(u64)) -> f64 {
    let mut k = 0u64;
    for _ in 0..BLOCK {
        step(k);
        k += 1;
    }
    let mut best = f64::INFINITY;
    for _ in 0..BLOCKS {
        let start = Instant::now();
        for _ in 0..BLOCK {
            step(k);
            k += 1;
        }
        best = best.min(start.elapsed().as_secs_f64() / BLOCK as f64);
    }
    best * 1e9
}

fn main() {
    let name = CString::new("cost").unwrap();
    let guid = CString::new(GUID).unwrap();
    let cb = fmi2CallbackFunctions {
        // SAFETY: the FMU passes no variadic arguments; with none, a function with the same
        // fixed parameters is called correctly through the variadic pointer (x86-64, AArch64).
        logger: Some(unsafe {
            std::mem::transmute::<Fixed, fmu_export::fmi2::instance::Logger>(quiet)
        }),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let c2 = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        )
    };
    assert!(!c2.is_null());
    fmi2SetupExperiment(c2, 0, 0.0, 0.0, 0, 0.0);
    fmi2EnterInitializationMode(c2);
    fmi2ExitInitializationMode(c2);
    unsafe { fmi2SetReal(c2, &0, 1, &5.0) };

    let c3 = unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            guid.as_ptr(),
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
    assert!(!c3.is_null());
    fmi3EnterInitializationMode(c3, 0, 0.0, 0.0, 0, 0.0);
    fmi3ExitInitializationMode(c3);
    unsafe { fmi3SetFloat64(c3, &0, 1, &5.0, 1) };

    let mut plant = Plant::new(Params::default()).unwrap();
    let fmi2 = min_ns(|k| {
        assert_eq!(
            fmi2DoStep(c2, k as f64 * H, black_box(H), 1),
            fmi2Status::fmi2OK
        );
    });
    let (mut e, mut t, mut r, mut last) = (0u8, 0u8, 0u8, 0.0);
    let fmi3 = min_ns(|k| {
        let s = unsafe {
            fmi3DoStep(
                c3,
                k as f64 * H,
                black_box(H),
                1,
                &mut e,
                &mut t,
                &mut r,
                &mut last,
            )
        };
        assert_eq!(s, fmi3Status::fmi3OK);
    });
    let anchor = min_ns(|_| plant.advance(5.0, 0.0, black_box(H)).unwrap());
    println!("1 ms step at 5 A, Dahl friction, logging off: minimum over {BLOCKS} blocks of {BLOCK} steps");
    println!(
        "fmi2DoStep          {fmi2:7.1} ns  ({:.2}x the anchor)",
        fmi2 / anchor
    );
    println!(
        "fmi3DoStep          {fmi3:7.1} ns  ({:.2}x the anchor)",
        fmi3 / anchor
    );
    println!("Plant::advance      {anchor:7.1} ns  (anchor)");
    unsafe {
        fmi2FreeInstance(c2);
        fmi3FreeInstance(c3);
    }
}
