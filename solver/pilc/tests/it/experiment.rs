//! The experiment preset's goals measured (docs/estimation.md, "The experiment preset"),
//! through the embedded plant (the FMU gives the same runs, `fmu_plant.rs`): the paper's
//! Fig. 14 tendencies with the paper's P-ILC (`examples/experiment.toml`), and the goals with
//! the bases and estimator of `examples/experiment_bases.toml`. The thresholds are the goals'.

use std::path::PathBuf;

use pilc::claims::{claim_1, claim_2, ClaimTrials};
use pilc::config::{Config, Method};
use pilc::plant::EmbeddedPlant;
use pilc::run_folder::Summary;
use pilc::schedule::run_schedule;

fn example(name: &str) -> Config {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name);
    Config::from_file(&path).unwrap()
}

fn run(config: &Config) -> Summary {
    let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
    let s = run_schedule(config, &mut plant, |_| {}).unwrap().summary;
    assert!(s.error.is_none(), "{:?}", s.error);
    s
}

fn rms(s: &Summary, j: usize) -> f64 {
    s.trial(Method::PropPilc, j).unwrap().rms_m
}

/// T_c/K_T of Prop. P-ILC after trial `j`, relative to the truth (the plant's mean level).
fn coulomb_error(s: &Summary, j: usize) -> f64 {
    let theta = s
        .trial(Method::PropPilc, j)
        .unwrap()
        .theta_next
        .clone()
        .unwrap();
    let truth = s.theta_true.as_ref().unwrap()[2];
    theta[2] / truth - 1.0
}

/// The paper's experiment (Fig. 14) shows the simulation's tendencies with larger errors and a
/// Coulomb estimate below the one identified: with the paper's P-ILC, the errors after trials
/// 5 and 10 are above the ideal stage's, and T_c/K_T below the truth.
#[test]
fn the_paper_method_shows_fig14s_tendencies() {
    let exp = run(&example("experiment.toml"));
    let ideal = run(&Config::case(1).unwrap());
    for j in [5, 10] {
        assert!(rms(&exp, j) > rms(&ideal, j), "trial {j}");
    }
    assert!(coulomb_error(&exp, 10) < 0.0);
    let t = ClaimTrials::of(&exp);
    assert_eq!(claim_1(&exp, t), Some(true));
}

/// The goals: RMS after trials 5 and 10 at most 0.6x the paper's P-ILC on the same plant,
/// T_c/K_T within 5 % after trial 10, claims 1-2 holding; on the ideal Case 1 the same
/// configuration is not worse than the paper's method (RMS at trials 5 and 10).
#[test]
fn the_best_bases_reach_the_goals() {
    let paper = run(&example("experiment.toml"));
    let best_config = example("experiment_bases.toml");
    let best = run(&best_config);
    for j in [5, 10] {
        let ratio = rms(&best, j) / rms(&paper, j);
        assert!(ratio <= 0.6, "trial {j}: {ratio:.4}x the paper's P-ILC");
    }
    let e = coulomb_error(&best, 10);
    assert!(e.abs() <= 0.05, "T_c/K_T {:+.2} %", 100.0 * e);
    let t = ClaimTrials::of(&best);
    assert_eq!(
        (claim_1(&best, t), claim_2(&best, t)),
        (Some(true), Some(true))
    );

    let mut ideal_best = best_config;
    ideal_best.plant = Default::default();
    let ideal_best = run(&ideal_best);
    let ideal_paper = run(&Config::case(1).unwrap());
    for j in [5, 10] {
        assert!(
            rms(&ideal_best, j) <= rms(&ideal_paper, j),
            "ideal trial {j}"
        );
    }
}
