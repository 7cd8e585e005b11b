//! Test harness: drives the exported FMI functions through the rlib with a capturing logger.
#![allow(dead_code)]

#[path = "../../../export/tests/it/log.rs"]
mod log;
pub use ballscrew_stage::*;
pub use log::*;
use std::ffi::{c_int, CString};

pub const VR_I: u32 = 0;
pub const VR_T_EXT: u32 = 1;
pub const VR_X: u32 = 2;
pub const VR_V: u32 = 3;
pub const VR_T_F: u32 = 4;
pub const VR_J: u32 = 5;
pub const VR_D: u32 = 6;
pub const VR_K_T: u32 = 7;
pub const VR_R: u32 = 8;
pub const VR_T_C: u32 = 9;
pub const VR_X_REGION: u32 = 10;
pub const VR_X_MU: u32 = 11;
pub const VR_MAX_SUBSTEP: u32 = 12;
pub const VR_FRICTION: u32 = 13;

pub fn guid() -> CString {
    CString::new(GUID).unwrap()
}

/// One instance, freed on drop.
pub struct Fmu {
    pub c: fmi2Component,
    pub name: String,
    pub log: Box<Log>,
}

impl Fmu {
    pub fn new(name: &str) -> Fmu {
        Self::with_logging(name, false)
    }

    pub fn with_logging(name: &str, logging_on: bool) -> Fmu {
        let log = Box::<Log>::default();
        let cb = callbacks(&log);
        let cname = CString::new(name).unwrap();
        let c = unsafe {
            fmi2Instantiate(
                cname.as_ptr(),
                fmi2CoSimulation,
                guid().as_ptr(),
                std::ptr::null(),
                &cb,
                fmi2False,
                fmi2Boolean::from(logging_on),
            )
        };
        assert!(
            !c.is_null(),
            "fmi2Instantiate failed: {:?}",
            log.entries.lock().unwrap()
        );
        Fmu {
            c,
            name: name.into(),
            log,
        }
    }

    /// setupExperiment(0, no stop time), enter and exit initialization.
    pub fn init(&self) {
        self.init_with_stop(None);
    }

    pub fn init_with_stop(&self, stop: Option<f64>) {
        let (def, t) = stop.map_or((fmi2False, 0.0), |t| (fmi2True, t));
        assert_eq!(
            fmi2SetupExperiment(self.c, fmi2False, 0.0, 0.0, def, t),
            fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode(self.c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(self.c), fmi2OK);
    }

    pub fn set_real(&self, vr: u32, v: f64) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, &vr, 1, &v) }
    }

    pub fn get_real(&self, vr: u32) -> (fmi2Status, f64) {
        let mut v = f64::NAN;
        let s = unsafe { fmi2GetReal(self.c, &vr, 1, &mut v) };
        (s, v)
    }

    pub fn real(&self, vr: u32) -> f64 {
        let (s, v) = self.get_real(vr);
        assert_eq!(s, fmi2OK, "get_real({vr}): {:?}", self.entries());
        v
    }

    pub fn outputs(&self) -> [f64; 3] {
        let vrs = [VR_X, VR_V, VR_T_F];
        let mut v = [0.0; 3];
        let s = unsafe { fmi2GetReal(self.c, vrs.as_ptr(), 3, v.as_mut_ptr()) };
        assert_eq!(s, fmi2OK);
        v
    }

    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        fmi2DoStep(self.c, t, h, fmi2True)
    }

    pub fn entries(&self) -> Vec<Entry> {
        self.log.entries.lock().unwrap().clone()
    }

    pub fn clear_log(&self) {
        self.log.entries.lock().unwrap().clear();
    }

    /// Asserts `status` is fmi2Error and that an error was logged since the last clear, through
    /// the callback with this instance's name and environment, mentioning `needle`.
    pub fn expect_error(&self, status: fmi2Status, needle: &str) {
        let entries = self.entries();
        assert_eq!(
            status, fmi2Error,
            "expected fmi2Error ({needle}), log: {entries:?}"
        );
        let env = &*self.log as *const Log as usize;
        let hit = entries.iter().find(|e| {
            e.status == fmi2Error as c_int
                && e.name == self.name
                && e.env == env
                && e.category == "logStatusError"
                && e.message.contains(needle)
        });
        assert!(
            hit.is_some(),
            "no logged error mentioning {needle:?}: {entries:?}"
        );
        self.clear_log();
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

/// Steps `from..from + n` of 1 ms with [`current`]: the output bits after each.
pub fn run(fmu: &Fmu, from: usize, n: usize) -> Vec<[u64; 3]> {
    (from..from + n)
        .map(|k| {
            assert_eq!(fmu.set_real(VR_I, current(k)), fmi2OK);
            assert_eq!(
                fmu.step(k as f64 * 1e-3, 1e-3),
                fmi2OK,
                "{:?}",
                fmu.entries()
            );
            fmu.outputs().map(f64::to_bits)
        })
        .collect()
}

/// The input current used by the trajectory tests: a few reversals.
pub fn current(k: usize) -> f64 {
    let t = k as f64 * 1e-3;
    8.0 * (2.0 * std::f64::consts::PI * 2.0 * t).sin() + 0.5
}
