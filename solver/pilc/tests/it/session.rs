//! A learning session on disk continues exactly where `pilc run` would: a machine that reads
//! only the session's files (`controller.json`, `trial<jj>/<method>.csv`) and writes only its
//! measured files, with `Session::step` between trials, gives the rows of `run_schedule` on
//! the same plant bit for bit. Also: the plan (`--reference`, past the schedule's end), and the
//! state left unchanged by a step that is not committed.

use std::path::{Path, PathBuf};

use pilc::config::{Config, Method};
use pilc::plant::{EmbeddedPlant, Plant};
use pilc::run_folder::{RunFolder, Staging, TrialRecord};
use pilc::schedule::run_schedule;
use pilc::session::{feedforward_rel, ControllerFile, Session, StepRequest, CONTROLLER_FILE};

/// The machine: runs one trial of `method` from the session's files on `plant` and writes
/// `t_s,x_m,i_A` to `out` (shortest round-trip numbers).
fn machine(dir: &Path, trial: usize, method: Method, plant: &mut dyn Plant, out: &Path) {
    let c: ControllerFile =
        serde_json::from_str(&std::fs::read_to_string(dir.join(CONTROLLER_FILE)).unwrap()).unwrap();
    let text = std::fs::read_to_string(dir.join(feedforward_rel(trial, method))).unwrap();
    let rows: Vec<[f64; 3]> = text
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect();
    plant.reset().unwrap();
    let (mut s0, mut s1) = (0.0, 0.0);
    let mut csv = String::from("t_s,x_m,i_A\n");
    let mut buf = zmij::Buffer::new();
    for (k, [t, r, f]) in rows.iter().enumerate() {
        let x = plant.outputs().unwrap().x;
        let e = r - x;
        // Direct form II transposed of num/den.
        let u = c.num[0] * e + s0;
        s0 = s1 + c.num[1] * e - c.den[1] * u;
        s1 = c.num[2] * e - c.den[2] * u;
        let i = u + f;
        for (col, v) in [*t, x, i].into_iter().enumerate() {
            csv += if col > 0 { "," } else { "" };
            csv += buf.format(v);
        }
        csv.push('\n');
        if k + 1 < rows.len() {
            plant.step(*t, c.ts_s, i).unwrap();
        }
    }
    std::fs::write(out, csv).unwrap();
}

fn init(config: &Config, dest: &Path) {
    let staging = Staging::begin(dest, false).unwrap();
    Session::init(config.clone(), staging.dir()).unwrap();
    staging.commit().unwrap();
}

/// One machine trial of every method, then a committed step.
fn trial_and_step(dir: &Path, plant: &mut dyn Plant, reference: Option<&str>) -> Vec<TrialRecord> {
    let session = Session::open(dir).unwrap();
    let j = session.state.next_trial;
    let measured: Vec<(Method, PathBuf)> = session
        .state
        .config
        .methods
        .iter()
        .map(|&m| {
            let out = dir.join(format!("measured-{j:02}-{}.csv", m.name()));
            machine(dir, j, m, plant, &out);
            (m, out)
        })
        .collect();
    let staging = Staging::begin_update(dir).unwrap();
    let outcome = session
        .step(
            &StepRequest {
                measured,
                reference: reference.map(str::to_string),
            },
            staging.dir(),
        )
        .unwrap();
    staging.commit().unwrap();
    assert_eq!(outcome.next_trial, j + 1);
    outcome.records
}

fn bits(v: &Option<Vec<f64>>) -> Option<Vec<u64>> {
    v.as_ref().map(|v| v.iter().map(|x| x.to_bits()).collect())
}

fn assert_same(a: &TrialRecord, b: &TrialRecord) {
    let what = format!("trial {} {}", a.trial, a.method.name());
    assert_eq!(
        (a.trial, a.method, &a.reference),
        (b.trial, b.method, &b.reference),
        "{what}"
    );
    assert_eq!(a.rms_m.to_bits(), b.rms_m.to_bits(), "{what} rms");
    assert_eq!(a.max_m.to_bits(), b.max_m.to_bits(), "{what} max");
    assert_eq!(
        bits(&a.theta_applied),
        bits(&b.theta_applied),
        "{what} theta applied"
    );
    assert_eq!(
        bits(&a.theta_next),
        bits(&b.theta_next),
        "{what} theta next"
    );
    assert_eq!(a.warnings, b.warnings, "{what} warnings");
}

#[test]
fn a_session_reproduces_pilc_run_bit_for_bit() {
    let config = Config::case(1).unwrap();
    let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
    let run = run_schedule(&config, &mut plant, |_| {}).unwrap().summary;

    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("session");
    init(&config, &dir);
    for _ in 0..config.total_trials() {
        trial_and_step(&dir, &mut plant, None);
    }
    let folder = RunFolder::open(&dir).unwrap();
    let mut n = 0;
    for &m in &config.methods {
        let (got, want) = (folder.summary.trials(m), run.trials(m));
        assert_eq!(got.len(), want.len());
        for (a, b) in got.iter().zip(want) {
            assert_same(a, b);
            n += 1;
        }
        // The run-folder CSVs hold the measured signals; the friction torque is unknown.
        let s = folder.load_series(m, 10).unwrap().unwrap();
        assert_eq!(s.len(), 3001);
        assert!(s.t_f.iter().all(|v| v.is_nan()));
    }
    assert_eq!(n, 30);
    // The session's summary is a complete run of the ten trials, on the machine.
    assert!(folder.summary.completed);
    assert_eq!(folder.summary.settings.total_trials(), 10);
    assert_eq!(folder.summary.theta_true, None);
    // theta.json names every parameter with its unit and holds the last estimate.
    let theta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("theta.json")).unwrap()).unwrap();
    let last = run.trials(Method::PropPilc).last().unwrap();
    let named = theta["methods"]["prop-pilc"].as_array().unwrap();
    assert_eq!(named.len(), 3);
    for (k, p) in named.iter().enumerate() {
        assert_eq!(p["name"], ["J/(R K_T)", "D/(R K_T)", "T_c/K_T"][k]);
        assert_eq!(p["unit"], ["A s^2/m", "A s/m", "A"][k]);
        assert_eq!(
            p["value"].as_f64().unwrap().to_bits(),
            last.theta_next.as_ref().unwrap()[k].to_bits()
        );
    }
    assert_eq!(theta["learned_from_trial"], 10);
    assert_eq!(theta["x_mu"]["unit"], "m");
}

/// The four methods of the field through a session: the time-domain methods' learned signals
/// and hybrid P-ILC's residual (with the reference it belongs to) round-trip through the
/// session's files bit for bit, across the change of reference at trial 4.
#[test]
fn a_session_of_the_field_methods_reproduces_pilc_run_bit_for_bit() {
    let mut config = Config::case(1).unwrap();
    config.methods = vec![
        Method::NoIlc,
        Method::GradientIlc,
        Method::ConstrainedIlc,
        Method::HybridPilc,
    ];
    config.schedule[0].trials = 3;
    config.schedule[1].trials = 2;
    let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
    let run = run_schedule(&config, &mut plant, |_| {}).unwrap().summary;

    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("session");
    init(&config, &dir);
    for _ in 0..config.total_trials() {
        trial_and_step(&dir, &mut plant, None);
    }
    let folder = RunFolder::open(&dir).unwrap();
    for &m in &config.methods {
        let (got, want) = (folder.summary.trials(m), run.trials(m));
        assert_eq!(got.len(), 5, "{}", m.name());
        for (a, b) in got.iter().zip(want) {
            assert_same(a, b);
        }
    }
    // The residual learned on ref2 is in the session, beside theta.
    let session = Session::open(&dir).unwrap();
    let residual = &session.state.residuals[&Method::HybridPilc];
    assert_eq!(residual.reference, "ref2");
    assert_eq!(residual.f.len(), 3001);
    assert!(residual.f.iter().any(|v| *v != 0.0));
}

#[test]
fn the_plan_changes_with_reference_and_goes_on_past_the_schedule() {
    let mut config = Config::case(1).unwrap();
    config.methods = vec![Method::PropPilc];
    config.set_total_trials(2);
    let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("s");
    init(&config, &dir);
    trial_and_step(&dir, &mut plant, Some("ref3"));
    let s = Session::open(&dir).unwrap();
    assert_eq!(s.config().reference_of_trial(2).unwrap().0, "ref3");
    // Trial 2 is the schedule's last; the session plans trial 3 on its last reference.
    let rows = trial_and_step(&dir, &mut plant, None);
    assert_eq!(rows[0].reference, "ref3");
    let s = Session::open(&dir).unwrap();
    assert_eq!(s.state.next_trial, 3);
    assert_eq!(s.config().reference_of_trial(3).unwrap().0, "ref3");
    let rows = trial_and_step(&dir, &mut plant, None);
    assert_eq!((rows[0].trial, rows[0].reference.as_str()), (3, "ref3"));
    let folder = RunFolder::open(&dir).unwrap();
    let refs: Vec<&str> = folder
        .summary
        .trials(Method::PropPilc)
        .iter()
        .map(|r| r.reference.as_str())
        .collect();
    assert_eq!(refs, ["ref1", "ref3", "ref3"]);
    assert_eq!(folder.summary.settings.total_trials(), 3);
}

#[test]
fn a_step_that_is_not_committed_changes_nothing() {
    let mut config = Config::case(1).unwrap();
    config.methods = vec![Method::SIlc, Method::PropPilc];
    let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("s");
    init(&config, &dir);
    trial_and_step(&dir, &mut plant, None);
    let before = snapshot(&dir);
    let session = Session::open(&dir).unwrap();
    let measured = [Method::SIlc, Method::PropPilc].map(|m| {
        let out = tmp.path().join(format!("{}.csv", m.name()));
        machine(&dir, 2, m, &mut plant, &out);
        (m, out)
    });
    let staging = Staging::begin_update(&dir).unwrap();
    session
        .step(
            &StepRequest {
                measured: measured.to_vec(),
                reference: None,
            },
            staging.dir(),
        )
        .unwrap();
    drop(staging); // interrupted before the swap
    assert_eq!(snapshot(&dir), before);
    let leftovers: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    // The same files then learn as trial 2.
    let staging = Staging::begin_update(&dir).unwrap();
    Session::open(&dir)
        .unwrap()
        .step(
            &StepRequest {
                measured: measured.to_vec(),
                reference: None,
            },
            staging.dir(),
        )
        .unwrap();
    staging.commit().unwrap();
    assert_eq!(Session::open(&dir).unwrap().state.next_trial, 3);
}

/// Every file under `dir` with its bytes.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push((
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                ));
            }
        }
    }
    out.sort();
    out
}
