//! The learner against a real FMU that fails mid-trial: the fixture FaultyStage.fmu (the stage
//! with fmi2Error, fmi2Discard or NaN outputs injected at t = 1.234 s of trial 3). The run stops
//! with a message naming the trial, the time and what the FMU returned; the finished trials are
//! kept and the summary says the run was cut short.
//! Needs `cargo xtask fixtures` first; BALLSCREW_FAULTY_FMU overrides the path.

use std::collections::BTreeMap;
use std::path::PathBuf;

use pilc::config::{Config, Method};
use pilc::plant::{EmbeddedPlant, FmuPlant};
use pilc::schedule::{run_schedule, RunOutput};

use crate::common;

use common::check_written;

/// The fixture, which must exist (a missing fixture fails the test, it is not skipped).
fn fixture() -> PathBuf {
    common::artefact(
        "BALLSCREW_FAULTY_FMU",
        "fmu/fixtures/FaultyStage.fmu",
        "run `cargo xtask fixtures` first",
    )
}

const ERROR: i32 = 1;
const DISCARD: i32 = 2;
const NAN: i32 = 3;

/// Case 1 (three methods, four trials) with the fault at t = 1.234 s of trial 3: the fixture
/// counts runs reaching fault_time, and trial 3 of the first method is run 2 * 3 + 1.
fn config(kind: i32) -> Config {
    let mut c = Config::case(1).unwrap();
    c.set_total_trials(4);
    c.plant.fmu_parameters = BTreeMap::from([
        ("fault_kind".to_string(), f64::from(kind)),
        ("fault_time".to_string(), 1.234),
        ("fault_run".to_string(), 7.0),
    ]);
    c
}

fn run_with_fault(kind: i32) -> (Config, RunOutput) {
    let c = config(kind);
    let mut plant = FmuPlant::load(&fixture(), &c.plant, c.trial_length).unwrap();
    let o = run_schedule(&c, &mut plant, |_| {}).unwrap();
    (c, o)
}

/// Every row of a run, in trial order, then method order.
fn rows(o: &RunOutput) -> Vec<pilc::run_folder::TrialRecord> {
    let mut rows: Vec<_> = o
        .summary
        .methods
        .values()
        .flat_map(|m| m.trials.clone())
        .collect();
    rows.sort_by_key(|t| (t.trial, t.method));
    rows
}

/// What every fault must give; returns the error message.
fn check_cut_short(c: &Config, o: &RunOutput) -> String {
    let e = o.summary.error.clone().expect("the run stops");
    assert!(e.starts_with("trial 3 (s-ilc): "), "{e}");
    // Times print with 6 decimals; the fault is at sample 1234 of the 1 ms grid, so rounding of
    // k * 1e-3 cannot move the printed value.
    assert!(e.contains("t = 1.234000 s"), "{e}");
    // Trials 1 and 2 of every method, nothing of trial 3.
    let got: Vec<(usize, Method)> = rows(o).iter().map(|t| (t.trial, t.method)).collect();
    let want: Vec<(usize, Method)> = [1, 2]
        .into_iter()
        .flat_map(|j| Method::PAPER.map(|m| (j, m)))
        .collect();
    assert_eq!(got, want, "the finished trials are kept");
    // They are the stage's own trials: the fault machinery changes nothing before the fault.
    // Same plant code, inputs and arithmetic as the embedded model, so 1e-12 relative leaves
    // room for rounding only (as in fmu_plant.rs).
    let mut clean = c.clone();
    clean.plant.fmu_parameters.clear();
    clean.set_total_trials(2);
    let mut emb = EmbeddedPlant::new(&clean.plant).unwrap();
    let reference = run_schedule(&clean, &mut emb, |_| {}).unwrap();
    assert!(reference.summary.error.is_none());
    for (a, b) in rows(o).iter().zip(&rows(&reference)) {
        let rel = ((a.rms_m - b.rms_m) / b.rms_m).abs();
        assert!(
            rel <= 1e-12,
            "trial {} {:?}: {} vs {}",
            a.trial,
            a.method,
            a.rms_m,
            b.rms_m
        );
    }
    // summary.json says the run was cut short, and why; the finished trials' CSVs are there.
    let dir = tempfile::tempdir().unwrap();
    o.write(dir.path()).unwrap();
    check_written(dir.path(), &e);
    e
}

#[test]
fn fmi2_error_mid_trial() {
    let (c, o) = run_with_fault(ERROR);
    let e = check_cut_short(&c, &o);
    assert!(
        e.contains("fmi2DoStep from t = 1.234000 s returned fmi2Error"),
        "{e}"
    );
}

#[test]
fn fmi2_discard_mid_trial() {
    let (c, o) = run_with_fault(DISCARD);
    let e = check_cut_short(&c, &o);
    assert!(
        e.contains("fmi2DoStep from t = 1.234000 s returned fmi2Discard"),
        "{e}"
    );
    // The fixture integrates half of the 1 ms step before discarding: the message carries
    // fmi2LastSuccessfulTime (1.2345 s, not the communication point) and fmi2Terminated.
    assert!(
        e.contains("got to t = 1.234500 s (fmi2LastSuccessfulTime)"),
        "{e}"
    );
    assert!(e.contains("cannot continue (fmi2Terminated)"), "{e}");
}

#[test]
fn nan_output_mid_trial() {
    let (c, o) = run_with_fault(NAN);
    let e = check_cut_short(&c, &o);
    assert!(
        e.contains("fmi2GetReal returned x = NaN at t = 1.234000 s"),
        "{e}"
    );
}

#[test]
fn fault_parameters_are_checked() {
    let mut c = config(ERROR);
    c.plant.fmu_parameters.insert("fault_kind".into(), 1.5);
    let e = FmuPlant::load(&fixture(), &c.plant, c.trial_length)
        .err()
        .unwrap();
    assert!(
        e.to_string().contains("fault_kind: 1.5 is not an integer"),
        "{e}"
    );
    let mut c = config(ERROR);
    c.plant.fmu_parameters.insert("no_such".into(), 1.0);
    let e = FmuPlant::load(&fixture(), &c.plant, c.trial_length)
        .err()
        .unwrap();
    assert!(
        e.to_string()
            .contains("no_such: the FMU has no such variable"),
        "{e}"
    );
    let e = EmbeddedPlant::new(&config(ERROR).plant).err().unwrap();
    assert!(e.to_string().contains("needs an FMU plant"), "{e}");
}
