//! The cost of one 1 ms step at 5 A with Dahl friction, logging off, as the minimum over blocks
//! of consecutive steps: fmi2DoStep, fmi3DoStep and the plant's own `advance` (the anchor), in
//! one run. A minimum is what the code costs on this CPU whatever else the machine does (a
//! block that another process interrupts only counts when it is the fastest), where a
//! criterion median on a loaded machine measures the load too; `cargo bench -p
//! ballscrew-stage` gives the medians.
//!
//! Then the step as a C master drives it (fmi2SetReal of the current, fmi2DoStep, fmi2GetReal
//! of x) and the plant's `advance`, each on the inputs of `ballscrew_model::step_inputs`:
//! sliding at 5 A beside the reversal-heavy 1 Hz 6 A sine and Case 3 like micro-motion, their
//! blocks interleaved so that the machine's load meets them alike; minimum and median.
//!
//! `cargo run --release -p ballscrew-stage --example step_cost`

use ballscrew_model::step_inputs::{self, STEP};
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
    per_input(&cb);
}

/// (minimum, median) ns per step of each runner, whose call `run(n)` takes `n` steps: blocks
/// of `BLOCK` steps, the runners' blocks in turn, after a warm-up block each.
fn interleaved(runners: &mut [Box<dyn FnMut(usize) + '_>]) -> Vec<(f64, f64)> {
    let mut ns = vec![Vec::with_capacity(BLOCKS); runners.len()];
    for run in runners.iter_mut() {
        run(BLOCK);
    }
    for _ in 0..BLOCKS {
        for (run, ns) in runners.iter_mut().zip(&mut ns) {
            let start = Instant::now();
            run(BLOCK);
            ns.push(start.elapsed().as_secs_f64() / BLOCK as f64 * 1e9);
        }
    }
    ns.into_iter()
        .map(|mut v| {
            v.sort_by(f64::total_cmp);
            (v[0], v[v.len() / 2])
        })
        .collect()
}

/// An initialised fmi2 instance with logging off.
fn fmi2_instance(cb: &fmi2CallbackFunctions) -> fmi2Component {
    let name = CString::new("cost").unwrap();
    let guid = CString::new(GUID).unwrap();
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0);
    fmi2EnterInitializationMode(c);
    fmi2ExitInitializationMode(c);
    c
}

/// The rows per input: through fmi2 as a C master steps it, and `Plant::advance`.
fn per_input(cb: &fmi2CallbackFunctions) {
    const VR_I: fmi2ValueReference = 0;
    const VR_X: fmi2ValueReference = 2;
    let inputs = [
        ("sliding, 5 A", step_inputs::sliding(3000), false),
        ("1 Hz 6 A sine", step_inputs::sine(3000), false),
        ("micro-motion", step_inputs::micro_motion(), true),
    ];
    let mut runners: Vec<Box<dyn FnMut(usize)>> = Vec::new();
    let mut instances = Vec::new();
    for (_, currents, restart) in &inputs {
        let c = fmi2_instance(cb);
        instances.push(c);
        // k: the index into the currents; t: the step number, the FMU's time in steps.
        let (mut k, mut t) = (0, 0u64);
        runners.push(Box::new(move |n| {
            for _ in 0..n {
                if k == currents.len() {
                    k = 0;
                    if *restart {
                        t = 0;
                        fmi2Reset(c);
                        fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0);
                        fmi2EnterInitializationMode(c);
                        fmi2ExitInitializationMode(c);
                    }
                }
                let mut x = 0.0;
                let s = unsafe {
                    fmi2SetReal(c, &VR_I, 1, &currents[k]);
                    let s = fmi2DoStep(c, t as f64 * STEP, black_box(STEP), 1);
                    fmi2GetReal(c, &VR_X, 1, &mut x);
                    s
                };
                assert_eq!(s, fmi2Status::fmi2OK);
                black_box(x);
                k += 1;
                t += 1;
            }
        }));
    }
    for (_, currents, restart) in &inputs {
        let mut plant = Plant::new(Params::default()).unwrap();
        let mut k = 0;
        runners.push(Box::new(move |n| {
            for _ in 0..n {
                if k == currents.len() {
                    k = 0;
                    if *restart {
                        plant.reset();
                    }
                }
                plant.advance(currents[k], 0.0, black_box(STEP)).unwrap();
                k += 1;
            }
            black_box(plant.x());
        }));
    }
    let ns = interleaved(&mut runners);
    drop(runners);
    println!();
    println!(
        "1 ms step per input (min / median over {BLOCKS} interleaved blocks of {BLOCK} steps)"
    );
    let slide = ns[0].1;
    for (k, (name, _, _)) in inputs.iter().enumerate() {
        let (min, med) = ns[k];
        println!(
            "fmi2 Set/DoStep/Get {name:14} {min:7.1} / {med:7.1} ns  ({:.2}x sliding)",
            med / slide
        );
    }
    let slide = ns[inputs.len()].1;
    for (k, (name, _, _)) in inputs.iter().enumerate() {
        let (min, med) = ns[inputs.len() + k];
        println!(
            "Plant::advance      {name:14} {min:7.1} / {med:7.1} ns  ({:.2}x sliding)",
            med / slide
        );
    }
    for c in instances {
        unsafe { fmi2FreeInstance(c) };
    }
}
