//! The sweep engine through the packaged FMU: a worker's reused instance gives, bitwise, what a
//! fresh run gives; the table does not depend on the number of threads; a failing run is a row
//! with its error; an interrupted sweep resumes without redoing a finished run.

use crate::common;

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

use pilc::config::Config;
use pilc::plant::{FmuLog, FmuPlant};
use pilc::run_folder::Summary;
use pilc::schedule::run_schedule;
use pilc::sweep::{results, Runner, Sweep, SweepPlant, SweepSpec};

/// A spec on Case 1 cut to 6 trials (the reference change at 6 stays in), in `dir`.
fn spec(dir: &Path, vary: &str) -> SweepSpec {
    let mut base = Config::case(1).unwrap();
    base.set_total_trials(6);
    std::fs::write(dir.join("base.toml"), base.to_toml()).unwrap();
    let path = dir.join("spec.toml");
    std::fs::write(
        &path,
        format!("config = \"base.toml\"\nreport_trials = [5, 6]\n[vary]\n{vary}"),
    )
    .unwrap();
    SweepSpec::from_file(&path).unwrap()
}

fn fmu_plants(sweep: &Sweep) -> SweepPlant {
    SweepPlant::fmu(&common::packaged_fmu(), &sweep.base.plant, FmuLog::Problems).unwrap()
}

/// `runner` wrapped: it counts the runs and keeps each summary's trials as JSON (shortest
/// round-trip numbers: equal strings are equal bits).
struct Recording<'a, R> {
    inner: &'a R,
    runs: AtomicUsize,
    trials: Mutex<BTreeMap<String, String>>,
}

impl<'a, R: Runner> Recording<'a, R> {
    fn new(inner: &'a R) -> Self {
        Self {
            inner,
            runs: AtomicUsize::new(0),
            trials: Mutex::new(BTreeMap::new()),
        }
    }
}

fn trials_json(s: &Summary) -> String {
    serde_json::to_string(&(&s.methods, &s.plant_parameters, &s.theta_true, &s.plant.fmu)).unwrap()
}

impl<R: Runner> Runner for Recording<'_, R> {
    type Worker = R::Worker;
    fn worker(&self) -> R::Worker {
        self.inner.worker()
    }
    type Error = R::Error;
    fn run(&self, worker: &mut R::Worker, config: &Config) -> Result<Summary, R::Error> {
        self.runs.fetch_add(1, Ordering::SeqCst);
        let s = self.inner.run(worker, config)?;
        let mut t = self.trials.lock().unwrap();
        t.insert(config.name.clone(), trials_json(&s));
        Ok(s)
    }
}

fn execute_on<R: Runner>(
    threads: usize,
    sweep: &Sweep,
    dir: &Path,
    runner: &R,
    stop: &AtomicBool,
    progress: &(dyn Fn(usize, usize) + Sync),
    resume: bool,
) -> pilc::sweep::SweepRecord {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| sweep.execute(dir, None, resume, runner, stop, progress))
        .unwrap()
}

fn execute(threads: usize, sweep: &Sweep, dir: &Path, runner: &impl Runner) {
    let rec = execute_on(
        threads,
        sweep,
        dir,
        runner,
        &AtomicBool::new(false),
        &|_, _| {},
        false,
    );
    assert!(rec.complete);
}

#[test]
fn reused_instances_give_bitwise_what_fresh_runs_give() {
    let d = tempfile::tempdir().unwrap();
    // On one thread: runs 0 -> 1 keep the plant's settings (only the nominal model changes),
    // 1 -> 2 change x_region, 3 -> 4 T_c (fmi2Reset, parameters, initialisation again).
    let spec = spec(
        d.path(),
        "T_c = [2.4, 4.8]\nx_region = [5e-6, 1.5e-5]\n\"nominal.J\" = [0.0155, 0.017]\n",
    );
    let sweep = Sweep::new(&spec).unwrap();
    let plants = fmu_plants(&sweep);
    let recording = Recording::new(&plants);
    execute(1, &sweep, &d.path().join("s"), &recording);
    let swept = recording.trials.into_inner().unwrap();
    assert_eq!(swept.len(), 8);
    assert_eq!(
        sweep.varied,
        ["T_c", "x_region", "nominal.J"],
        "in the spec's order"
    );
    for p in &sweep.runs[..5] {
        let config = sweep.config_of(p).unwrap();
        let mut fresh =
            FmuPlant::load(&common::packaged_fmu(), &config.plant, config.trial_length).unwrap();
        let s = run_schedule(&config, &mut fresh, |_| {}).unwrap().summary;
        assert!(s.completed, "{:?}", s.error);
        assert_eq!(swept[&config.name], trials_json(&s), "run {}", p.index);
        let rows = results::rows_of(p, &sweep.methods, &sweep.report_trials, &s);
        let file = d.path().join(format!("s/runs/run-{:06}.csv", p.index));
        assert_eq!(
            std::fs::read(file).unwrap(),
            results::csv_records(&rows),
            "run {}",
            p.index
        );
    }
    // The plant's parameters really are each run's.
    let table = std::fs::read_to_string(d.path().join("s/results.csv")).unwrap();
    let rms: Vec<&str> = table
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(6).unwrap())
        .collect();
    assert_ne!(rms[0], rms[3 * 2], "x_region changed the result");
    assert_ne!(rms[0], rms[3 * 4], "T_c changed the result");
}

#[test]
fn the_table_does_not_depend_on_the_number_of_threads() {
    let d = tempfile::tempdir().unwrap();
    let spec = spec(d.path(), "T_c = [1.6, 3.2, 6.4]\nx_region = [5e-6, 2e-5]\n");
    let sweep = Sweep::new(&spec).unwrap();
    let plants = fmu_plants(&sweep);
    let tables: Vec<Vec<u8>> = [1, 2, 3]
        .iter()
        .map(|&n| {
            let dir = d.path().join(format!("t{n}"));
            execute(n, &sweep, &dir, &plants);
            std::fs::read(dir.join("results.csv")).unwrap()
        })
        .collect();
    assert_eq!(
        String::from_utf8_lossy(&tables[0]).lines().count(),
        1 + 6 * 3,
        "a header and a row per run and method"
    );
    assert_eq!(tables[0], tables[1], "1 and 2 threads");
    assert_eq!(tables[0], tables[2], "1 and 3 threads");
}

#[test]
fn a_failing_run_is_a_row_with_its_error_and_the_sweep_goes_on() {
    let d = tempfile::tempdir().unwrap();
    // T_c < 0: the FMU refuses the parameter; the next run on the same worker still gives
    // what a fresh plant gives.
    let spec = spec(d.path(), "T_c = [3.2, -1.0, 3.2]\n");
    let sweep = Sweep::new(&spec).unwrap();
    let plants = fmu_plants(&sweep);
    execute(1, &sweep, &d.path().join("s"), &plants);
    let table = std::fs::read_to_string(d.path().join("s/results.csv")).unwrap();
    let mut rows = csv::Reader::from_reader(table.as_bytes());
    let header = rows.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let rows: Vec<csv::StringRecord> = rows.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 9);
    for (k, r) in rows.iter().enumerate() {
        let run = k / 3;
        if run == 1 {
            assert_eq!(&r[col("status")], "error", "{r:?}");
            assert!(
                r[col("error")].contains("T_c"),
                "the error names T_c: {r:?}"
            );
            assert_eq!(&r[col("rms_m_5")], "");
        } else {
            assert_eq!(&r[col("status")], "ok", "{r:?}");
            assert_eq!(&r[col("error")], "");
        }
    }
    for c in ["rms_m_5", "max_m_6", "theta_1", "claim_1"] {
        assert_eq!(rows[0][col(c)], rows[6][col(c)], "run 2 = run 0: {c}");
    }
}

#[test]
fn an_interrupted_sweep_resumes_without_redoing_finished_runs() {
    let d = tempfile::tempdir().unwrap();
    let spec = spec(d.path(), "T_c = [1.6, 2.4, 3.2, 4.0, 4.8, 6.4]\n");
    let sweep = Sweep::new(&spec).unwrap();
    let plants = fmu_plants(&sweep);
    let whole = d.path().join("whole");
    execute(2, &sweep, &whole, &plants);

    let dir = d.path().join("cut");
    let stop = AtomicBool::new(false);
    let first = Recording::new(&plants);
    let rec = execute_on(
        2,
        &sweep,
        &dir,
        &first,
        &stop,
        &|done, _| {
            if done >= 2 {
                stop.store(true, Ordering::SeqCst);
            }
        },
        false,
    );
    assert!(!rec.complete);
    let finished = rec.finished;
    assert!((2..6).contains(&finished), "{finished} runs finished");
    let partial = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    assert_eq!(partial.lines().count(), 1 + 3 * finished);

    let again = Recording::new(&plants);
    let rec = execute_on(
        2,
        &sweep,
        &dir,
        &again,
        &AtomicBool::new(false),
        &|_, _| {},
        true,
    );
    assert!(rec.complete);
    assert_eq!(
        again.runs.load(Ordering::SeqCst),
        6 - finished,
        "only the missing runs"
    );
    let (before, after) = (first.trials.lock().unwrap(), again.trials.lock().unwrap());
    for name in before.keys() {
        assert!(!after.contains_key(name), "{name} ran twice");
    }
    assert_eq!(
        std::fs::read(dir.join("results.csv")).unwrap(),
        std::fs::read(whole.join("results.csv")).unwrap()
    );
    // Resuming needs the same sweep.
    let other = Sweep::new(&spec_with(d.path(), "T_c = [1.6, 2.4]\n")).unwrap();
    let e = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| {
            other.execute(
                &dir,
                None,
                true,
                &plants,
                &AtomicBool::new(false),
                &|_, _| {},
            )
        })
        .expect_err("refused");
    assert!(e.to_string().contains("another sweep"), "{e}");
}

fn spec_with(dir: &Path, vary: &str) -> SweepSpec {
    let sub = dir.join("other");
    std::fs::create_dir_all(&sub).unwrap();
    spec(&sub, vary)
}

#[test]
fn the_robustness_example_is_the_studys_grid() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/robustness.toml");
    let sweep = Sweep::new(&SweepSpec::from_file(&path).unwrap()).unwrap();
    assert_eq!(sweep.varied, ["T_c", "x_region"]);
    assert_eq!(sweep.runs.len(), 24);
    assert_eq!(sweep.methods.len(), 3);
    assert_eq!(sweep.report_trials, [5, 6, 10]);
    let nominal = ballscrew_model::Params::default();
    let column = |k: usize| -> Vec<f64> {
        let mut v: Vec<f64> = sweep.runs.iter().map(|r| r.values[k].1).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let (t_c, x_region) = (column(0), column(1));
    assert_eq!(t_c.len(), 6);
    assert_eq!(t_c[0], 0.5 * nominal.t_c, "from 0.5x");
    assert_eq!(t_c[5], 2.0 * nominal.t_c, "to 2x");
    assert!(
        t_c.contains(&nominal.t_c),
        "the nominal plant is one of the points"
    );
    assert_eq!(x_region, [5e-6, 10e-6, 15e-6, 20e-6]);
    assert_eq!(sweep.base.x_mu, 5e-6, "the learner's nominal x_mu");
}
