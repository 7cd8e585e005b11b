//! fmi2Discard from fmi2DoStep, fmi2GetRealStatus / fmi2GetBooleanStatus, and the step-failed
//! state after it, with a small model on the glue (`Clock`: y = time, stops at `limit`).

use crate::log::*;
use fmu_export::fmi2::{api, Fmi2};
use fmu_export::glue::{self, state};
use fmu_export::model::vars::*;
use fmu_export::model::{Discard, Model, StepEnd};
use std::convert::Infallible;
use std::ptr;

struct Clock {
    y: f64,
    limit: f64,
}

static VARS: [Variable<Clock>; 2] = [
    Variable {
        name: "y",
        vr: 0,
        description: "model time",
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: Some(Initial::Calculated),
        kind: Kind::Real {
            unit: None,
            display_unit: None,
            min: None,
            max: None,
            get: |m| m.y,
            set: None,
        },
        depends_on: &[],
    },
    Variable {
        name: "limit",
        vr: 1,
        description: "time at which the model stops",
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        kind: Kind::Real {
            unit: None,
            display_unit: None,
            min: None,
            max: None,
            get: |m| m.limit,
            set: Some(|m, v| {
                m.limit = v;
                Ok(())
            }),
        },
        depends_on: &[],
    },
];

impl Model for Clock {
    const MODEL_IDENTIFIER: &'static str = "Clock";
    const GUID: &'static str = "{clock}";
    const INFO: ModelInfo = crate::info("Clock");
    const SNAPSHOT_LEN: usize = 2;
    type Snapshot = (f64, f64);
    type Error = Infallible;
    fn new() -> Self {
        Clock {
            y: 0.0,
            limit: 0.25,
        }
    }
    fn variables() -> &'static [Variable<Self>] {
        &VARS
    }
    fn exit_initialization(&mut self) -> Result<(), Infallible> {
        Ok(())
    }
    fn do_step(&mut self, h: f64) -> Result<(), Infallible> {
        self.y += h;
        Ok(())
    }
    /// Steps longer than 0.25 s are refused (a smaller one may succeed); at `limit` it stops for
    /// good. A negative limit makes it report a negative advance (a model bug).
    fn step(&mut self, t: f64, h: f64) -> Result<StepEnd, Infallible> {
        if h > 0.25 {
            return Ok(StepEnd::Discard(Discard {
                advanced: 0.0,
                terminate: false,
                reason: "step too large".into(),
            }));
        }
        if t + h > self.limit {
            let advanced = self.limit - t;
            self.do_step(advanced.max(0.0))?;
            return Ok(StepEnd::Discard(Discard {
                advanced,
                terminate: true,
                reason: "reached the limit".into(),
            }));
        }
        self.do_step(h).map(|()| StepEnd::Complete)
    }
    fn snapshot(&self) -> (f64, f64) {
        (self.y, self.limit)
    }
    fn restore(&mut self, s: &(f64, f64)) -> Result<(), Infallible> {
        (self.y, self.limit) = *s;
        Ok(())
    }
    fn snapshot_to_f64(s: &(f64, f64), out: &mut [f64]) {
        out.copy_from_slice(&[s.0, s.1]);
    }
    fn snapshot_from_f64(v: &[f64]) -> Result<(f64, f64), Infallible> {
        Ok((v[0], v[1]))
    }
}

/// One initialised Clock instance, freed on drop.
struct Inst {
    c: fmi2Component,
    log: Box<Log>,
}

impl Inst {
    fn new(logging_on: bool) -> Inst {
        let log = Box::<Log>::default();
        let c = crate::instantiate::<Clock>("clock", &log, logging_on);
        assert!(!c.is_null());
        let inst = Inst { c, log };
        assert_eq!(
            api::setup_experiment::<Clock>(c, 0, 0.0, 0.0, 0, 0.0),
            fmi2OK
        );
        assert_eq!(api::enter_initialization_mode::<Clock>(c), fmi2OK);
        assert_eq!(api::exit_initialization_mode::<Clock>(c), fmi2OK);
        inst
    }
    fn step(&self, t: f64, h: f64) -> fmi2Status {
        api::do_step::<Clock>(self.c, t, h, 1)
    }
    fn y(&self) -> (fmi2Status, f64) {
        let mut v = f64::NAN;
        (unsafe { api::get_real::<Clock>(self.c, &0, 1, &mut v) }, v)
    }
    fn last_time(&self) -> (fmi2Status, f64) {
        let mut v = f64::NAN;
        let s = unsafe { api::get_real_status::<Clock>(self.c, fmi2LastSuccessfulTime, &mut v) };
        (s, v)
    }
    fn terminated(&self) -> (fmi2Status, fmi2Boolean) {
        let mut b = 7;
        let s = unsafe { api::get_boolean_status::<Clock>(self.c, fmi2Terminated, &mut b) };
        (s, b)
    }
    fn entries(&self) -> Vec<Entry> {
        std::mem::take(&mut *self.log.entries.lock().unwrap())
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        unsafe { glue::free_instance::<Clock, Fmi2>(self.c, "fmi2FreeInstance") };
    }
}

// Times below are sums of 0.1: compared within 1e-12 s, far below any step.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

#[test]
fn discard_reports_where_the_model_stopped() {
    let f = Inst::new(true);
    assert_eq!(f.step(0.0, 0.1), fmi2OK);
    assert_eq!(f.step(0.1, 0.1), fmi2OK);
    assert_eq!(f.terminated(), (fmi2OK, fmi2False));
    f.entries();
    assert_eq!(f.step(0.2, 0.1), fmi2Discard);
    let (s, t) = f.last_time();
    assert!(s == fmi2OK && close(t, 0.25), "{s:?} {t}");
    assert_eq!(f.terminated(), (fmi2OK, fmi2True));
    let (s, y) = f.y();
    assert!(
        s == fmi2OK && close(y, 0.25),
        "the outputs are at 0.25 s: {y}"
    );
    let log = f.entries();
    assert!(
        log.iter().any(|e| e.status == fmi2Discard as i32
            && e.category == "logStatusDiscard"
            && e.name == "clock"
            && e.message.contains("reached the limit")
            && e.message.contains("cannot continue")),
        "{log:?}"
    );
    // Step failed: an FMU state can be taken, then the master terminates; Terminated keeps
    // the answer of the last step.
    let mut st: fmi2FMUstate = ptr::null_mut();
    assert_eq!(
        unsafe { state::get_fmu_state::<Clock, Fmi2>(f.c, "fmi2GetFMUstate", &mut st) },
        fmi2OK
    );
    assert_eq!(
        unsafe { state::free_fmu_state::<Clock, Fmi2>(f.c, "fmi2FreeFMUstate", &mut st) },
        fmi2OK
    );
    assert_eq!(api::terminate::<Clock>(f.c), fmi2OK);
    assert_eq!(f.terminated(), (fmi2OK, fmi2True));
    assert_eq!(api::reset::<Clock>(f.c), fmi2OK);
    assert_eq!(
        api::setup_experiment::<Clock>(f.c, 0, 0.0, 0.0, 0, 0.0),
        fmi2OK
    );
    assert_eq!(api::enter_initialization_mode::<Clock>(f.c), fmi2OK);
    assert_eq!(api::exit_initialization_mode::<Clock>(f.c), fmi2OK);
    assert_eq!(f.terminated(), (fmi2OK, fmi2False), "reset clears it");
    assert_eq!(f.step(0.0, 0.1), fmi2OK);
}

#[test]
fn after_discard_no_step_and_no_set() {
    for call in ["step", "set"] {
        let f = Inst::new(false);
        assert_eq!(f.step(0.0, 0.2), fmi2OK);
        assert_eq!(f.step(0.2, 0.1), fmi2Discard);
        assert!(f.entries().is_empty(), "logging off: nothing logged");
        let s = match call {
            "step" => f.step(0.25, 0.05),
            _ => unsafe { api::set_real::<Clock>(f.c, &1, 1, &1.0) },
        };
        assert_eq!(s, fmi2Error, "{call}");
        let log = f.entries();
        assert!(
            log.iter()
                .any(|e| e.message.contains("illegal call sequence")
                    && e.message.contains("StepFailed")),
            "{call}: {log:?}"
        );
        // Now in the error state: terminate is refused, getters and reset still work.
        assert_eq!(api::terminate::<Clock>(f.c), fmi2Error);
        assert_eq!(f.y().0, fmi2OK);
        assert_eq!(api::reset::<Clock>(f.c), fmi2OK);
    }
}

#[test]
fn discard_without_progress_then_restore_and_retry() {
    let f = Inst::new(true);
    assert_eq!(f.step(0.0, 0.1), fmi2OK);
    let mut st: fmi2FMUstate = ptr::null_mut();
    assert_eq!(
        unsafe { state::get_fmu_state::<Clock, Fmi2>(f.c, "fmi2GetFMUstate", &mut st) },
        fmi2OK
    );
    assert_eq!(f.step(0.1, 0.3), fmi2Discard);
    let (s, t) = f.last_time();
    assert!(s == fmi2OK && close(t, 0.1), "no progress: {t}");
    assert_eq!(f.terminated(), (fmi2OK, fmi2False), "a smaller step may do");
    assert!(f
        .entries()
        .iter()
        .any(|e| e.message.contains("step too large")));
    // Back to the stored state (step complete at 0.1 s), then smaller steps work.
    assert_eq!(
        unsafe { state::set_fmu_state::<Clock, Fmi2>(f.c, "fmi2SetFMUstate", st) },
        fmi2OK
    );
    assert_eq!(f.step(0.1, 0.1), fmi2OK);
    let (_, t) = f.last_time();
    assert!(close(t, 0.2), "{t}");
    assert_eq!(
        unsafe { state::free_fmu_state::<Clock, Fmi2>(f.c, "fmi2FreeFMUstate", &mut st) },
        fmi2OK
    );
}

#[test]
fn a_discard_outside_the_step_is_an_error() {
    let f = Inst::new(false);
    assert_eq!(api::reset::<Clock>(f.c), fmi2OK);
    assert_eq!(unsafe { api::set_real::<Clock>(f.c, &1, 1, &-1.0) }, fmi2OK);
    assert_eq!(
        api::setup_experiment::<Clock>(f.c, 0, 0.0, 0.0, 0, 0.0),
        fmi2OK
    );
    assert_eq!(api::enter_initialization_mode::<Clock>(f.c), fmi2OK);
    assert_eq!(api::exit_initialization_mode::<Clock>(f.c), fmi2OK);
    assert_eq!(f.step(0.0, 0.1), fmi2Error);
    let log = f.entries();
    assert!(
        log.iter().any(|e| e.status == fmi2Error as i32
            && e.message.contains("advancing -1 s, not within [0, 0.1]")),
        "{log:?}"
    );
}

#[test]
fn status_kinds_and_arguments() {
    let f = Inst::new(true);
    assert_eq!(f.step(0.0, 0.1), fmi2OK);
    f.entries();
    let mut st = fmi2OK;
    let mut r = 0.0;
    let mut b = 0;
    // Valid kinds this slave cannot answer: fmi2Discard, logged, instance unchanged.
    for kind in [
        fmi2DoStepStatus,
        fmi2PendingStatus,
        fmi2LastSuccessfulTime,
        fmi2Terminated,
    ] {
        assert_eq!(
            unsafe { api::get_status::<Clock>(f.c, kind, &mut st) },
            fmi2Discard
        );
    }
    assert_eq!(
        unsafe { api::get_real_status::<Clock>(f.c, fmi2Terminated, &mut r) },
        fmi2Discard
    );
    assert_eq!(
        unsafe { api::get_boolean_status::<Clock>(f.c, fmi2DoStepStatus, &mut b) },
        fmi2Discard
    );
    let log = f.entries();
    assert_eq!(log.len(), 6, "{log:?}");
    assert!(log
        .iter()
        .all(|e| e.category == "logStatusDiscard" && e.message.contains("not available")));
    // Not a status kind: fmi2Error, instance unchanged.
    assert_eq!(
        unsafe { api::get_real_status::<Clock>(f.c, 4, &mut r) },
        fmi2Error
    );
    assert_eq!(
        unsafe { api::get_status::<Clock>(f.c, -1, &mut st) },
        fmi2Error
    );
    assert_eq!(f.step(0.1, 0.1), fmi2OK);
    // A NULL value is an error (and ends the instance's run).
    assert_eq!(
        unsafe { api::get_real_status::<Clock>(f.c, fmi2LastSuccessfulTime, ptr::null_mut()) },
        fmi2Error
    );
    assert_eq!(f.step(0.2, 0.01), fmi2Error);
    // The error state still answers where the last step ended.
    let (s, t) = f.last_time();
    assert!(s == fmi2OK && close(t, 0.2), "{s:?} {t}");
}

#[test]
fn status_before_initialization_is_a_sequence_error() {
    let log = Log::default();
    let c = crate::instantiate::<Clock>("early", &log, false);
    let mut t = 0.0;
    let s = unsafe { api::get_real_status::<Clock>(c, fmi2LastSuccessfulTime, &mut t) };
    assert_eq!(s, fmi2Error);
    unsafe { glue::free_instance::<Clock, Fmi2>(c, "fmi2FreeInstance") };
    let e = log.entries.lock().unwrap();
    assert!(
        e.iter()
            .any(|e| e.message.contains("illegal call sequence")),
        "{e:?}"
    );
}
