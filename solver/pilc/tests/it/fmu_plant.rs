//! The packaged FMU (through the `fmi` crate) and the embedded model give the same trials.
//! Needs `cargo xtask fmu` first (scripts/test.sh does it); BALLSCREW_FMU overrides the path.

use pilc::config::{Config, Method};
use pilc::plant::Plant;
use pilc::plant::{EmbeddedPlant, FmuPlant, FrictionName, PlantPreset};
use pilc::schedule::run_schedule;
use pilc::truth;

use crate::common::packaged_fmu;

fn compare(config: &Config) {
    let mut fmu = FmuPlant::load(&packaged_fmu(), &config.plant, config.trial_length).unwrap();
    let mut emb = EmbeddedPlant::new(&config.plant).unwrap();
    let a = run_schedule(config, &mut fmu, |_| {}).unwrap().summary;
    let b = run_schedule(config, &mut emb, |_| {}).unwrap().summary;
    assert!(a.error.is_none() && b.error.is_none());
    assert_eq!(a.theta_true, b.theta_true);
    assert_eq!(a.plant_parameters, b.plant_parameters);
    let rows = |s: &pilc::run_folder::Summary| -> Vec<_> {
        s.methods.values().flat_map(|m| m.trials.clone()).collect()
    };
    let (a, b) = (rows(&a), rows(&b));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        // Same plant code, same inputs, same arithmetic: 1e-12 relative leaves room for
        // nothing but rounding.
        let rel = ((x.rms_m - y.rms_m) / y.rms_m).abs();
        assert!(
            rel <= 1e-12,
            "trial {} {:?}: rms {} vs {}",
            x.trial,
            x.method,
            x.rms_m,
            y.rms_m
        );
    }
}

#[test]
fn fmu_and_embedded_plant_give_the_same_case1() {
    let mut c = Config::case(1).unwrap();
    c.set_total_trials(7);
    compare(&c);
}

#[test]
fn plant_parameters_reach_the_fmu() {
    let mut c = Config::case(2).unwrap();
    c.plant.friction_model = Some(FrictionName::Approx);
    c.plant.t_c = Some(2.0);
    c.methods = vec![Method::PropPilc];
    c.set_total_trials(3);
    compare(&c);
    let mut fmu = FmuPlant::load(&packaged_fmu(), &c.plant, c.trial_length).unwrap();
    let th = truth::theta_true(&fmu.parameters().unwrap()).unwrap();
    assert!(
        (th[2] - 2.0 / 0.715).abs() < 1e-12,
        "T_c/K_T read back {}",
        th[2]
    );
}

/// The experiment preset with its current noise: the FMU and the embedded model run the same
/// trials (same seed, same draws: the noise is the model crate's), and the preset reaches both.
#[test]
fn fmu_and_embedded_plant_give_the_same_experiment_run() {
    let mut c = Config::case(1).unwrap();
    c.plant.preset = Some(PlantPreset::Experiment);
    c.set_total_trials(4);
    compare(&c);
    let mut fmu = FmuPlant::load(&packaged_fmu(), &c.plant, c.trial_length).unwrap();
    let p = fmu.parameters().unwrap();
    assert_eq!(
        (p["f_res"], p["noise_std"], p["q_enc"]),
        (150.0, 0.02, 10e-9)
    );
}

/// The trial input: every trial restarts the plant, yet with `noise_stream` = trial - 1 each
/// draws its own noise. Trial 2's noise differs from trial 1's, trial 1 again repeats itself
/// bitwise, and the FMU (fmu-state reset: the input is set after the restore) and the embedded
/// model agree sample by sample (1e-12 m: same code, same draws).
#[test]
fn each_trial_draws_its_own_noise() {
    let mut c = Config::case(1).unwrap();
    c.plant.preset = Some(PlantPreset::Experiment);
    let design = pilc::design::Design::new(&c.nominal, &c.design).unwrap();
    let sig = pilc::reference::Reference::builtin(1)
        .unwrap()
        .sample(c.design.ts, c.n_samples())
        .unwrap();
    let f = vec![0.0; sig.r.len()];
    let mut fmu = FmuPlant::load(&packaged_fmu(), &c.plant, c.trial_length).unwrap();
    let mut emb = EmbeddedPlant::new(&c.plant).unwrap();
    let run = |plant: &mut dyn Plant, trial: usize| {
        plant.set_trial(trial);
        pilc::closed_loop::run_closed_loop(plant, &design, &sig.r, f.clone(), 0.05)
            .unwrap()
            .e
    };
    let (f1, f2, f1_again) = (run(&mut fmu, 1), run(&mut fmu, 2), run(&mut fmu, 1));
    let (e1, e2) = (run(&mut emb, 1), run(&mut emb, 2));
    assert_eq!(f1, f1_again, "a trial's noise is reproducible");
    let moved = f1.iter().zip(&f2).filter(|(a, b)| a != b).count();
    assert!(
        moved > f1.len() / 2,
        "trial 2 has other noise: {moved} samples differ"
    );
    for (a, b) in f1.iter().zip(&e1).chain(f2.iter().zip(&e2)) {
        assert!((a - b).abs() <= 1e-12, "{a} vs {b}");
    }
}
