//! `pilc identify` (the paper's Section 2) on BallScrewStage, whose parameters are known: the
//! identification goals against the Dahl truth, the same numbers through the packaged FMU, another
//! friction law, and what a failure keeps. FMU tests need `cargo xtask fmu` and
//! `cargo xtask fixtures` first (scripts/test.sh does both).

use std::collections::BTreeMap;
use std::sync::atomic::AtomicBool;

use pilc::config::{Config, IdentifySettings};
use pilc::identify::{identify, longest_experiment, IdentifyRun};
use pilc::plant::{EmbeddedPlant, FmuPlant, FrictionName, Plant};
use pilc::run_folder::StopReason;

use crate::common;

/// The truth of the default stage (docs/protocol.md section 4).
const M: f64 = 0.015 / (1.91e-3 * 0.715);
const C: f64 = 0.1 / (1.91e-3 * 0.715);
const COULOMB: f64 = 3.2 / 0.715;
const X_REGION: f64 = 10e-6;

fn run(plant: &mut dyn Plant, config: &Config) -> IdentifyRun {
    identify(
        plant,
        config,
        &IdentifySettings::default(),
        &AtomicBool::new(false),
        |_| {},
    )
    .unwrap()
}

fn rel(got: Option<f64>, want: f64) -> f64 {
    (got.expect("identified") - want) / want
}

/// The identification goals on the Dahl truth: m, c and T_c/K_T within 2 %, region 1 within 10 %.
/// The simulation has no noise, the plant is linear between reversals with constant friction
/// on the FRF ramp, and the fitted model is its exact ZOH discretisation, so the estimates are
/// in fact far closer: m, c and T_c/K_T within 1e-6 (what is left is the RK4 integrator and
/// the period-to-period transient), region 1 within 0.5 % (the travel per sample at 10 um/s
/// is 10 nm, 0.1 % of it, and the crossing is interpolated). Both bounds are asserted.
#[test]
fn dahl_truth_within_the_goals() {
    let config = Config::case(1).unwrap();
    let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
    let out = run(&mut plant, &config);
    let s = &out.summary;
    assert!(s.completed, "{:?}", s.error);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    for (name, got, want, goal, tight) in [
        ("m", s.m, M, 0.02, 1e-6),
        ("c", s.c, C, 0.02, 1e-6),
        ("T_c/K_T", s.coulomb, COULOMB, 0.02, 1e-6),
        ("region 1", s.x_region_m, X_REGION, 0.10, 5e-3),
    ] {
        let e = rel(got, want);
        assert!(e.abs() <= goal, "{name}: {e:+.3e} outside the goal {goal}");
        assert!(e.abs() <= tight, "{name}: {e:+.3e} above {tight}");
    }
    // The paper's x_mu = region 1 / 2 (10 um, 5 um).
    assert!((s.x_mu_m.unwrap() - 5e-6).abs() < 5e-3 * 5e-6);
    // Standard errors are reported and small against the values.
    for (v, std) in [(s.m, s.m_std), (s.c, s.c_std), (s.coulomb, s.coulomb_std)] {
        let (v, std) = (v.unwrap(), std.unwrap());
        assert!(
            std.is_finite() && std >= 0.0 && std < 1e-3 * v,
            "{v} +- {std}"
        );
    }
    // The excitation never reversed the motion at its first amplitude.
    assert_eq!(s.frf.as_ref().unwrap().attempts, 1);
    // Every reversal was found and its width measured.
    let f = s.friction.as_ref().unwrap();
    assert_eq!(f.reversals.len(), 3);
    assert!(f.offset_a.abs() < 1e-6 * COULOMB, "offset {}", f.offset_a);
}

/// Another friction law (the paper's approximation made passive): the width is model-free,
/// from the measured curve, so it follows the law. Its friction is linear from -T_c to +T_c
/// over the plant's x_mu = 5 um, so 95 % is reached after 0.975 x_mu. Tolerance 1 %: the
/// travel per sample is 0.2 % of the width.
#[test]
fn the_width_follows_the_friction_law() {
    let mut config = Config::case(1).unwrap();
    config.plant.friction_model = Some(FrictionName::Approx);
    let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
    let s = run(&mut plant, &config).summary;
    assert!(s.completed, "{:?}", s.error);
    let e = rel(s.x_region_m, 0.975 * 5e-6);
    assert!(e.abs() < 0.01, "approx width off by {e:+.4}");
    assert!(rel(s.coulomb, COULOMB).abs() < 1e-6);
}

/// Through the packaged FMU (and the fmi crate) the identification gives the embedded
/// model's numbers: same model code, same inputs, so equal to rounding (1e-12 relative).
#[test]
fn the_fmu_gives_the_embedded_numbers() {
    let config = Config::case(1).unwrap();
    let stop = longest_experiment(&IdentifySettings::default(), config.design.ts);
    let mut fmu = FmuPlant::load(&common::packaged_fmu(), &config.plant, stop).unwrap();
    let mut emb = EmbeddedPlant::new(&config.plant).unwrap();
    let a = run(&mut fmu, &config).summary;
    let b = run(&mut emb, &config).summary;
    assert!(a.completed, "{:?}", a.error);
    for (x, y) in [
        (a.m, b.m),
        (a.c, b.c),
        (a.coulomb, b.coulomb),
        (a.x_region_m, b.x_region_m),
    ] {
        let (x, y) = (x.unwrap(), y.unwrap());
        assert!(((x - y) / y).abs() <= 1e-12, "{x} vs {y}");
    }
    assert!(a.plant.fmu.is_some());
}

/// A prior model far from the plant (1000 times its inertia and viscosity, so 1000 times the
/// gain it needs) makes the FRF controller unstable: the identification
/// stops with the divergence, keeps the samples measured, and identifies nothing.
#[test]
fn a_diverging_plant_stops_with_the_reason_and_keeps_the_samples() {
    let mut config = Config::case(1).unwrap();
    config.nominal.j *= 1e3;
    config.nominal.d *= 1e3;
    let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
    let out = run(&mut plant, &config);
    let s = &out.summary;
    assert!(!s.completed);
    assert_eq!(s.stopped, Some(StopReason::Error));
    let e = s.error.as_deref().unwrap();
    assert!(e.contains("divergence bound"), "{e}");
    let rec = out
        .frf_record
        .as_ref()
        .expect("the samples measured are kept");
    assert!(rec.len() > 1);
    let last = *rec.e.last().unwrap();
    assert!(
        last.abs() > config.divergence_bound,
        "the last sample is the one that diverged"
    );
    assert!(s.m.is_none() && s.frf.is_none() && out.friction_record.is_none());
}

/// An FMU error in the middle of the friction test (FaultyStage: fmi2Error at t = 20 s of the
/// first experiment that gets there; the FRF experiment lasts 10 s): m and c are kept, with the
/// friction samples up to the fault, and the error names the call and the time.
#[test]
fn an_fmu_error_in_the_friction_test_keeps_the_rigid_model() {
    let mut config = Config::case(1).unwrap();
    config.plant.fmu_parameters = BTreeMap::from([
        ("fault_kind".to_string(), 1.0),
        ("fault_time".to_string(), 20.0),
        ("fault_run".to_string(), 1.0),
    ]);
    let fixture = common::artefact(
        "BALLSCREW_FAULTY_FMU",
        "fmu/fixtures/FaultyStage.fmu",
        "run `cargo xtask fixtures` first",
    );
    let stop = longest_experiment(&IdentifySettings::default(), config.design.ts);
    let mut plant = FmuPlant::load(&fixture, &config.plant, stop).unwrap();
    let out = run(&mut plant, &config);
    let s = &out.summary;
    assert!(!s.completed);
    let e = s.error.as_deref().unwrap();
    assert!(
        e.contains("fmi2DoStep from t = 20.000000 s returned fmi2Error"),
        "{e}"
    );
    assert!(rel(s.m, M).abs() < 1e-6 && rel(s.c, C).abs() < 1e-6);
    assert!(s.coulomb.is_none() && s.friction.is_none());
    let rec = out
        .friction_record
        .as_ref()
        .expect("the friction samples are kept");
    assert!(
        (*rec.t.last().unwrap() - 20.0).abs() < 1e-9,
        "{}",
        rec.t.last().unwrap()
    );
}

/// A stop request (Ctrl-C) ends the identification at the next sample with what it has.
#[test]
fn an_interrupt_stops_at_the_next_sample() {
    let config = Config::case(1).unwrap();
    let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
    let out = identify(
        &mut plant,
        &config,
        &IdentifySettings::default(),
        &AtomicBool::new(true),
        |_| {},
    )
    .unwrap();
    assert_eq!(out.summary.stopped, Some(StopReason::Interrupted));
    assert!(out
        .summary
        .error
        .as_deref()
        .unwrap()
        .contains("interrupted"));
    assert!(out.frf_record.is_some());
}

/// The experiment preset (docs/protocol.md section 1a): `pilc identify` finds its 150 Hz
/// drive-train mode within 2 % (the goal for the resonance; the lines are 17 % apart,
/// so it is the fit of the mode, not the nearest line, that gets there), and eq. (12) of the
/// learning design, evaluated on the response it measured, passes 1 near the mode, with the
/// warning. The ideal stage, through the same code, has no mode (`dahl_truth_within_the_goals`
/// asserts no warning at all).
#[test]
fn the_experiment_presets_mode_and_measured_convergence() {
    let config: Config =
        toml::from_str("[plant]\npreset = \"experiment\"\n[identify.frf]\nfit_max_hz = 60.0\n")
            .unwrap();
    config.validate().unwrap();
    let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
    let out = identify(
        &mut plant,
        &config,
        &config.identify.clone(),
        &AtomicBool::new(false),
        |_| {},
    )
    .unwrap();
    let s = &out.summary;
    let mode = s.resonance.as_ref().expect("a mode");
    assert!((mode.frequency_hz / 150.0 - 1.0).abs() <= 0.02, "{mode:?}");
    let m = s.convergence_measured.as_ref().expect("eq. (12) measured");
    assert!(
        m.max_gain >= 1.0 && (100.0..150.0).contains(&m.max_gain_freq_hz),
        "{m:?}"
    );
    assert!(
        s.warnings
            .iter()
            .any(|w| w.starts_with("eq. (12) on the frequency response")),
        "{:?}",
        s.warnings
    );
}
