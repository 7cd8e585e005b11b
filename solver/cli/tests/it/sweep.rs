//! `pilc sweep` as processes: shards run by separate processes and merged give the single
//! process's table bitwise; a real SIGINT stops a sweep after the runs under way, and
//! `--resume` finishes it without redoing a finished run.

use std::os::unix::fs::MetadataExt;
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

use crate::{common, ok, pilc_in, signal, stderr};

/// A spec on Case 1 cut to 6 trials with `vary` as its [vary] table, in `dir`.
fn write_spec(dir: &Path, vary: &str) {
    std::fs::write(
        dir.join("base.toml"),
        "[[schedule]]\nreference = \"ref1\"\ntrials = 5\n\
         [[schedule]]\nreference = \"ref2\"\ntrials = 1\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("spec.toml"),
        format!("config = \"base.toml\"\nreport_trials = [5, 6]\n[vary]\n{vary}"),
    )
    .unwrap();
}

fn sweep_args<'a>(fmu: &'a str, out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["sweep", "spec.toml", "--out", out, "--fmu", fmu, "-q"];
    v.extend(extra);
    v
}

#[test]
fn shards_in_separate_processes_merge_into_the_single_process_table() {
    let d = tempfile::tempdir().unwrap();
    write_spec(d.path(), "T_c = [1.6, 3.2, 6.4]\nx_region = [5e-6, 2e-5]\n");
    let fmu = common::packaged_fmu().to_string_lossy().to_string();
    ok(pilc_in(d.path())
        .args(sweep_args(&fmu, "single", &[]))
        .output()
        .unwrap());
    let children: Vec<_> = (0..3)
        .map(|k| {
            let (out, shard) = (format!("shard{k}"), format!("{k}/3"));
            pilc_in(d.path())
                .args(sweep_args(
                    &fmu,
                    &out,
                    &["--shard", &shard, "--threads", "1"],
                ))
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for c in children {
        ok(c.wait_with_output().unwrap());
    }
    for k in 0..3 {
        let runs: Vec<String> = std::fs::read_dir(d.path().join(format!("shard{k}/runs")))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .collect();
        assert_eq!(runs.len(), 2, "shard {k}/3 ran its own two runs: {runs:?}");
    }
    // Missing a shard: refused, nothing merged.
    let o = pilc_in(d.path())
        .args(["sweep", "merge", "--out", "partial", "shard0", "shard2"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(stderr(&o).contains("shards missing: 1/3"), "{}", stderr(&o));
    // In any order of the folders.
    ok(pilc_in(d.path())
        .args([
            "sweep", "merge", "--out", "merged", "shard2", "shard0", "shard1",
        ])
        .output()
        .unwrap());
    let single = std::fs::read(d.path().join("single/results.csv")).unwrap();
    assert_eq!(
        String::from_utf8_lossy(&single).lines().count(),
        1 + 6 * 3,
        "a header and a row per run and method"
    );
    assert_eq!(
        std::fs::read(d.path().join("merged/results.csv")).unwrap(),
        single,
        "merged shards = one process, bitwise"
    );
}

/// (inode, modification time) of each finished run's file.
fn run_files(dir: &Path) -> Vec<(String, u64, i64, i64)> {
    let mut v: Vec<_> = std::fs::read_dir(dir.join("runs"))
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            let m = e.metadata().unwrap();
            (
                e.file_name().to_string_lossy().to_string(),
                m.ino(),
                m.mtime(),
                m.mtime_nsec(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn a_sigint_stops_the_sweep_and_resume_finishes_it_without_redoing_runs() {
    let d = tempfile::tempdir().unwrap();
    let values: Vec<String> = (0..48)
        .map(|k| format!("{}", 1.6 + 0.1 * k as f64))
        .collect();
    write_spec(d.path(), &format!("T_c = [{}]\n", values.join(", ")));
    let fmu = common::packaged_fmu().to_string_lossy().to_string();
    let child = pilc_in(d.path())
        .args(sweep_args(&fmu, "cut", &["--threads", "2"]))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let runs = d.path().join("cut/runs");
    let t0 = Instant::now();
    while std::fs::read_dir(&runs).map_or(0, |r| r.count()) < 2 {
        assert!(t0.elapsed() < Duration::from_secs(120), "no run finished");
        std::thread::sleep(Duration::from_millis(5));
    }
    signal(child.id(), libc::SIGINT);
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--resume"),
        "says how to go on: {}",
        stderr(&o)
    );
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("cut/sweep.json")).unwrap())
            .unwrap();
    assert_eq!(record["complete"], false);
    let finished = record["finished"].as_u64().unwrap() as usize;
    assert!((2..48).contains(&finished), "{finished} runs finished");
    let before = run_files(&d.path().join("cut"));
    assert_eq!(before.len(), finished);
    let table = std::fs::read_to_string(d.path().join("cut/results.csv")).unwrap();
    assert_eq!(
        table.lines().count(),
        1 + 3 * finished,
        "the finished runs' rows"
    );
    let leftovers: Vec<_> = std::fs::read_dir(&runs)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| !n.ends_with(".csv"))
        .collect();
    assert!(leftovers.is_empty(), "no temporary file: {leftovers:?}");

    let o = ok(pilc_in(d.path())
        .args(sweep_args(&fmu, "cut", &["--resume"]))
        .output()
        .unwrap());
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(
        said.contains(&format!("{finished} of 48 runs already done")),
        "{said}"
    );
    let after = run_files(&d.path().join("cut"));
    assert_eq!(after.len(), 48);
    for f in &before {
        assert!(after.contains(f), "{} was written again", f.0);
    }
    ok(pilc_in(d.path())
        .args(sweep_args(&fmu, "whole", &[]))
        .output()
        .unwrap());
    assert_eq!(
        std::fs::read(d.path().join("cut/results.csv")).unwrap(),
        std::fs::read(d.path().join("whole/results.csv")).unwrap(),
        "interrupted and resumed = uninterrupted, bitwise"
    );
    // Without --resume the folder is not touched.
    let o = pilc_in(d.path())
        .args(sweep_args(&fmu, "cut", &[]))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let errors: Vec<&str> = std::str::from_utf8(&o.stderr)
        .unwrap()
        .lines()
        .filter(|l| l.starts_with("error:"))
        .collect();
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(errors[0].contains("--resume"), "{}", errors[0]);
}
