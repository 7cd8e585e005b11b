//! The paper's claims (docs/protocol.md section 7) with exactly its thresholds, on the
//! default cases with the embedded plant (the FMU gives the same numbers: see `fmu_plant.rs`).

use pilc::config::{Config, Method};
use pilc::plant::{EmbeddedPlant, FrictionName};
use pilc::run_folder::Summary;
use pilc::schedule::run_schedule;

const PROP: Method = Method::PropPilc;
const CONV: Method = Method::ConvPilc;
const SILC: Method = Method::SIlc;

fn run_case(config: &Config) -> Summary {
    let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
    let out = run_schedule(config, &mut plant, |_| {}).unwrap().summary;
    assert!(out.error.is_none(), "run stopped: {:?}", out.error);
    out
}

fn rms(o: &Summary, m: Method, j: usize) -> f64 {
    o.trial(m, j).unwrap().rms_m
}

fn max(o: &Summary, m: Method, j: usize) -> f64 {
    o.trial(m, j).unwrap().max_m
}

/// Claims 1-3, shared by Case 1 and Case 2.
fn claims_1_to_3(o: &Summary) {
    claim_1(o);
    claim_2(o);
    claim_3(o);
}

fn claim_1(o: &Summary) {
    for j in [5, 10] {
        assert!(
            3.0 * rms(o, PROP, j) <= rms(o, CONV, j),
            "claim 1, trial {j}: prop RMS {} not 3x below conv {}",
            rms(o, PROP, j),
            rms(o, CONV, j)
        );
        assert!(
            3.0 * max(o, PROP, j) <= max(o, CONV, j),
            "claim 1, trial {j}: prop max {} not 3x below conv {}",
            max(o, PROP, j),
            max(o, CONV, j)
        );
    }
}

fn claim_2(o: &Summary) {
    assert!(
        rms(o, PROP, 6) <= 2.0 * rms(o, PROP, 5),
        "claim 2: prop RMS at trial 6"
    );
    assert!(
        max(o, PROP, 6) <= 2.0 * max(o, PROP, 5),
        "claim 2: prop max at trial 6"
    );
    assert!(
        rms(o, SILC, 6) >= 3.0 * rms(o, SILC, 5),
        "claim 2: S-ILC must relearn"
    );
}

fn claim_3(o: &Summary) {
    assert!(
        rms(o, SILC, 5) < rms(o, PROP, 5),
        "claim 3: S-ILC RMS at trial 5"
    );
    assert!(
        max(o, SILC, 5) < max(o, PROP, 5),
        "claim 3: S-ILC max at trial 5"
    );
}

#[test]
fn case1_claims_1_to_4() {
    let o = run_case(&Config::case(1).unwrap());
    claims_1_to_3(&o);
    let truth = o.theta_true.unwrap();
    for j in [5, 10] {
        let th = o.trial(PROP, j).unwrap().theta_next.clone().unwrap();
        for k in 0..3 {
            let rel = (th[k] - truth[k]) / truth[k];
            assert!(
                rel.abs() <= 0.20,
                "claim 4, trial {j}: theta[{k}] off by {rel:.3}"
            );
        }
        assert!(
            th[2] < truth[2],
            "claim 4, trial {j}: T_c/K_T must be underestimated"
        );
        let conv = o.trial(CONV, j).unwrap().theta_next.clone().unwrap();
        let rel_d = (conv[1] - truth[1]) / truth[1];
        assert!(
            rel_d.abs() > 0.5,
            "claim 4, trial {j}: conv D/(R K_T) off by only {rel_d:.3}"
        );
    }
}

#[test]
fn case2_claims_1_to_3() {
    claims_1_to_3(&run_case(&Config::case(2).unwrap()));
}

/// With the `approx` truth the proposed basis is nearly exact: T_c/K_T within 6 % and below
/// (an independent implementation of the protocol gets -4.7 %).
#[test]
fn approx_truth_recovers_coulomb_friction() {
    let mut c = Config::case(1).unwrap();
    c.plant.friction_model = Some(FrictionName::Approx);
    c.methods = vec![PROP];
    c.set_total_trials(5);
    let o = run_case(&c);
    let th = o.trial(PROP, 5).unwrap().theta_next.clone().unwrap();
    let rel = (th[2] - 4.4755) / 4.4755;
    assert!(rel < 0.0 && rel > -0.06, "T_c/K_T relative error {rel:.4}");
}

/// Case 3: the unbounded fit is meaningless on micro-motion, and the learner says so.
#[test]
fn case3_warns_about_untrustworthy_parameters() {
    let mut c = Config::case(3).unwrap();
    c.methods = vec![PROP];
    let o = run_case(&c);
    let mut warned = 0;
    for t in o.trials(PROP) {
        let est = t.estimate.as_ref().unwrap();
        let negative = est.theta.iter().any(|v| *v < 0.0);
        let weak = est.shares[..2].iter().any(|s| *s < 0.01);
        assert_eq!(
            negative || weak,
            !t.warnings.is_empty(),
            "trial {}: warnings {:?} for theta {:?} shares {:?}",
            t.trial,
            t.warnings,
            est.theta,
            est.shares
        );
        warned += usize::from(!t.warnings.is_empty());
    }
    assert!(warned > 0, "no Case 3 trial was flagged");
    let json = pilc::run_folder::summary_json(&o);
    assert!(
        json.contains("cannot be trusted"),
        "summary.json carries the warnings"
    );
}

/// The estimator option for Case 1: `filtered,motion-rows` brings every theta component within 5 % of
/// the truth after trial 5 and keeps claims 1 and 3 in Cases 1 and 2. What it misses (measured,
/// in docs/estimation.md): T_c/K_T is -6.9 % after trial 10, and in Case 1 claim 2's trial-6 RMS
/// is 2.04x trial 5 (limit 2x), so claim 2 is asserted for Case 2 only.
#[test]
fn filtered_motion_rows_estimator() {
    for case in [1, 2] {
        let mut c = Config::case(case).unwrap();
        c.estimator.parse_options("filtered,motion-rows").unwrap();
        let o = run_case(&c);
        claim_1(&o);
        claim_3(&o);
        if case == 2 {
            claim_2(&o);
        }
        if case == 1 {
            let truth = o.theta_true.unwrap();
            let th = o.trial(PROP, 5).unwrap().theta_next.clone().unwrap();
            for k in 0..3 {
                let rel = (th[k] - truth[k]) / truth[k];
                assert!(
                    rel.abs() <= 0.05,
                    "theta[{k}] off by {rel:.4} after trial 5"
                );
            }
        }
    }
}

/// The estimator option for Case 3: bounds around the nominal model keep theta physical, the viscosity
/// within 2x of the truth, and the error at trial 6 within 2x of trial 5.
#[test]
fn nominal_bounds_keep_case3_physical() {
    let mut c = Config::case(3).unwrap();
    c.methods = vec![PROP];
    c.estimator.bounds = Some(pilc::estimator::BoundsSpec::Preset("nominal:30".into()));
    let o = run_case(&c);
    let truth = o.theta_true.unwrap();
    for t in o.trials(PROP) {
        let th = t.theta_next.as_ref().unwrap();
        assert!(th.iter().all(|v| *v >= 0.0), "trial {}: {th:?}", t.trial);
        assert!(
            th[1] <= 2.0 * truth[1] && th[1] >= 0.5 * truth[1],
            "trial {}: {th:?}",
            t.trial
        );
    }
    assert!(rms(&o, PROP, 6) <= 2.0 * rms(&o, PROP, 5));
}
