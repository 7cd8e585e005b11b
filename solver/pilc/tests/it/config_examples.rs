//! The ready cases in examples/ are the docs/protocol.md defaults, and the custom example is valid.

use std::path::PathBuf;

use pilc::config::Config;

fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}

#[test]
fn case_files_equal_the_built_in_cases() {
    for n in 1..=3 {
        let file = Config::from_file(&example(&format!("case{n}.toml"))).unwrap();
        assert_eq!(file, Config::case(n).unwrap(), "examples/case{n}.toml");
    }
}

#[test]
fn custom_example_parses_and_samples_its_references() {
    let c = Config::from_file(&example("custom.toml")).unwrap();
    assert_eq!(c.total_trials(), 15);
    assert_eq!(c.design.n_q, 12);
    for p in &c.schedule {
        let r = c.reference(&p.reference).unwrap();
        let sig = r.sample(c.design.ts, c.n_samples()).unwrap();
        assert_eq!(sig.r.len(), c.n_samples() + 1, "{}", p.reference);
    }
}

/// examples/experiment.toml is Case 1 with only the plant preset changed (and the rigid fit of
/// `pilc identify` kept below the mode).
#[test]
fn experiment_example_is_case1_on_the_preset() {
    let mut c = Config::from_file(&example("experiment.toml")).unwrap();
    assert_eq!(c.plant.preset, Some(pilc::plant::PlantPreset::Experiment));
    c.plant.preset = None;
    assert_eq!(c.identify.frf.fit_max_hz, Some(60.0));
    c.identify = Default::default();
    c.name = Config::case(1).unwrap().name;
    assert_eq!(c, Config::case(1).unwrap());
}

#[test]
fn unknown_fields_and_references_are_errors() {
    let e = pilc::error::chain(&Config::from_toml("n_qq = 3").unwrap_err());
    assert!(e.contains("n_qq"), "{e}");
    let e = Config::from_toml("[[schedule]]\nreference = \"nope\"\ntrials = 2")
        .unwrap_err()
        .to_string();
    assert!(e.contains("nope"), "{e}");
}

/// examples/references.toml shows each reference kind; each samples to a trial that starts at
/// rest, and the cosines and min-jerk forms meet their definitions at a few points.
#[test]
fn references_example_covers_every_kind() {
    use pilc::reference::Reference;
    let c = Config::from_file(&example("references.toml")).unwrap();
    let kinds: Vec<&str> = c
        .references
        .values()
        .map(|r| match r {
            Reference::Cosines { .. } => "cosines",
            Reference::MinJerk { .. } => "min-jerk",
            Reference::Csv { .. } => "csv",
        })
        .collect();
    for k in ["cosines", "min-jerk", "csv"] {
        assert!(
            kinds.contains(&k),
            "{k} missing from examples/references.toml"
        );
    }
    let tones = c
        .reference("two-tones")
        .unwrap()
        .sample(1e-3, 3000)
        .unwrap();
    let t: f64 = 0.25;
    let pi2 = 2.0 * std::f64::consts::PI;
    let want = 2e-3 * (1.0 - (pi2 * t).cos()) + 0.5e-3 * (1.0 - (2.0 * pi2 * t).cos());
    assert!(
        (tones.r[250] - want).abs() < 1e-15,
        "{} vs {want}",
        tones.r[250]
    );
    let strokes = c.reference("strokes").unwrap().sample(1e-3, 3000).unwrap();
    assert!((strokes.r[600] - 3e-3).abs() < 1e-15 && strokes.r_dot[600].abs() < 1e-12);
    for name in ["two-tones", "strokes", "measured"] {
        let s = c.reference(name).unwrap().sample(1e-3, 3000).unwrap();
        assert!(s.r[0].abs() < 1e-12, "{name} starts at rest");
    }
}

#[test]
fn long_example_is_a_million_samples() {
    let c = Config::from_file(&example("long.toml")).unwrap();
    assert_eq!(c.n_samples(), 1_000_000);
    assert_eq!(c.total_trials(), 2);
    assert_eq!(c.methods.len(), 3);
}
