//! `pilc sweep` for a batch system: `--overwrite` replaces a sweep folder whole, a log (stderr
//! not a terminal) gets a progress line every tenth of the runs, and `--resume` with another
//! spec is one error before anything is said.

use std::path::{Path, PathBuf};

use crate::run_integrity::leftovers;
use crate::{assert_error, ok, pilc, stderr};

/// A spec of Case 1 cut to 3 trials on the embedded model, varying T_c over `values`.
fn write_spec(dir: &Path, name: &str, values: &[f64]) {
    std::fs::write(
        dir.join("base.toml"),
        "[[schedule]]\nreference = \"ref1\"\ntrials = 3\n",
    )
    .unwrap();
    let values: Vec<String> = values.iter().map(|v| v.to_string()).collect();
    std::fs::write(
        dir.join(name),
        format!(
            "config = \"base.toml\"\nmethods = [\"prop-pilc\"]\nreport_trials = [3]\n\
             [vary]\nT_c = [{}]\n",
            values.join(", ")
        ),
    )
    .unwrap();
}

fn sweep<'a>(spec: &'a str, out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["sweep", spec, "--out", out, "--plant", "embedded"];
    v.extend(extra);
    v
}

fn run_names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    v.sort();
    v
}

#[test]
fn overwrite_replaces_a_sweep_folder_whole() {
    let d = tempfile::tempdir().unwrap();
    write_spec(d.path(), "three.toml", &[2.0, 3.2, 4.0]);
    write_spec(d.path(), "two.toml", &[2.5, 3.0]);
    ok(pilc(d.path(), &sweep("three.toml", "s", &["-q"])));
    assert_eq!(run_names(&d.path().join("s")).len(), 3);
    let o = pilc(d.path(), &sweep("two.toml", "s", &["-q"]));
    assert_error(&o, "--overwrite to replace it");
    ok(pilc(
        d.path(),
        &sweep("two.toml", "s", &["-q", "--overwrite"]),
    ));
    let s = d.path().join("s");
    assert_eq!(
        run_names(&s),
        ["run-000000.csv", "run-000001.csv"],
        "the old sweep's third run went with it"
    );
    let table = std::fs::read_to_string(s.join("results.csv")).unwrap();
    assert_eq!(table.lines().count(), 1 + 2, "{table}");
    assert!(s.join("index.html").is_file());
    assert_eq!(leftovers(d.path()), Vec::<PathBuf>::new());
    // A fresh folder with --overwrite, and --overwrite with --resume is a contradiction.
    ok(pilc(
        d.path(),
        &sweep("two.toml", "new", &["-q", "--overwrite"]),
    ));
    assert_eq!(run_names(&d.path().join("new")).len(), 2);
    let o = pilc(
        d.path(),
        &sweep("two.toml", "s", &["--overwrite", "--resume"]),
    );
    assert!(!o.status.success());
    assert!(stderr(&o).contains("cannot be used with"), "{}", stderr(&o));
}

#[test]
fn a_log_gets_a_progress_line_every_tenth_of_the_runs() {
    let d = tempfile::tempdir().unwrap();
    let values: Vec<f64> = (0..20).map(|k| 2.0 + 0.1 * k as f64).collect();
    write_spec(d.path(), "spec.toml", &values);
    // Standard error is a pipe here, as in a Slurm log.
    let o = ok(pilc(
        d.path(),
        &sweep("spec.toml", "s", &["--threads", "2"]),
    ));
    let err = stderr(&o);
    let done: Vec<usize> = err
        .lines()
        .filter_map(|l| l.strip_prefix("progress: "))
        .map(|l| {
            assert!(l.contains(" of 20 runs ("), "{l}");
            l.split(' ').next().unwrap().parse().unwrap()
        })
        .collect();
    assert!(done.len() >= 10, "a line per tenth: {err}");
    assert_eq!(done.last(), Some(&20), "{err}");
    let mut before = 0;
    for n in &done {
        assert!(
            *n > before && n - before <= 2,
            "at most 2 runs (10 %) apart: {done:?}"
        );
        before = *n;
    }
    let quiet = ok(pilc(d.path(), &sweep("spec.toml", "q", &["-q"])));
    assert!(
        !stderr(&quiet).contains("progress:"),
        "-q: {}",
        stderr(&quiet)
    );
}

#[test]
fn resume_with_another_spec_is_one_error_before_anything_is_said() {
    let d = tempfile::tempdir().unwrap();
    write_spec(d.path(), "a.toml", &[2.0, 3.2]);
    write_spec(d.path(), "b.toml", &[2.0, 3.3]);
    ok(pilc(d.path(), &sweep("a.toml", "s", &["-q"])));
    let before = std::fs::read(d.path().join("s/results.csv")).unwrap();
    let o = pilc(d.path(), &sweep("b.toml", "s", &["--resume"]));
    assert_error(&o, "holds another sweep (or shard)");
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        "",
        "nothing said before the error"
    );
    assert_eq!(
        std::fs::read(d.path().join("s/results.csv")).unwrap(),
        before
    );
    // The same spec resumes, and says so.
    let o = ok(pilc(d.path(), &sweep("a.toml", "s", &["--resume", "-q"])));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("2 of 2 runs already done"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
}
