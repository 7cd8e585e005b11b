//! Behaviour unchanged, proven: every per-trial number of Cases 1, 2, 3 (and of two estimator
//! options) is bitwise equal to what pilc wrote before the workspace was reshaped (commit
//! 6bbe524, through the FMU; `tests/golden/*.json` hold its numbers and the command). Exact
//! equality, no tolerance: the same arithmetic in the same order must give the same bits.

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

fn bits(v: &Option<Vec<f64>>) -> Option<Vec<u64>> {
    v.as_ref().map(|v| v.iter().map(|x| x.to_bits()).collect())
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
        assert_eq!(got.rms_m.to_bits(), want.rms_m.to_bits(), "{at}: rms");
        assert_eq!(got.max_m.to_bits(), want.max_m.to_bits(), "{at}: max");
        assert_eq!(
            bits(&got.theta_applied),
            bits(&want.theta_applied),
            "{at}: theta applied"
        );
        assert_eq!(
            bits(&got.theta_next),
            bits(&want.theta_next),
            "{at}: theta next"
        );
        assert_eq!(
            got.cond.map(f64::to_bits),
            want.cond.map(f64::to_bits),
            "{at}: cond"
        );
        n += 1;
    }
    let total: usize = run.methods.values().map(|m| m.trials.len()).sum();
    assert_eq!(n, total, "{file}: the run has trials the golden file lacks");
    assert_eq!(n, 30, "{file}: 3 methods x 10 trials");
}

#[test]
fn cases_1_2_3_are_bitwise_unchanged() {
    for case in [1, 2, 3] {
        check(&format!("case{case}.json"), Config::case(case).unwrap());
    }
}

#[test]
fn estimator_options_are_bitwise_unchanged() {
    let mut c = Config::case(1).unwrap();
    c.estimator.parse_options("filtered,motion-rows").unwrap();
    check("case1-filtered-motion-rows.json", c);
    let mut c = Config::case(3).unwrap();
    c.estimator.bounds = Some(BoundsSpec::Preset("nominal:30".into()));
    check("case3-bounds-nominal30.json", c);
}
