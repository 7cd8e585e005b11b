//! `pilc run --signals csv|parquet|none`, `--fmu-log` and `--jobs` through the packaged FMU.
//! Needs `cargo xtask fmu` first; BALLSCREW_FMU overrides the path.

use std::path::Path;
use std::process::Output;

use pilc::config::Method;
use pilc::run_folder::{trial_signal_path, RunFolder, SignalFormat};

use crate::{common, pilc, pilc_in};

/// `pilc run` through the packaged FMU with `args`, two trials, quiet, in `dir`; it must succeed.
fn run_fmu(args: &[&str], dir: &Path) -> Output {
    let out = pilc_in(dir)
        .arg("run")
        .arg("--fmu")
        .arg(common::packaged_fmu())
        .args(["--trials", "2", "--quiet"])
        .args(args)
        .output()
        .expect("pilc runs");
    assert!(
        out.status.success(),
        "pilc {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Which signal files of trials 1 and 2 exist, per format.
fn present(dir: &Path, format: SignalFormat) -> usize {
    Method::PAPER
        .iter()
        .flat_map(|&m| [1, 2].map(|j| trial_signal_path(dir, m, j, 2, format)))
        .filter(|p| p.as_ref().is_some_and(|p| p.is_file()))
        .count()
}

#[test]
fn signals_are_written_in_the_format_asked_for() {
    let d = tempfile::tempdir().unwrap();
    for (flag, format) in [
        ("csv", SignalFormat::Csv),
        ("parquet", SignalFormat::Parquet),
        ("none", SignalFormat::None),
    ] {
        let out = d.path().join(flag);
        run_fmu(&["--signals", flag, "--out", flag, "--no-report"], d.path());
        let run = RunFolder::open(&out).unwrap();
        assert!(run.summary.completed);
        let csv = present(&out, SignalFormat::Csv);
        let parquet = present(&out, SignalFormat::Parquet);
        match format {
            SignalFormat::Csv => assert_eq!((csv, parquet), (6, 0), "{flag}"),
            SignalFormat::Parquet => assert_eq!((csv, parquet), (0, 6), "{flag}"),
            SignalFormat::None => assert_eq!((csv, parquet), (0, 0), "{flag}"),
        }
    }
    // The run folder reads the Parquet signals back as the CSV ones, bitwise (both are exact).
    let (csv, parquet) = (
        RunFolder::open(&d.path().join("csv")).unwrap(),
        RunFolder::open(&d.path().join("parquet")).unwrap(),
    );
    for m in Method::PAPER {
        let a = csv.load_series(m, 2).unwrap().unwrap();
        let b = parquet.load_series(m, 2).unwrap().unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a.x), bits(&b.x), "{m:?}");
        assert_eq!(bits(&a.f), bits(&b.f), "{m:?}");
        assert_eq!(
            a.compensation.as_deref().map(bits),
            b.compensation.as_deref().map(bits)
        );
    }
    assert!(csv.load_series(Method::SIlc, 3).unwrap().is_none());
}

/// By default the FMU is asked for warnings and errors only, so a clean run logs nothing;
/// `--fmu-log` switches every category on and its messages reach the terminal.
#[test]
fn fmu_log_switches_every_category_on() {
    let d = tempfile::tempdir().unwrap();
    let quiet = run_fmu(&["--no-report", "--out", "a"], d.path());
    let stderr = String::from_utf8_lossy(&quiet.stderr);
    assert!(!stderr.contains("fmi2DoStep"), "{stderr}");
    let loud = run_fmu(
        &[
            "--no-report",
            "--out",
            "b",
            "--fmu-log",
            "--methods",
            "s-ilc",
        ],
        d.path(),
    );
    let stderr = String::from_utf8_lossy(&loud.stderr);
    let steps = stderr.lines().filter(|l| l.contains("fmi2DoStep")).count();
    // Two trials of 3001 samples, 3000 steps each.
    assert_eq!(steps, 6000, "{}", &stderr[..stderr.len().min(2000)]);
}

/// Any number of workers gives the same summary.json, apart from the wall clock.
#[test]
fn jobs_do_not_change_the_results() {
    let d = tempfile::tempdir().unwrap();
    run_fmu(&["--no-report", "--out", "one", "--jobs", "1"], d.path());
    run_fmu(&["--no-report", "--out", "three", "--jobs", "3"], d.path());
    let read = |n: &str| {
        let text = std::fs::read_to_string(d.path().join(n).join("summary.json")).unwrap();
        let clock = |l: &&str| l.contains("\"started\"") || l.contains("\"duration_s\"");
        let kept: Vec<&str> = text.lines().filter(|l| !clock(l)).collect();
        assert_eq!(
            kept.len() + 2,
            text.lines().count(),
            "both clock fields present"
        );
        kept.join("\n")
    };
    assert_eq!(read("one"), read("three"));
    let zero = pilc(
        d.path(),
        &["run", "--plant", "embedded", "--jobs", "0", "--out", "z"],
    );
    let stderr = String::from_utf8_lossy(&zero.stderr);
    assert!(!zero.status.success());
    assert!(
        stderr
            .lines()
            .any(|l| l.starts_with("error:") && l.contains("--jobs")),
        "{stderr}"
    );
}
