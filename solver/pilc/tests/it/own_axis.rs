//! A plant the project did not make the usual way: FeedAxis.fmu, written in C against the FMI
//! 2.0 headers (tests/c-axis-fmu), with other names, the position in mm, other parameters, no
//! FMU state and steps of at most 0.5 ms. Through it: the variable mapping and its unit, the
//! parameters by name, every reset strategy, substeps, and a truth only where it is known.
//! Needs `bash tests/c-axis-fmu/build.sh` and `cargo xtask fmu` (scripts/test.sh does both).

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use pilc::config::{Config, Method};
use pilc::plant::parameters::ParamValue;
use pilc::plant::variables::{VariableMap, VariableSpec, VariableTable};
use pilc::plant::{FmuFile, FmuLog, FmuPlant, FmuSource, Plant, PlantOverrides, ResetStrategy};
use pilc::schedule::{run_parallel, run_schedule};
use pilc::truth::TruthSettings;

use crate::common;

fn feed_axis() -> PathBuf {
    common::artefact(
        "FEED_AXIS_FMU",
        "fmu/fixtures/FeedAxis.fmu",
        "run `bash tests/c-axis-fmu/build.sh` first",
    )
}

fn feed_axis_no_reset() -> PathBuf {
    common::artefact(
        "FEED_AXIS_NO_RESET_FMU",
        "fmu/fixtures/FeedAxisNoReset.fmu",
        "run `bash tests/c-axis-fmu/build.sh` first",
    )
}

fn name(n: &str) -> Option<VariableSpec> {
    Some(VariableSpec::Name(n.into()))
}

/// The mapping and the substeps FeedAxis needs.
fn axis_plant() -> PlantOverrides {
    PlantOverrides {
        variables: VariableMap {
            current: name("drive.iq"),
            position: name("table.position"),
            friction: name("table.friction"),
            trial: None,
        },
        substeps: Some(2),
        ..PlantOverrides::default()
    }
}

/// FeedAxis's own parameters as the truth.
fn axis_truth() -> TruthSettings {
    TruthSettings {
        j: 0.012,
        d: 0.15,
        k_t: 0.9,
        r: 10e-3 / (2.0 * PI),
        t_c: 2.5,
    }
}

fn short_config(plant: PlantOverrides) -> Config {
    let mut c = Config::case(1).unwrap();
    c.plant = plant;
    c.methods = vec![Method::SIlc];
    c.set_total_trials(2);
    c
}

fn load(c: &Config, path: &std::path::Path) -> Result<FmuPlant, String> {
    FmuPlant::load(path, &c.plant, c.trial_length).map_err(|e| pilc::error::chain(&e))
}

/// Holding 1 A for 0.2 s with friction off, the position read through the mapping is the FMU's
/// mm value converted to m: equal to the rigid-body motion x = R K_T/(J s^2 + D s) of a step
/// within 1e-9 relative (RK4 with 50 us steps; the error is far below that).
#[test]
fn the_position_in_mm_arrives_in_metres() {
    let mut p = axis_plant();
    p.parameters = BTreeMap::from([("friction.enabled".into(), ParamValue::Boolean(false))]);
    let c = short_config(p);
    let mut plant = load(&c, &feed_axis()).unwrap();
    plant.reset().unwrap();
    let (ts, n) = (1e-3, 200);
    for k in 0..n {
        plant.step(k as f64 * ts, ts, 1.0).unwrap();
    }
    let x = plant.outputs().unwrap().x;
    let t = axis_truth();
    let (a, g) = (t.d / t.j, t.k_t * t.r / t.d);
    let time = n as f64 * ts;
    let want = g * (time - (1.0 - (-a * time).exp()) / a);
    assert!(((x - want) / want).abs() < 1e-9, "{x} m vs {want} m");
    assert!(
        want > 1e-4 && want < 1e-1,
        "a displacement in metres, not mm"
    );
}

/// Every kind of mistake is one error naming it, before any trial.
#[test]
fn mapping_and_parameter_mistakes_are_one_error_each() {
    let fmu = feed_axis();
    let err = |p: PlantOverrides| load(&short_config(p), &fmu).err().unwrap();
    let e = err(PlantOverrides::default());
    assert!(
        e.contains("no variable `i`") && e.contains("drive.iq [A]"),
        "{e}"
    );
    let mut p = axis_plant();
    p.variables.position = name("table.friction");
    let e = err(p);
    assert!(
        e.contains("`table.friction` is in `N.m` (base units kg m2 s-2), not a length"),
        "{e}"
    );
    let mut p = axis_plant();
    p.variables.current = name("inertia");
    assert!(err(p).contains("`inertia` has causality parameter, not input"));
    let mut p = axis_plant();
    p.variables.position = name("solver.steps");
    assert!(err(p).contains("`solver.steps` is an Integer variable, not a Real"));
    for (key, value, needle) in [
        (
            "friction.law",
            ParamValue::Name("dahl".into()),
            "has no item \"dahl\"; its items: tanh (1), exponential (2)",
        ),
        (
            "solver.steps",
            ParamValue::Real(2.5),
            "2.5 is not an integer",
        ),
        (
            "friction.enabled",
            ParamValue::Integer(1),
            "1 is not true or false",
        ),
        (
            "nope",
            ParamValue::Real(1.0),
            "the FMU has no such variable",
        ),
        ("table.position", ParamValue::Real(1.0), "causality output"),
        (
            "drive.iq",
            ParamValue::Real(1.0),
            "the current the learner drives",
        ),
    ] {
        let mut p = axis_plant();
        p.parameters = BTreeMap::from([(key.to_string(), value)]);
        let e = err(p);
        assert!(
            e.contains(&format!("[plant.parameters] {key}: ")) && e.contains(needle),
            "{key}: {e}"
        );
    }
    // BallScrewStage's own [plant] keys are checked by the same mechanism.
    let mut p = axis_plant();
    p.j = Some(0.02);
    assert!(err(p).contains("[plant] J: the FMU has no such variable"));
}

/// Parameters of every type reach the FMU and are read back (a Boolean as 0/1, an
/// Enumeration as its value).
#[test]
fn parameters_of_every_type_reach_the_fmu() {
    let mut p = axis_plant();
    p.parameters = BTreeMap::from([
        ("inertia".into(), ParamValue::Real(0.02)),
        (
            "friction.law".into(),
            ParamValue::Name("exponential".into()),
        ),
        ("friction.enabled".into(), ParamValue::Boolean(false)),
        ("solver.steps".into(), ParamValue::Integer(20)),
    ]);
    let mut plant = load(&short_config(p), &feed_axis()).unwrap();
    let read = plant.parameters().unwrap();
    assert_eq!(read["inertia"], 0.02);
    assert_eq!(read["friction.law"], 2.0);
    assert_eq!(read["friction.enabled"], 0.0);
    assert_eq!(read["solver.steps"], 20.0);
    assert_eq!(read["coulomb"], 2.5, "the others keep their start values");
}

/// The three ways back to the initial state: BallScrewStage restores its FMU state, FeedAxis
/// is reset, FeedAxisNoReset (whose fmi2Reset fails) is instantiated again. The last two run
/// the same model with the parameters set again, so their trials are identical, and each
/// trial repeats the first one exactly (the initial state is restored).
#[test]
fn every_lifecycle_restores_the_initial_state() {
    let mut p = axis_plant();
    p.parameters = BTreeMap::from([("coulomb".into(), ParamValue::Real(2.0))]);
    let mut c = short_config(p);
    c.methods = vec![Method::PropPilc];
    c.set_total_trials(3);
    let mut runs = Vec::new();
    for (path, strategy) in [
        (feed_axis(), ResetStrategy::Reset),
        (feed_axis_no_reset(), ResetStrategy::Reinstantiate),
    ] {
        let mut plant = load(&c, &path).unwrap();
        let out = run_schedule(&c, &mut plant, |_| {}).unwrap().summary;
        assert!(out.error.is_none(), "{:?}", out.error);
        assert_eq!(out.plant.fmu.as_ref().unwrap().reset, Some(strategy));
        assert_eq!(out.plant_parameters["coulomb"], 2.0, "set again every time");
        runs.push(out.methods[&Method::PropPilc].trials.clone());
    }
    assert_eq!(runs[0], runs[1]);
    // The first trial of a fresh plant equals the first after a reset of a used one.
    let mut plant = load(&c, &feed_axis_no_reset()).unwrap();
    let one = run_schedule(&c, &mut plant, |_| {}).unwrap().summary;
    assert_eq!(one.methods[&Method::PropPilc].trials, runs[0]);
    let c = short_config(PlantOverrides::default());
    let mut stage = FmuPlant::load(&common::packaged_fmu(), &c.plant, c.trial_length).unwrap();
    let out = run_schedule(&c, &mut stage, |_| {}).unwrap().summary;
    assert_eq!(out.plant.fmu.unwrap().reset, Some(ResetStrategy::FmuState));
}

/// Methods on parallel workers, each with its own instance: the summary records the strategy
/// the instances fell back to, and the trials equal the serial run's.
#[test]
fn parallel_workers_report_the_reset_they_fell_back_to() {
    let mut p = axis_plant();
    p.parameters = BTreeMap::from([("coulomb".into(), ParamValue::Real(2.0))]);
    let mut c = short_config(p);
    c.methods = Method::ALL.to_vec();
    c.set_total_trials(2);
    let source = FmuSource {
        file: FmuFile::open(&feed_axis_no_reset(), &c.plant).unwrap(),
        stop_time: c.trial_length,
        log: FmuLog::Problems,
    };
    let parallel = run_parallel(&c, &source, 3, |_| {}, &AtomicBool::new(false))
        .unwrap()
        .summary;
    assert!(parallel.error.is_none(), "{:?}", parallel.error);
    let reset = parallel.plant.fmu.as_ref().unwrap().reset;
    assert_eq!(reset, Some(ResetStrategy::Reinstantiate));
    let mut plant = load(&c, &feed_axis_no_reset()).unwrap();
    let serial = run_schedule(&c, &mut plant, |_| {}).unwrap().summary;
    assert_eq!(serial.methods, parallel.methods);
}

/// Without `substeps` FeedAxis refuses the 1 ms step, and the error says what to set.
#[test]
fn an_fmu_that_needs_shorter_steps_says_so() {
    let mut p = axis_plant();
    p.substeps = None;
    let c = short_config(p);
    let mut plant = load(&c, &feed_axis()).unwrap();
    let out = run_schedule(&c, &mut plant, |_| {}).unwrap().summary;
    let e = out.error.unwrap();
    assert!(
        e.contains("fmi2DoStep from t = 0.000000 s returned fmi2Error")
            && e.contains("set [plant] substeps = 2"),
        "{e}"
    );
}

/// Substeps hold each sample's current over n steps: 2 steps of 0.5 ms and 4 of 0.25 ms give
/// the same trial to the integrator's accuracy. FeedAxis takes 10 RK4 steps per step and
/// starts a friction branch at the end of the RK4 step in which the velocity changed sign (it
/// does not locate reversals), so halving its step shows to first order around the reversals:
/// the RMS errors agree to 1.4e-6 relative; 1e-5 is asserted. theta_true appears only with
/// [truth]: FeedAxis has no parameters under BallScrewStage's names.
#[test]
fn substeps_and_a_truth_only_where_given() {
    let mut c = short_config(axis_plant());
    let mut plant = load(&c, &feed_axis()).unwrap();
    let two = run_schedule(&c, &mut plant, |_| {}).unwrap().summary;
    assert!(two.error.is_none(), "{:?}", two.error);
    assert_eq!(two.theta_true, None, "no truth is invented");
    c.plant.substeps = Some(4);
    c.truth = Some(axis_truth());
    let mut plant = load(&c, &feed_axis()).unwrap();
    let four = run_schedule(&c, &mut plant, |_| {}).unwrap().summary;
    let (a, b) = (
        &two.methods[&Method::SIlc].trials,
        &four.methods[&Method::SIlc].trials,
    );
    for (x, y) in a.iter().zip(b) {
        assert!(
            ((x.rms_m - y.rms_m) / y.rms_m).abs() < 1e-5,
            "{} vs {}",
            x.rms_m,
            y.rms_m
        );
    }
    let t = axis_truth();
    assert_eq!(
        four.theta_true,
        Some(pilc::truth::theta(t.j, t.d, t.k_t, t.r, t.t_c))
    );
}

/// An explicit scale replaces the declared unit: table.position with scale 1e-3 is the same
/// as its declared mm.
#[test]
fn an_explicit_scale_gives_the_same_position() {
    let mut scaled = axis_plant();
    scaled.variables.position = Some(VariableSpec::Table(VariableTable {
        name: "table.position".into(),
        scale: Some(1e-3),
    }));
    let a = short_config(axis_plant());
    let b = short_config(scaled);
    let run = |c: &Config| {
        let mut plant = load(c, &feed_axis()).unwrap();
        run_schedule(c, &mut plant, |_| {}).unwrap().summary.methods[&Method::SIlc]
            .trials
            .clone()
    };
    assert_eq!(run(&a), run(&b));
}

/// examples/feed_axis.toml is the config of the README's "Your own axis": it loads FeedAxis.
#[test]
fn the_example_config_drives_feed_axis() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/feed_axis.toml");
    let c = Config::from_file(&path).unwrap();
    assert_eq!(c.plant.substeps(), 2);
    let mut plant = load(&c, &feed_axis()).unwrap();
    assert_eq!(plant.parameters().unwrap()["solver.steps"], 10.0);
}
