//! FMU loading as processes see it: a corrupt FMU is one `error:` line and nothing left
//! behind, by `pilc run` and `pilc sweep`; a `pilc run` killed at any time leaves its unpacked
//! FMU only until the next pilc removes it, and does not block the next run into the same
//! --out; the FMI 3.0 FMU gives the FMI 2.0 FMU's sweep and identification bitwise. Every
//! child gets a temp dir of its own (TMPDIR), so what it leaves there is its own.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

use crate::common::{self, altered_fmu, LIBRARY};
use crate::{assert_error, ok, pilc_in, stderr};

/// `pilc` run in `dir` with `tmp` as its temp dir.
fn pilc_tmp(dir: &Path, tmp: &Path) -> Command {
    let mut c = pilc_in(dir);
    c.env("TMPDIR", tmp);
    c
}

/// Every entry under `dir`, recursively, as paths relative to it.
fn tree(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        out.push(p.strip_prefix(dir).unwrap().to_path_buf());
        if p.is_dir() {
            out.extend(
                tree(&p)
                    .into_iter()
                    .map(|q| p.strip_prefix(dir).unwrap().join(q)),
            );
        }
    }
    out.sort();
    out
}

/// The process folders left in the unpack root under `tmp` (`pilc-fmu-<uid>/<pid>-...`).
fn process_folders(tmp: &Path) -> Vec<PathBuf> {
    tree(tmp)
        .into_iter()
        .filter(|p| p.components().count() == 2)
        .collect()
}

fn write_sweep_spec(dir: &Path) {
    std::fs::write(
        dir.join("base.toml"),
        "[[schedule]]\nreference = \"ref1\"\ntrials = 2\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("spec.toml"),
        "config = \"base.toml\"\n[vary]\n\"plant.T_c\" = [3.0, 3.2]\n",
    )
    .unwrap();
}

/// A library cut to a third used to kill `pilc run` and `pilc sweep` with SIGBUS, leaving the
/// run lock, the staging folder and the unpacked FMU; now each says what is wrong in one
/// line, exits 1, and leaves nothing: not in the working directory, not in the temp dir.
#[test]
fn a_corrupt_fmu_is_one_error_line_and_leaves_nothing() {
    let (d, tmp) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let tmp = tmp.path();
    altered_fmu(&d.path().join("cut.fmu"), |entries| {
        let lib = entries.iter_mut().find(|(n, _)| n == LIBRARY).unwrap();
        let third = lib.1.len() / 3;
        lib.1.truncate(third);
    });
    write_sweep_spec(d.path());
    let before = tree(d.path());
    let runs: [&[&str]; 2] = [
        &["run", "--fmu", "cut.fmu", "--out", "o", "--signals", "none"],
        &[
            "sweep",
            "spec.toml",
            "--fmu",
            "cut.fmu",
            "--out",
            "sw",
            "-q",
        ],
    ];
    for args in runs {
        let out = pilc_tmp(d.path(), tmp).args(args).output().unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?}: {}", stderr(&out));
        assert_error(&out, "cut.fmu: its library binaries/linux64/BallScrewStage.so cannot be loaded: it is cut short");
        assert_eq!(tree(d.path()), before, "{args:?} left files behind");
        assert_eq!(process_folders(tmp), Vec::<PathBuf>::new(), "{args:?}");
        assert!(
            !tree(tmp)
                .iter()
                .any(|p| p.to_string_lossy().contains("fmi-rs")),
            "{args:?}: {:?}",
            tree(tmp)
        );
    }
}

/// `pilc run` killed (SIGKILL) at several times, from before the FMU is unpacked to the middle
/// of the trials: the next run into the same --out is not blocked, and once it ends no
/// folder of a dead process is left in the unpack root. At least one kill has to land after
/// the unpacking (else the test would prove nothing).
#[test]
fn killed_runs_leave_no_unpacked_fmu_for_good() {
    let fmu = common::packaged_fmu();
    let fmu = fmu.to_str().unwrap();
    let d = tempfile::tempdir().unwrap();
    let tmp = d.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    std::fs::write(
        d.path().join("slow.toml"),
        "[[schedule]]\nreference = \"ref1\"\ntrials = 2000\n",
    )
    .unwrap();
    let mut left_by_a_kill = 0;
    for ms in [0, 5, 20, 60, 150, 400] {
        let mut child = pilc_tmp(d.path(), &tmp)
            .args([
                "run",
                "--config",
                "slow.toml",
                "--fmu",
                fmu,
                "--out",
                "o",
                "-q",
            ])
            .args(["--signals", "none", "--overwrite"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(ms));
        crate::signal(child.id(), libc::SIGKILL);
        child.wait().unwrap();
        let pid = child.id().to_string();
        let dead = process_folders(&tmp);
        left_by_a_kill += dead
            .iter()
            .filter(|p| {
                let name = p.file_name().unwrap().to_string_lossy();
                name.trim_start_matches('.').starts_with(&format!("{pid}-"))
            })
            .count();
        let again = ok(pilc_tmp(d.path(), &tmp)
            .args(["run", "--fmu", fmu, "--out", "o", "--trials", "1", "-q"])
            .args(["--signals", "none", "--overwrite"])
            .output()
            .unwrap());
        assert!(again.status.success());
        assert_eq!(
            process_folders(&tmp),
            Vec::<PathBuf>::new(),
            "killed after {ms} ms: left after the next run"
        );
        let leftovers: Vec<_> = tree(d.path())
            .into_iter()
            .filter(|p| {
                let n = p.to_string_lossy();
                n.starts_with(".o.") || n.contains("fmi-rs")
            })
            .collect();
        assert!(leftovers.is_empty(), "killed after {ms} ms: {leftovers:?}");
    }
    assert!(left_by_a_kill > 0, "no kill landed after the unpacking");
}

/// `pilc sweep` and `pilc identify` through the FMI 3.0 FMU write what they write through the
/// FMI 2.0 FMU, byte for byte (every file but those naming the FMU's path or the time).
#[test]
fn sweep_and_identify_through_fmi3_equal_fmi2() {
    let fmu2 = common::packaged_fmu();
    let fmu3 = common::packaged_fmu3();
    let d = tempfile::tempdir().unwrap();
    write_sweep_spec(d.path());
    for (fmu, tag) in [(&fmu2, "2"), (&fmu3, "3")] {
        let fmu = fmu.to_str().unwrap();
        ok(crate::pilc(
            d.path(),
            &[
                "sweep",
                "spec.toml",
                "--fmu",
                fmu,
                "--out",
                &format!("sw{tag}"),
                "-q",
            ],
        ));
        ok(crate::pilc(
            d.path(),
            &["identify", "--fmu", fmu, "--out", &format!("id{tag}"), "-q"],
        ));
    }
    let read = |p: PathBuf| std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    assert_eq!(
        read(d.path().join("sw2/results.csv")),
        read(d.path().join("sw3/results.csv"))
    );
    for file in [
        "frf.csv",
        "frf_experiment.csv",
        "friction.csv",
        "friction_experiment.csv",
    ] {
        assert_eq!(
            read(d.path().join("id2").join(file)),
            read(d.path().join("id3").join(file)),
            "{file}"
        );
    }
}
