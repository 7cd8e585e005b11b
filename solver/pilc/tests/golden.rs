//! Behaviour unchanged, proven: every per-trial number of Cases 1, 2, 3 (and of two estimator
//! options) equals what pilc wrote before the workspace was reshaped (commit 6bbe524, through
//! the FMU; `tests/golden/*.json` hold its numbers and the command) to 1e-10 relative.
//!
//! Why 1e-10 and not bitwise (as this test was until issue 13): the least squares is now a
//! blocked Householder QR (TSQR) instead of one QR of the whole matrix. Both are backward
//! stable, but they round differently: theta moves by ~10 ulp, which then reaches every later
//! trial through the feedforward; the largest deviation measured is 7e-13 relative (Case 1).
//! Issue 13 allows 1e-10 relative. S-ILC, which has no least squares, is still checked bitwise:
//! the filters and the trial loop must keep their arithmetic exactly. Changing J or x_mu by 1e-6 relative moves Case 1's numbers
//! by 2e-6 and 6e-7: far beyond the tolerance, so the test still catches a change of behaviour.

use pilc::config::Config;
use pilc::estimator::BoundsSpec;
use pilc::plant::EmbeddedPlant;
use pilc::schedule::run_schedule;
use serde::Deserialize;

#[derive(Deserialize)]
struct Golden {
    trials: Vec<Row>,
}

#[derive(Deserialize, Debug, PartialEq)]
struct Row {
    method: pilc::config::Method,
    trial: usize,
    reference: String,
    rms_m: f64,
    max_m: f64,
    theta_applied: Option<Vec<f64>>,
    theta_next: Option<Vec<f64>>,
    cond: Option<f64>,
}

/// Relative tolerance allowed by issue 13 (see the module comment).
const REL_TOL: f64 = 1e-10;

/// `got` equals `want` to REL_TOL relative (exactly where `want` is 0).
fn close(got: f64, want: f64) -> bool {
    (got - want).abs() <= REL_TOL * want.abs()
}

fn close_all(got: &Option<Vec<f64>>, want: &Option<Vec<f64>>) -> bool {
    match (got, want) {
        (None, None) => true,
        (Some(g), Some(w)) => g.len() == w.len() && g.iter().zip(w).all(|(&g, &w)| close(g, w)),
        _ => false,
    }
}

fn check(file: &str, config: Config) {
    let path = format!("{}/tests/golden/{file}", env!("CARGO_MANIFEST_DIR"));
    let golden: Golden = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
    let run = run_schedule(&config, &mut plant, |_| {}).unwrap().summary;
    assert!(run.completed, "{file}: {:?}", run.error);
    let mut n = 0;
    for want in &golden.trials {
        let got = run
            .trial(want.method, want.trial)
            .unwrap_or_else(|| panic!("{file}: no trial {} of {:?}", want.trial, want.method));
        let at = format!("{file}: trial {} {:?}", want.trial, want.method);
        assert_eq!(got.reference, want.reference, "{at}");
        if want.method == pilc::config::Method::SIlc {
            // S-ILC does not use the least squares: its numbers are still bitwise the same.
            assert_eq!(got.rms_m.to_bits(), want.rms_m.to_bits(), "{at}: rms");
            assert_eq!(got.max_m.to_bits(), want.max_m.to_bits(), "{at}: max");
        }
        assert!(
            close(got.rms_m, want.rms_m),
            "{at}: rms {} {}",
            got.rms_m,
            want.rms_m
        );
        assert!(
            close(got.max_m, want.max_m),
            "{at}: max {} {}",
            got.max_m,
            want.max_m
        );
        assert!(
            close_all(&got.theta_applied, &want.theta_applied),
            "{at}: theta applied {:?} {:?}",
            got.theta_applied,
            want.theta_applied
        );
        assert!(
            close_all(&got.theta_next, &want.theta_next),
            "{at}: theta next {:?} {:?}",
            got.theta_next,
            want.theta_next
        );
        assert!(
            close_all(&got.cond.map(|c| vec![c]), &want.cond.map(|c| vec![c])),
            "{at}: cond {:?} {:?}",
            got.cond,
            want.cond
        );
        n += 1;
    }
    let total: usize = run.methods.values().map(|m| m.trials.len()).sum();
    assert_eq!(n, total, "{file}: the run has trials the golden file lacks");
    assert_eq!(n, 30, "{file}: 3 methods x 10 trials");
}

#[test]
fn cases_1_2_3_are_unchanged() {
    for case in [1, 2, 3] {
        check(&format!("case{case}.json"), Config::case(case).unwrap());
    }
}

#[test]
fn estimator_options_are_unchanged() {
    let mut c = Config::case(1).unwrap();
    c.estimator.parse_options("filtered,motion-rows").unwrap();
    check("case1-filtered-motion-rows.json", c);
    let mut c = Config::case(3).unwrap();
    c.estimator.bounds = Some(BoundsSpec::Preset("nominal:30".into()));
    check("case3-bounds-nominal30.json", c);
}
