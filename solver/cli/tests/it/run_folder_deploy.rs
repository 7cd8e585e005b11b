//! `pilc feedforward` and `pilc export` take the folder of a `pilc run` as well as a session:
//! what each method learned after the run's last trial. The feedforward written for the next
//! trial is, bitwise, what a run one trial longer applies in that trial.

use std::path::Path;

use crate::{assert_error, assert_ok, ok, pilc, stderr};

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

/// The field's methods from a run folder: each one's next feedforward is its own update of the
/// last trial (not S-ILC's), bitwise what the next trial of a longer run applies: on the same
/// reference (trial 4) and, for hybrid P-ILC, on a new one (trial 6 on ref2: Psi theta alone,
/// its residual dropped). `pilc export` takes hybrid P-ILC's theta and refuses the methods that
/// learn a time signal.
#[test]
fn feedforward_of_the_field_methods_is_what_their_next_trial_applies() {
    let d = tempfile::tempdir().unwrap();
    let root = d.path();
    let methods = [
        "--methods",
        "no-ilc,gradient-ilc,constrained-ilc,hybrid-pilc",
        "--no-report",
    ];
    for (name, trials) in [("three", "3"), ("four", "4"), ("five", "5"), ("six", "6")] {
        run(root, name, trials, &methods);
    }
    let cases = [
        ("three", "four", 4, "no-ilc"),
        ("three", "four", 4, "gradient-ilc"),
        ("three", "four", 4, "constrained-ilc"),
        ("three", "four", 4, "hybrid-pilc"),
        ("five", "six", 6, "hybrid-pilc"),
        ("five", "six", 6, "no-ilc"),
    ];
    for (from, longer, trial, method) in cases {
        let file = format!("{from}-{method}.csv");
        // A run of five trials has no sixth in its schedule: ref2 is named.
        let reference = if trial == 6 { "ref2" } else { "ref1" };
        let o = pilc(
            root,
            &[
                "feedforward",
                from,
                "--method",
                method,
                "--reference",
                reference,
                "--out",
                &file,
            ],
        );
        // no-ilc keeps its signal across a change of reference, as S-ILC does.
        assert_ok(&o);
        let learned = f_column(&root.join(&file));
        let applied = f_column(&root.join(format!("{longer}/{method}/trial{trial:02}.csv")));
        assert_eq!(learned.len(), applied.len(), "{method}");
        let same = learned
            .iter()
            .zip(&applied)
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "{method}: the feedforward of trial {trial}, bitwise");
    }
    ok(pilc(
        root,
        &["export", "six", "--method", "hybrid-pilc", "--c", "c"],
    ));
    let o = pilc(root, &["export", "six", "--method", "no-ilc", "--c", "n"]);
    assert_error(
        &o,
        "no-ilc learns a signal for one reference, not parameters",
    );
}
