//! `pilc run` against the fixture FaultyStage.fmu failing in trial 3: one error line, a
//! non-zero exit, and the finished trials written with `completed: false`.
//! Needs `cargo xtask fixtures` first; BALLSCREW_FAULTY_FMU overrides the path.

use crate::common::{self, check_written};
use crate::pilc_in;

fn fixture() -> std::path::PathBuf {
    common::artefact(
        "BALLSCREW_FAULTY_FMU",
        "fmu/fixtures/FaultyStage.fmu",
        "run `cargo xtask fixtures` first",
    )
}

#[test]
fn cli_run_stops_with_one_error_line() {
    let fmu = fixture();
    let d = tempfile::tempdir().unwrap();
    let cfg = d.path().join("faulty.toml");
    std::fs::write(
        &cfg,
        "name = \"faulty\"\n\n[plant.fmu_parameters]\nfault_kind = 1\nfault_time = 1.234\n\
         fault_run = 7\n",
    )
    .unwrap();
    let out = pilc_in(d.path())
        .args(["run", "--fmu"])
        .arg(&fmu)
        .args([
            "--config",
            "faulty.toml",
            "--trials",
            "4",
            "--out",
            "o",
            "--quiet",
            // The fixture counts the runs of one instance (fault_run = 7 is trial 3 of the
            // first method when one plant runs every method): one worker, one instance.
            "--jobs",
            "1",
        ])
        .output()
        .expect("pilc runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "expected failure: {stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "one error line expected: {stderr}");
    let line = errors[0];
    for needle in ["trial 3", "t = 1.234000 s", "fmi2Error"] {
        assert!(line.contains(needle), "`{needle}` not in: {line}");
    }
    check_written(&d.path().join("o"), "trial 3 (s-ilc)");
}
