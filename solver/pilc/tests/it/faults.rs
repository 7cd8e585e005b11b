//! A plant that fails mid-trial stops the run with a message naming the trial and the time, and
//! the finished trials are kept.

use pilc::config::{Config, Method};
use pilc::plant::{EmbeddedPlant, Outputs, Parameters, Plant, PlantError, PlantInfo};
use pilc::run_folder::Summary;
use pilc::schedule::run_schedule;

/// The embedded plant, failing like an FMU returning fmi2Error at `fail_at` in trial `fail_trial`.
struct Failing {
    inner: EmbeddedPlant,
    trial: usize,
    fail_trial: usize,
    fail_at: f64,
    nan: bool,
}

impl Plant for Failing {
    fn describe(&self) -> PlantInfo {
        PlantInfo {
            description: "failing test plant".into(),
            fmu: None,
            units: Default::default(),
        }
    }
    fn reset(&mut self) -> Result<(), PlantError> {
        self.trial += 1;
        self.inner.reset()
    }
    fn outputs(&mut self) -> Result<Outputs, PlantError> {
        self.inner.outputs()
    }
    fn step(&mut self, t: f64, h: f64, i: f64) -> Result<(), PlantError> {
        if self.trial == self.fail_trial && t >= self.fail_at {
            if self.nan {
                return self.inner.step(t, h, f64::NAN).or(Err(PlantError::Model {
                    time: t,
                    detail: "non-finite state".into(),
                }));
            }
            return Err(PlantError::Step {
                time: t,
                status: "fmi2Error",
                detail: String::new(),
            });
        }
        self.inner.step(t, h, i)
    }
    fn parameters(&mut self) -> Result<Parameters, PlantError> {
        self.inner.parameters()
    }
}

fn run_failing(nan: bool) -> Summary {
    let mut c = Config::case(1).unwrap();
    c.methods = vec![Method::SIlc];
    let mut plant = Failing {
        inner: EmbeddedPlant::new(&c.plant).unwrap(),
        trial: 0,
        fail_trial: 3,
        fail_at: 1.5,
        nan,
    };
    run_schedule(&c, &mut plant, |_| {}).unwrap().summary
}

#[test]
fn error_mid_trial_names_trial_and_time() {
    let o = run_failing(false);
    let e = o.error.as_deref().expect("the run stops");
    assert!(e.contains("trial 3") && e.contains("t = 1.500"), "{e}");
    assert!(!o.completed);
    assert_eq!(
        o.trials(Method::SIlc).len(),
        2,
        "the two finished trials are kept"
    );
}

#[test]
fn non_finite_plant_stops_the_run() {
    let o = run_failing(true);
    let e = o.error.as_deref().expect("the run stops");
    assert!(e.contains("trial 3") && e.contains("non-finite"), "{e}");
    assert_eq!(o.trials(Method::SIlc).len(), 2);
}
