//! Methods in parallel, one plant each, give bitwise the serial results: the same summary, the
//! same signals, the same `on_trial` calls in the same order, and, when a trial fails, the same
//! trials kept and the same reason. Needs `cargo xtask fmu` first for the FMU case.

use pilc::config::{Config, Method};
use pilc::plant::{EmbeddedPlant, EmbeddedSource, FmuFile, FmuLog, FmuPlant, FmuSource, Plant};
use pilc::run_folder::{summary_json, Trial};
use pilc::schedule::{run_parallel, run_schedule, RunOutput};

use crate::common;

/// What `on_trial` saw: per call, the (trial, method) of each result.
type Calls = Vec<Vec<(usize, Method)>>;

fn calls_of(calls: &mut Calls) -> impl FnMut(&[Trial]) + '_ {
    |trials| {
        calls.push(
            trials
                .iter()
                .map(|t| (t.record.trial, t.record.method))
                .collect(),
        )
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// The summary as JSON without the wall-clock fields (`started`, `duration_s`), which differ
/// between any two runs.
fn timeless_json(summary: &pilc::run_folder::Summary) -> String {
    let mut s = summary.clone();
    s.started.clear();
    s.duration_s = 0.0;
    summary_json(&s)
}

/// Bitwise equal: the summary as JSON (shortest round-trip numbers, so equal text is equal
/// bits) apart from the clock, and every signal of every trial.
fn assert_same(a: &RunOutput, b: &RunOutput, what: &str) {
    assert_eq!(
        timeless_json(&a.summary),
        timeless_json(&b.summary),
        "{what}: summary"
    );
    assert_eq!(
        a.series.keys().collect::<Vec<_>>(),
        b.series.keys().collect::<Vec<_>>(),
        "{what}: trials with signals"
    );
    for (key, x) in &a.series {
        let y = &b.series[key];
        for (name, u, v) in [
            ("t", &x.t, &y.t),
            ("r", &x.r, &y.r),
            ("x", &x.x, &y.x),
            ("e", &x.e, &y.e),
            ("f", &x.f, &y.f),
            ("i", &x.i, &y.i),
            ("T_f", &x.t_f, &y.t_f),
        ] {
            assert_eq!(bits(u), bits(v), "{what}: {key:?} {name}");
        }
        assert_eq!(
            x.compensation.as_deref().map(bits),
            y.compensation.as_deref().map(bits),
            "{what}: {key:?} compensation"
        );
    }
}

fn serial(config: &Config, plant: &mut dyn Plant) -> (RunOutput, Calls) {
    let mut calls = Calls::new();
    let out = run_schedule(config, plant, calls_of(&mut calls)).unwrap();
    (out, calls)
}

fn parallel(
    config: &Config,
    source: &dyn pilc::plant::PlantSource,
    workers: usize,
) -> (RunOutput, Calls) {
    let mut calls = Calls::new();
    let out = run_parallel(
        config,
        source,
        workers,
        calls_of(&mut calls),
        &Default::default(),
    )
    .unwrap();
    (out, calls)
}

#[test]
fn parallel_methods_are_bitwise_the_serial_order_on_the_embedded_model() {
    let mut filtered = Config::case(1).unwrap();
    filtered
        .estimator
        .parse_options("filtered,motion-rows")
        .unwrap();
    for config in [
        Config::case(1).unwrap(),
        Config::case(2).unwrap(),
        Config::case(3).unwrap(),
        filtered,
    ] {
        let (want, want_calls) = serial(&config, &mut EmbeddedPlant::new(&config.plant).unwrap());
        assert!(want.summary.completed);
        assert_eq!(want_calls.len(), 10);
        for workers in [2, 3, 8] {
            let (got, calls) = parallel(&config, &EmbeddedSource(config.plant.clone()), workers);
            let what = format!("{} with {workers} workers", config.name);
            assert_same(&got, &want, &what);
            assert_eq!(calls, want_calls, "{what}: on_trial calls");
        }
    }
}

#[test]
fn parallel_methods_are_bitwise_the_serial_order_through_the_fmu() {
    let mut config = Config::case(1).unwrap();
    config.set_total_trials(6);
    let fmu = common::packaged_fmu();
    let mut plant = FmuPlant::load(&fmu, &config.plant, config.trial_length).unwrap();
    let (want, want_calls) = serial(&config, &mut plant);
    let source = FmuSource {
        file: FmuFile::open(&fmu, &config.plant).unwrap(),
        stop_time: config.trial_length,
        log: FmuLog::Problems,
    };
    let (got, calls) = parallel(&config, &source, 2);
    assert_same(&got, &want, "case 1 through the FMU");
    assert_eq!(calls, want_calls);
}

/// A divergence bound of 20 um passes trials 1-5 of Case 1 (max |e| 19.4 um at trial 1) and
/// stops S-ILC in trial 6 (20.5 um on the new reference), while the P-ILC methods pass it. In
/// either method order the run keeps trials 1-5 and reports S-ILC's trial 6, as serially; with
/// S-ILC last, the other methods' trial 6 (which a worker may have finished) is dropped.
#[test]
fn a_failing_trial_ends_the_run_as_in_the_serial_order() {
    for methods in [
        vec![Method::SIlc, Method::ConvPilc, Method::PropPilc],
        vec![Method::PropPilc, Method::ConvPilc, Method::SIlc],
    ] {
        let mut config = Config::case(1).unwrap();
        config.methods = methods;
        config.divergence_bound = 20e-6;
        let (want, want_calls) = serial(&config, &mut EmbeddedPlant::new(&config.plant).unwrap());
        let error = want.summary.error.clone().expect("the bound stops the run");
        assert!(error.starts_with("trial 6 (s-ilc)"), "{error}");
        assert_eq!(want_calls.len(), 5);
        for workers in [2, 3] {
            let (got, calls) = parallel(&config, &EmbeddedSource(config.plant.clone()), workers);
            assert_same(&got, &want, &format!("{workers} workers"));
            assert_eq!(calls, want_calls);
        }
    }
}

#[test]
fn a_plant_that_cannot_open_is_an_error() {
    let config = Config::case(1).unwrap();
    let mut bad = config.plant.clone();
    bad.fmu_parameters.insert("fault_kind".into(), 1.0);
    let e = run_parallel(
        &config,
        &EmbeddedSource(bad),
        2,
        |_| {},
        &Default::default(),
    )
    .err()
    .expect("fails");
    assert!(e.to_string().contains("needs an FMU plant"), "{e}");
}
