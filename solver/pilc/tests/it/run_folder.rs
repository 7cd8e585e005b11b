//! One schema for the run folder: what `RunOutput::write` writes, `RunFolder` reads back equal
//! (every number bit for bit, since both sides use shortest round-trip text).

use pilc::config::{Config, Method};
use pilc::plant::EmbeddedPlant;
use pilc::run_folder::{RunFolder, RunFolderError, TrialSeries, SCHEMA_VERSION};
use pilc::schedule::run_schedule;

fn bits(s: &TrialSeries) -> Vec<Vec<u64>> {
    let mut cols = vec![&s.t, &s.r, &s.x, &s.e, &s.f, &s.i, &s.t_f];
    if let Some(c) = &s.compensation {
        cols.push(c);
    }
    cols.iter()
        .map(|c| c.iter().map(|v| v.to_bits()).collect())
        .collect()
}

#[test]
fn written_run_reads_back_equal() {
    let mut config = Config::case(1).unwrap();
    config.set_total_trials(6);
    config.estimator.parse_options("motion-rows").unwrap();
    let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
    let run = run_schedule(&config, &mut plant, |_| {}).unwrap();
    let d = tempfile::tempdir().unwrap();
    run.write(d.path()).unwrap();

    let back = RunFolder::open(d.path()).unwrap();
    assert_eq!(back.summary.schema_version, SCHEMA_VERSION);
    assert_eq!(back.summary, run.summary, "summary.json round trip");
    for ((method, trial), series) in &run.series {
        let read = back.load_series(*method, *trial).unwrap().unwrap();
        assert_eq!(bits(&read), bits(series), "{method:?} trial {trial}");
        assert_eq!(
            read.compensation.is_some(),
            *method == Method::PropPilc,
            "compensation only for Prop. P-ILC"
        );
    }
    assert_eq!(run.series.len(), 18);
}

#[test]
fn other_schema_versions_are_refused() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("summary.json"), r#"{"case": "case1"}"#).unwrap();
    let e = RunFolder::open(d.path()).unwrap_err();
    assert!(
        matches!(e, RunFolderError::Version { found: None, .. }),
        "{e}"
    );
    std::fs::write(d.path().join("summary.json"), r#"{"schema_version": 99}"#).unwrap();
    let e = RunFolder::open(d.path()).unwrap_err();
    assert!(e.to_string().contains("schema_version 99"), "{e}");
}
