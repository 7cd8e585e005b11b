//! The glue with a model that panics: fmi2Fatal and a logged message, never an unwind into C.

use crate::log::*;
use fmu_export::fmi2::{api, Fmi2};
use fmu_export::glue;
use fmu_export::model::vars::*;
use fmu_export::model::Model;
use std::convert::Infallible;

struct Boom;

static VARS: [Variable<Boom>; 1] = [Variable {
    name: "y",
    vr: 0,
    description: "panics when read",
    causality: Causality::Output,
    variability: Variability::Continuous,
    initial: Some(Initial::Calculated),
    kind: Kind::Real {
        unit: None,
        display_unit: None,
        min: None,
        max: None,
        get: |_| panic!("getter exploded"),
        set: None,
    },
    depends_on: &[],
}];

impl Model for Boom {
    const MODEL_IDENTIFIER: &'static str = "Boom";
    const GUID: &'static str = "{boom}";
    const INFO: ModelInfo = crate::info("Boom");
    const SNAPSHOT_LEN: usize = 0;
    type Snapshot = ();
    type Error = Infallible;
    fn new() -> Self {
        Boom
    }
    fn variables() -> &'static [Variable<Self>] {
        &VARS
    }
    fn exit_initialization(&mut self) -> Result<(), Infallible> {
        Ok(())
    }
    fn do_step(&mut self, _h: f64) -> Result<(), Infallible> {
        panic!("step exploded")
    }
    fn snapshot(&self) {}
    fn restore(&mut self, _: &()) -> Result<(), Infallible> {
        Ok(())
    }
    fn snapshot_to_f64(_: &(), _: &mut [f64]) {}
    fn snapshot_from_f64(_: &[f64]) -> Result<(), Infallible> {
        Ok(())
    }
}

#[test]
fn panics_become_fatal_and_are_logged() {
    let log = Log::default();
    let c = crate::instantiate::<Boom>("boom", &log, false);
    assert!(!c.is_null());
    assert_eq!(
        api::setup_experiment::<Boom>(c, 0, 0.0, 0.0, 0, 0.0),
        fmi2OK
    );
    assert_eq!(api::enter_initialization_mode::<Boom>(c), fmi2OK);
    let mut y = 0.0;
    assert_eq!(
        unsafe { api::get_real::<Boom>(c, &0, 1, &mut y) },
        fmi2Fatal
    );
    assert_eq!(api::reset::<Boom>(c), fmi2OK);
    assert_eq!(
        api::setup_experiment::<Boom>(c, 0, 0.0, 0.0, 0, 0.0),
        fmi2OK
    );
    assert_eq!(api::enter_initialization_mode::<Boom>(c), fmi2OK);
    assert_eq!(api::exit_initialization_mode::<Boom>(c), fmi2OK);
    assert_eq!(api::do_step::<Boom>(c, 0.0, 0.1, 0), fmi2Fatal);
    // After the fatal error the instance is in the error state.
    assert_eq!(api::do_step::<Boom>(c, 0.0, 0.1, 0), fmi2Error);
    unsafe { glue::free_instance::<Boom, Fmi2>(c, "fmi2FreeInstance") };
    let e = log.entries.lock().unwrap();
    for needle in ["getter exploded", "step exploded"] {
        assert!(
            e.iter().any(|e| e.status == fmi2Fatal as i32
                && e.name == "boom"
                && e.message.contains(needle)),
            "{needle}: {e:?}"
        );
    }
}
