//! A run folder is always one whole run: reused, locked, interrupted (with real signals) or cut
//! short, `pilc run` never leaves a folder mixing runs, a half-written file or a temporary one.

use std::path::{Path, PathBuf};
use std::process::{Child, Output, Stdio};
use std::time::{Duration, Instant};

use pilc::run_folder::{RunFolder, StopReason};

use crate::{assert_error, pilc, pilc_in, signal, stderr};

/// Every entry of `dir` (recursively) that a run may leave only while it runs.
pub(crate) fn leftovers(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        if name.contains(".tmp-") || name.ends_with(".lock") || name.contains(".old-") {
            out.push(p.clone());
        }
        if p.is_dir() {
            out.extend(leftovers(&p));
        }
    }
    out
}

fn trial_files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir.join("s-ilc"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    v.sort();
    v
}

const QUICK: [&str; 6] = ["run", "--plant", "embedded", "--methods", "s-ilc", "-q"];

#[test]
fn a_reused_out_is_refused_and_overwrite_replaces_it_whole() {
    let d = tempfile::tempdir().unwrap();
    let o = pilc(
        d.path(),
        &[&QUICK[..], &["--trials", "12", "--out", "c1"]].concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let again = pilc(
        d.path(),
        &[&QUICK[..], &["--trials", "3", "--out", "c1"]].concat(),
    );
    assert_error(&again, "c1 already exists");
    assert_eq!(trial_files(&d.path().join("c1")).len(), 12, "untouched");
    let o = pilc(
        d.path(),
        &[
            &QUICK[..],
            &["--trials", "3", "--out", "c1", "--overwrite", "--no-report"],
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        trial_files(&d.path().join("c1")),
        ["trial01.csv", "trial02.csv", "trial03.csv"],
        "the old trials 4-12 are gone"
    );
    assert!(
        !d.path().join("c1/report.html").exists(),
        "the old report went too"
    );
    RunFolder::open(&d.path().join("c1")).expect("consistent");
    assert_eq!(leftovers(d.path()), Vec::<PathBuf>::new());
}

#[test]
fn a_locked_out_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let lock = std::fs::File::create(d.path().join(".o.lock")).unwrap();
    lock.try_lock().unwrap();
    let o = pilc(
        d.path(),
        &[&QUICK[..], &["--trials", "1", "--out", "o"]].concat(),
    );
    assert_error(&o, "another pilc run is writing");
    assert!(!d.path().join("o").exists());
    drop(lock);
    let o = pilc(
        d.path(),
        &[&QUICK[..], &["--trials", "1", "--out", "o"]].concat(),
    );
    assert!(o.status.success(), "a released lock: {}", stderr(&o));
    assert_eq!(leftovers(d.path()), Vec::<PathBuf>::new());
}

#[test]
fn an_unwritable_out_is_found_before_the_first_trial() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("file"), "").unwrap();
    let start = Instant::now();
    let o = pilc(d.path(), &["run", "--plant", "embedded", "--out", "file/o"]);
    assert_error(&o, "file");
    assert!(
        !String::from_utf8_lossy(&o.stdout).contains("s-ilc"),
        "no trial ran: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    eprintln!("refused after {:?}", start.elapsed());
}

#[test]
fn pilc_report_refuses_a_folder_that_does_not_match_its_summary() {
    let d = tempfile::tempdir().unwrap();
    let o = pilc(
        d.path(),
        &[&QUICK[..], &["--trials", "2", "--out", "o", "--no-report"]].concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = d.path().join("o/s-ilc/trial02.csv");
    let kept = std::fs::read(&csv).unwrap();
    std::fs::remove_file(&csv).unwrap();
    assert_error(
        &pilc(d.path(), &["report", "o"]),
        "missing: s-ilc/trial02.csv",
    );
    std::fs::write(&csv, &kept).unwrap();
    std::fs::write(d.path().join("o/s-ilc/trial03.csv"), &kept).unwrap();
    assert_error(
        &pilc(d.path(), &["report", "o"]),
        "not in summary.json: s-ilc/trial03.csv",
    );
    assert!(!d.path().join("o/report.html").exists());
    std::fs::remove_file(d.path().join("o/s-ilc/trial03.csv")).unwrap();
    let o = pilc(d.path(), &["report", "o"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn contradicting_arguments_are_errors() {
    let d = tempfile::tempdir().unwrap();
    let o = pilc(
        d.path(),
        &["run", "--plant", "embedded", "--methods", "s-ilc,s-ilc"],
    );
    assert_error(&o, "methods lists s-ilc twice");
    let o = pilc(d.path(), &["run", "--plant", "embedded", "--fmu", "x.fmu"]);
    assert_error(&o, "--plant embedded and --fmu contradict");
    std::fs::write(d.path().join("c.toml"), "name = \"mine\"\n").unwrap();
    let o = pilc(d.path(), &["run", "--config", "c.toml", "--case", "2"]);
    assert_error(&o, "--case");
    assert!(!d.path().join("out").exists());
}

#[test]
fn a_closed_pipe_stops_the_printing_not_the_run() {
    let d = tempfile::tempdir().unwrap();
    let mut child = pilc_in(d.path())
        .args([&QUICK[..], &["--trials", "3", "--out", "o"]].concat())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader is gone before pilc prints
    let o = child.wait_with_output().unwrap();
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        !err.contains("panicked") && !err.contains("Broken pipe"),
        "{err}"
    );
    RunFolder::open(&d.path().join("o")).expect("the run was written");
}

/// The same for the commands that only print (`pilc design`) and for `pilc init`.
#[test]
fn a_closed_pipe_is_quiet_for_every_command() {
    let d = tempfile::tempdir().unwrap();
    for args in [&["design"][..], &["init", "--out", "s"][..]] {
        let mut child = pilc_in(d.path())
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let err = stderr(&o);
        assert!(o.status.success(), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    assert!(d.path().join("s").join("controller.json").is_file());
}

#[test]
fn the_packaged_fmu_is_found_from_the_binary_not_the_working_directory() {
    let packaged = Path::new(env!("CARGO_BIN_EXE_pilc"))
        .parent()
        .unwrap()
        .parent()
        .unwrap()
        .join("fmu/BallScrewStage.fmu");
    assert!(packaged.is_file(), "run `cargo xtask fmu` first");
    let d = tempfile::tempdir().unwrap();
    let o = pilc(
        d.path(),
        &[
            "run",
            "--methods",
            "s-ilc",
            "--trials",
            "1",
            "--out",
            "o",
            "-q",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let f = RunFolder::open(&d.path().join("o")).unwrap();
    let fmu = f.summary.plant.fmu.expect("an FMU plant");
    assert_eq!(fmu.path, packaged.canonicalize().unwrap());
    assert!(!stderr(&o).contains("note:"), "{}", stderr(&o));
    // Asked for an FMU by name that is not there: one error, no note first.
    let o = pilc(d.path(), &["run", "--fmu", "none.fmu", "--out", "p"]);
    assert_error(&o, "none.fmu does not exist");
    assert!(!stderr(&o).contains("note:"));
}

/// A run long enough to interrupt: 400 trials of 20 s (a few ms each per method here).
fn slow_run(dir: &Path, out: &str) -> Child {
    std::fs::write(
        dir.join("slow.toml"),
        "trial_length = 20.0\n[[schedule]]\nreference = \"ref1\"\ntrials = 400\n",
    )
    .unwrap();
    pilc_in(dir)
        .args([
            "run",
            "--config",
            "slow.toml",
            "--plant",
            "embedded",
            "-q",
            "--out",
            out,
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Interrupts twice: the second signal only once pilc has said it took the first (two signals
/// sent back to back could merge into one pending signal).
fn interrupt_twice(child: &mut Child) -> String {
    use std::io::BufRead;
    signal(child.id(), libc::SIGINT);
    let mut err = std::io::BufReader::new(child.stderr.take().unwrap());
    let mut seen = String::new();
    loop {
        let mut line = String::new();
        if err.read_line(&mut line).unwrap() == 0 {
            panic!("pilc ended before taking the first interrupt: {seen}");
        }
        seen += &line;
        if line.contains("interrupt: stopping after the current trial") {
            break;
        }
    }
    signal(child.id(), libc::SIGINT);
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut err, &mut rest).unwrap();
    seen + &rest
}

fn finish(child: Child) -> Output {
    child.wait_with_output().unwrap()
}

/// One signal after `after`: the trials that finished are written, whole, report included.
fn interrupt_once(after: Duration, sig: libc::c_int) {
    let d = tempfile::tempdir().unwrap();
    let child = slow_run(d.path(), "o");
    std::thread::sleep(after);
    signal(child.id(), sig);
    let o = finish(child);
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert_eq!(
        leftovers(d.path()),
        Vec::<PathBuf>::new(),
        "after {after:?}"
    );
    let dir = d.path().join("o");
    if !dir.exists() {
        // Only when no trial had finished yet.
        assert!(stderr(&o).contains("nothing written"), "{}", stderr(&o));
        return;
    }
    let f = RunFolder::open(&dir).expect("whole and consistent");
    let s = &f.summary;
    assert!(!s.completed);
    assert_eq!(s.stopped, Some(StopReason::Interrupted));
    assert!(s.error.as_deref().unwrap().contains("interrupted"));
    let done = s.trials_done();
    assert!((1..400).contains(&done), "{done} trials");
    for m in &s.settings.methods {
        assert_eq!(
            s.trials(*m).len(),
            done,
            "every method finished the same trials"
        );
    }
    assert!(
        dir.join("report.html").is_file(),
        "the report is written too"
    );
    assert!(dir.join("figures/fig12a.png").is_file());
    eprintln!("signal {sig} after {after:?}: {done} trials kept");
}

#[test]
fn one_interrupt_keeps_the_finished_trials() {
    for ms in [50, 300, 600] {
        interrupt_once(Duration::from_millis(ms), libc::SIGINT);
    }
    interrupt_once(Duration::from_millis(500), libc::SIGTERM);
}

#[test]
fn a_second_interrupt_stops_at_once_and_writes_nothing() {
    for ms in [50, 400, 1200] {
        let d = tempfile::tempdir().unwrap();
        let mut child = slow_run(d.path(), "o");
        std::thread::sleep(Duration::from_millis(ms));
        let err = interrupt_twice(&mut child);
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(130), "{err}");
        assert!(err.contains("stopped at once"), "{err}");
        assert!(!d.path().join("o").exists(), "nothing written");
        assert_eq!(leftovers(d.path()), Vec::<PathBuf>::new(), "after {ms} ms");
    }
}

#[test]
fn an_interrupt_leaves_an_existing_run_as_it_was() {
    let d = tempfile::tempdir().unwrap();
    let o = pilc(
        d.path(),
        &[&QUICK[..], &["--trials", "2", "--out", "o"]].concat(),
    );
    assert!(o.status.success());
    let before = std::fs::read_to_string(d.path().join("o/summary.json")).unwrap();
    std::fs::write(
        d.path().join("slow.toml"),
        "trial_length = 20.0\n[[schedule]]\nreference = \"ref1\"\ntrials = 400\n",
    )
    .unwrap();
    let mut child = pilc_in(d.path())
        .args([
            "run",
            "--config",
            "slow.toml",
            "--plant",
            "embedded",
            "-q",
            "--out",
            "o",
        ])
        .args(["--overwrite"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let err = interrupt_twice(&mut child);
    assert_eq!(child.wait().unwrap().code(), Some(130), "{err}");
    let after = std::fs::read_to_string(d.path().join("o/summary.json")).unwrap();
    assert!(after == before, "the old run is intact");
    assert_eq!(leftovers(d.path()), Vec::<PathBuf>::new());
}

/// `pilc report DIR` stopped at any moment leaves DIR with a whole figures folder (the old one
/// or the new one) and no scratch folder.
#[test]
fn an_interrupted_report_rebuild_leaves_whole_figures() {
    let d = tempfile::tempdir().unwrap();
    let o = pilc(
        d.path(),
        &["run", "--plant", "embedded", "-q", "--out", "r"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let dir = d.path().join("r");
    let names = |p: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(p)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .collect();
        v.sort();
        v
    };
    let figures = names(&dir.join("figures"));
    let mut stopped = 0;
    for ms in [5, 20, 40, 60, 80, 120] {
        let child = pilc_in(d.path())
            .args(["report", "r"])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(ms));
        signal(child.id(), libc::SIGINT);
        let o = finish(child);
        if o.status.code() == Some(130) {
            stopped += 1;
        } else {
            assert!(o.status.success(), "{}", stderr(&o));
        }
        assert_eq!(leftovers(&dir), Vec::<PathBuf>::new(), "after {ms} ms");
        assert_eq!(names(&dir.join("figures")), figures, "after {ms} ms");
        for f in &figures {
            let len = std::fs::metadata(dir.join("figures").join(f))
                .unwrap()
                .len();
            assert!(len > 0, "{f} after {ms} ms");
        }
    }
    eprintln!("{stopped} of 6 rebuilds were stopped by the signal");
}
