//! Signals at every moment of a short `pilc run`: two in quick succession at 50 moments from
//! its start to its end, and one after its last trial. Whatever the timing, the process ends
//! with one outcome (exit 130 and one `interrupted` line, or exit 0 when it finished before
//! the first signal), and the --out parent holds either the whole run or nothing of it.

use std::io::BufRead;
use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};
use std::time::Duration;

use pilc::run_folder::{RunFolder, StopReason};

use crate::run_integrity::leftovers;
use crate::{pilc_in, signal, stderr};

/// Case 1 on the embedded model, report included: about 0.3 s, 30 trial files (what a stop at
/// once removes while the report may be reading them).
const SHORT_RUN: [&str; 9] = [
    "run", "--plant", "embedded", "--trials", "10", "--out", "o", "-q", "--jobs",
];

/// What one try ended as.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Ending {
    /// The run was done before the first signal: exit 0, the whole run.
    Finished,
    /// Stopped at once: exit 130, nothing written.
    StoppedAtOnce,
    /// The signals merged into one, or the second came once the run was in place: exit 130,
    /// the finished trials written.
    Kept,
    /// The first signal came before pilc had installed its handler (before `main`): killed by
    /// SIGINT, which a shell reports as 130 too, with nothing written.
    BeforeMain,
}

/// The lines of `err` that say how the process ended.
fn outcome_lines(err: &str) -> Vec<&str> {
    err.lines()
        .filter(|l| l.starts_with("interrupted") || l.starts_with("error:"))
        .collect()
}

/// Checks one try's output and folder; `what` names the try.
fn check(dir: &Path, o: &Output, what: &str) -> Ending {
    let err = stderr(o);
    let outcome = outcome_lines(&err);
    let entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(leftovers(dir), Vec::<PathBuf>::new(), "{what}: {err}");
    assert!(
        entries.iter().all(|p| p.ends_with("o")),
        "{what}: only the run folder may be left: {entries:?}"
    );
    let out = dir.join("o");
    let folder = out
        .exists()
        .then(|| RunFolder::open(&out).unwrap_or_else(|e| panic!("{what}: {e}: {err}")));
    if let Some(f) = &folder {
        assert!(out.join("report.html").is_file(), "{what}: no report");
        assert!(f.summary.trials_done() >= 1, "{what}");
    }
    match o.status.code() {
        Some(0) => {
            assert!(outcome.is_empty(), "{what}: {err}");
            let s = &folder
                .unwrap_or_else(|| panic!("{what}: exit 0 without a run"))
                .summary;
            assert!(s.completed && s.stopped.is_none(), "{what}: {err}");
            Ending::Finished
        }
        Some(130) => {
            assert_eq!(outcome.len(), 1, "{what}: one outcome line: {err}");
            assert!(
                err.matches("interrupt: stopping").count() <= 1,
                "{what}: {err}"
            );
            match folder {
                None => {
                    assert!(outcome[0].contains("nothing"), "{what}: {err}");
                    Ending::StoppedAtOnce
                }
                Some(f) => {
                    assert_eq!(f.summary.stopped, Some(StopReason::Interrupted), "{what}");
                    assert!(!outcome[0].contains("stopped at once"), "{what}: {err}");
                    Ending::Kept
                }
            }
        }
        None if std::os::unix::process::ExitStatusExt::signal(&o.status) == Some(libc::SIGINT) => {
            assert!(folder.is_none() && err.is_empty(), "{what}: {err}");
            Ending::BeforeMain
        }
        c => panic!("{what}: exit {c:?}: {err}"),
    }
}

#[test]
fn two_quick_interrupts_end_the_run_once_at_every_moment() {
    let mut endings = std::collections::BTreeMap::new();
    for k in 0..50u64 {
        // The first signal from 0 to 200 ms after the start, the second 0 to 10 ms later, in
        // a spread that pairs every first delay with another second one.
        let first = Duration::from_micros(k * 200_000 / 49);
        let second = Duration::from_millis(k * 7 % 11);
        let what = format!("try {k}: signals after {first:?} and {second:?} more");
        let d = tempfile::tempdir().unwrap();
        let jobs = if k % 2 == 0 { "1" } else { "3" };
        let child = pilc_in(d.path())
            .args(SHORT_RUN)
            .arg(jobs)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(first);
        signal(child.id(), libc::SIGINT);
        std::thread::sleep(second);
        signal(child.id(), libc::SIGINT);
        let o = child.wait_with_output().unwrap();
        *endings.entry(check(d.path(), &o, &what)).or_insert(0) += 1;
    }
    eprintln!("endings of 50 tries: {endings:?}");
    assert!(
        endings.contains_key(&Ending::StoppedAtOnce),
        "some tries were stopped at once: {endings:?}"
    );
}

/// A signal after the last trial, while the results and the report are written: the whole run
/// is kept with its report, summary.json says it was interrupted, and the exit status is 130.
#[test]
fn an_interrupt_after_the_last_trial_is_kept_in_the_summary() {
    let d = tempfile::tempdir().unwrap();
    let mut child = pilc_in(d.path())
        .args([
            "run",
            "--plant",
            "embedded",
            "--methods",
            "s-ilc",
            "--trials",
            "2",
            "--out",
            "o",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut seen = String::new();
    loop {
        let mut line = String::new();
        assert!(
            out.read_line(&mut line).unwrap() > 0,
            "pilc ended before its last trial's line: {seen}"
        );
        seen += &line;
        if line.starts_with("    2  ref1   s-ilc") {
            break;
        }
    }
    // The last trial's row is out: what is left is writing the run and its report.
    signal(child.id(), libc::SIGINT);
    let o = child.wait_with_output().unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{err}");
    let outcome = outcome_lines(&err);
    assert_eq!(outcome.len(), 1, "{err}");
    assert!(outcome[0].contains("after the last trial"), "{err}");
    assert_eq!(leftovers(d.path()), Vec::<PathBuf>::new());
    let f = RunFolder::open(&d.path().join("o")).expect("the whole run");
    let s = &f.summary;
    assert!(s.completed, "every trial finished");
    assert_eq!(s.stopped, Some(StopReason::Interrupted));
    assert!(s.error.as_deref().unwrap().contains("after the last trial"));
    assert_eq!(s.trials_done(), 2);
    assert!(d.path().join("o/report.html").is_file(), "the report too");
    eprintln!("{err}");
}
