//! `pilc feedforward` and `pilc export` take the folder of a `pilc run` as well as a session:
//! what each method learned after the run's last trial. The feedforward written for the next
//! trial is, bitwise, what a run one trial longer applies in that trial.

use std::path::Path;

use crate::{assert_error, ok, pilc, stderr};

/// The `f_A` column of a CSV with header `t_s,r_m,f_A,...` (`pilc feedforward`) or of a trial
/// CSV (`t_s,r_m,x_m,e_m,f_A,...`).
fn f_column(path: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header
        .iter()
        .position(|h| *h == "f_A")
        .expect("an f_A column");
    lines
        .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
        .collect()
}

fn run(root: &Path, out: &str, trials: &str, more: &[&str]) {
    let args = [
        &[
            "run", "--plant", "embedded", "--trials", trials, "--out", out, "-q",
        ][..],
        more,
    ]
    .concat();
    ok(pilc(root, &args));
}

#[test]
fn feedforward_of_a_run_folder_is_what_the_next_trial_applies() {
    let d = tempfile::tempdir().unwrap();
    let root = d.path();
    run(root, "three", "3", &["--no-report"]);
    run(root, "four", "4", &["--no-report"]);
    for method in ["prop-pilc", "conv-pilc", "s-ilc"] {
        let file = format!("{method}.csv");
        let o = ok(pilc(
            root,
            &["feedforward", "three", "--method", method, "--out", &file],
        ));
        assert!(stderr(&o).contains("from trial 3"), "{}", stderr(&o));
        let learned = f_column(&root.join(&file));
        let applied = f_column(&root.join(format!("four/{method}/trial04.csv")));
        assert_eq!(learned.len(), applied.len(), "{method}");
        let same = learned
            .iter()
            .zip(&applied)
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "{method}: the feedforward of trial 4, bitwise");
    }
    // S-ILC's signal is for a trial of the run's length only.
    std::fs::write(root.join("short.csv"), "t,r\n0,0\n0.5,0.001\n1.0,0.001\n").unwrap();
    let o = pilc(
        root,
        &[
            "feedforward",
            "three",
            "--method",
            "s-ilc",
            "--reference",
            "short.csv",
            "--out",
            "x.csv",
        ],
    );
    assert_error(
        &o,
        "S-ILC's signal holds for a trial of the same length only",
    );
    // A run that kept no signals has no S-ILC signal to give; its theta it still has.
    run(root, "bare", "2", &["--signals", "none", "--no-report"]);
    let o = pilc(
        root,
        &["feedforward", "bare", "--method", "s-ilc", "--out", "y.csv"],
    );
    assert_error(&o, "keeps no signals of s-ilc's last trial");
    ok(pilc(root, &["feedforward", "bare", "--out", "z.csv"]));
}

#[test]
fn export_takes_a_run_folder() {
    let d = tempfile::tempdir().unwrap();
    let root = d.path();
    ok(pilc(
        root,
        &[
            "run", "--plant", "embedded", "--case", "1", "--out", "run", "-q",
        ],
    ));
    let o = ok(pilc(
        root,
        &[
            "export",
            "run",
            "--method",
            "prop-pilc",
            "--fmu",
            "ctrl.fmu",
        ],
    ));
    assert!(root.join("ctrl.fmu").is_file(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("prop-pilc theta of trial 10") && out.contains("rest_speed for ref2"),
        "{out}"
    );
    ok(pilc(
        root,
        &["export", "run", "--method", "conv-pilc", "--c", "c"],
    ));
    let header = std::fs::read_to_string(root.join("c/pilc_feedforward.h")).unwrap();
    assert!(
        header.contains("from run folder "),
        "its provenance: {header}"
    );
    let o = pilc(root, &["export", "run", "--method", "s-ilc", "--c", "s"]);
    assert_error(
        &o,
        "s-ilc learns a signal for one reference, not parameters",
    );
    assert!(!root.join("s").exists());
}
