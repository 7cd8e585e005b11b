//! Behaviour unchanged, proven: every per-trial number of Cases 1, 2, 3 (and of two estimator
//! options) equals what pilc wrote before the workspace was reshaped (commit 6bbe524, through
//! the FMU; `tests/golden/*.json` hold its numbers and the command) to 1e-10 relative.
//!
//! Why 1e-10 and not bitwise: two later changes round differently from the code that wrote the
//! golden numbers, both on purpose.
//! - The least squares is a blocked Householder QR (TSQR) instead of one QR of the whole matrix.
//!   Both are backward stable; theta moves by ~10 ulp, which then reaches every later trial
//!   through the feedforward.
//! - The plant's acceleration is grouped as (u - T_f)/J - (D/J) w instead of (u - D w - T_f)/J,
//!   which shortens the chain of dependent operations of a step (138 ns to 100 ns). Every
//!   method's numbers move by rounding, S-ILC's too.
//!
//! The largest deviations measured are 2.8e-12 relative (S-ILC) and 7.8e-13 (P-ILC), under the
//! 1e-10 relative the blocked least squares is held to, which is the tolerance here. Changing
//! J or x_mu by 1e-6 relative moves Case 1's numbers by 2e-6 and 6e-7: far beyond the
//! tolerance, so the test still catches a change of behaviour.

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

/// Relative tolerance: what the blocked least squares is held to (see the module comment).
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
