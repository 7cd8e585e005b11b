//! `pilc` on bad input: one clear error line, a non-zero exit, and no half-written file.

use std::path::{Path, PathBuf};

use crate::{assert_error, common, pilc};

/// No temporary file is left behind anywhere under `dir`.
fn assert_no_temporaries(dir: &Path) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            assert_no_temporaries(&p);
        } else {
            let name = p.file_name().unwrap().to_string_lossy().to_string();
            assert!(
                !name.contains(".tmp-"),
                "temporary file left: {}",
                p.display()
            );
        }
    }
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn missing_fmu_file() {
    let d = tempfile::tempdir().unwrap();
    let out = pilc(d.path(), &["run", "--fmu", "nope.fmu", "--out", "o"]);
    assert_error(&out, "does not exist");
    assert!(!d.path().join("o").exists(), "nothing written");
}

#[test]
fn file_that_is_not_an_fmu() {
    let d = tempfile::tempdir().unwrap();
    write(d.path(), "fake.fmu", "not a zip");
    let out = pilc(d.path(), &["run", "--fmu", "fake.fmu", "--out", "o"]);
    assert_error(&out, "is not a loadable FMU");
}

#[test]
fn malformed_config() {
    let d = tempfile::tempdir().unwrap();
    write(d.path(), "bad.toml", "trial_length = \"long\"\n");
    let out = pilc(
        d.path(),
        &["run", "--config", "bad.toml", "--plant", "embedded"],
    );
    assert_error(&out, "bad.toml");
    write(d.path(), "neg.toml", "trial_length = -1.0\n");
    let out = pilc(
        d.path(),
        &["run", "--config", "neg.toml", "--plant", "embedded"],
    );
    assert_error(&out, "trial_length");
}

#[test]
fn malformed_reference_csv() {
    let d = tempfile::tempdir().unwrap();
    write(d.path(), "r.csv", "t,r\n0,0\n0.001,abc\n");
    write(
        d.path(),
        "c.toml",
        "[references.mine]\nkind = \"csv\"\npath = \"r.csv\"\n[[schedule]]\nreference = \"mine\"\ntrials = 2\n",
    );
    let out = pilc(
        d.path(),
        &["run", "--config", "c.toml", "--plant", "embedded"],
    );
    assert_error(&out, "r.csv:3");
}

#[test]
fn rank_deficient_reference_keeps_a_complete_summary() {
    let d = tempfile::tempdir().unwrap();
    write(
        d.path(),
        "z.toml",
        "methods = [\"prop-pilc\"]\n[references.zero]\nkind = \"cosines\"\nt_end = 2.0\nterms = []\n[[schedule]]\nreference = \"zero\"\ntrials = 3\n",
    );
    let out = pilc(
        d.path(),
        &[
            "run", "--config", "z.toml", "--plant", "embedded", "--out", "o",
        ],
    );
    assert_error(&out, "rank-deficient");
    let text = std::fs::read_to_string(d.path().join("o/summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["completed"], false);
    assert!(v["error"].as_str().unwrap().contains("rank-deficient"));
    assert_no_temporaries(d.path());
}

#[test]
fn diverging_run_stops_with_the_trial_and_time() {
    let d = tempfile::tempdir().unwrap();
    write(
        d.path(),
        "t.toml",
        "divergence_bound = 1e-7\nmethods = [\"s-ilc\"]\n",
    );
    let out = pilc(
        d.path(),
        &[
            "run", "--config", "t.toml", "--plant", "embedded", "--out", "o",
        ],
    );
    assert_error(&out, "divergence bound");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("trial 1") && stderr.contains("t = "),
        "{stderr}"
    );
    assert_no_temporaries(d.path());
}

#[test]
fn unknown_method_and_case() {
    let d = tempfile::tempdir().unwrap();
    let out = pilc(
        d.path(),
        &["run", "--methods", "x-ilc", "--plant", "embedded"],
    );
    assert_error(&out, "x-ilc");
    let out = pilc(d.path(), &["run", "--case", "7", "--plant", "embedded"]);
    assert_error(&out, "case 7");
}

#[test]
fn design_prints_the_convergence_figure() {
    let d = tempfile::tempdir().unwrap();
    let out = pilc(d.path(), &["design"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text
        .lines()
        .find(|l| l.starts_with("Convergence (eq. 12)"))
        .expect("eq. 12 line");
    let value: f64 = line
        .split("= ")
        .nth(1)
        .unwrap()
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    // docs/protocol.md: 0.0223 for the defaults (the design's own test pins it to +-0.001).
    assert!((value - 0.0223).abs() < 1e-3, "{line}");
}

#[test]
fn short_run_writes_summary_and_csv() {
    let d = tempfile::tempdir().unwrap();
    let out = pilc(
        d.path(),
        &[
            "run", "--case", "2", "--trials", "2", "--plant", "embedded", "--out", "o", "-q",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("o/summary.json")).unwrap())
            .unwrap();
    assert_eq!(v["case"], "case2");
    assert_eq!(v["completed"], true);
    let trials = v["methods"]["prop-pilc"]["trials"].as_array().unwrap();
    assert_eq!(trials.len(), 2);
    assert_eq!(trials[1]["theta_applied"], trials[0]["theta_next"]);
    assert!(v["methods"]["s-ilc"]["trials"][0]["theta_next"].is_null());
    let csv = std::fs::read_to_string(d.path().join("o/prop-pilc/trial02.csv")).unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        "t_s,r_m,x_m,e_m,f_A,i_A,T_f_Nm,comp_A"
    );
    assert_eq!(csv.lines().count(), 3002);
    assert_no_temporaries(d.path());
}

/// The packaged FMU with its output `x` renamed: the learner must name what is missing.
#[test]
fn fmu_without_the_needed_variables() {
    use std::io::{Read, Write};
    let src = common::packaged_fmu();
    let d = tempfile::tempdir().unwrap();
    let mut archive = zip::ZipArchive::new(std::fs::File::open(&src).unwrap()).unwrap();
    let dst = d.path().join("renamed.fmu");
    let mut out = zip::ZipWriter::new(std::fs::File::create(&dst).unwrap());
    for k in 0..archive.len() {
        let mut file = archive.by_index(k).unwrap();
        let name = file.name().unwrap().to_string();
        let mut bytes = Vec::new();
        file.read_to_end(&mut bytes).unwrap();
        if name == "modelDescription.xml" {
            let xml = String::from_utf8(bytes).unwrap();
            assert!(xml.contains("name=\"x\""));
            bytes = xml.replace("name=\"x\"", "name=\"position\"").into_bytes();
        }
        out.start_file(
            name,
            zip::write::SimpleFileOptions::default().unix_permissions(0o755),
        )
        .unwrap();
        out.write_all(&bytes).unwrap();
    }
    out.finish().unwrap();
    let out = pilc(d.path(), &["run", "--fmu", "renamed.fmu", "--out", "o"]);
    assert_error(&out, "no variable `x`");
}

#[test]
fn toml_errors_name_the_line_and_column() {
    let d = tempfile::tempdir().unwrap();
    write(
        d.path(),
        "bad.toml",
        "name = \"x\"\ntrial_length = \"long\"\n",
    );
    let out = pilc(d.path(), &["run", "--config", "bad.toml"]);
    assert_error(&out, "bad.toml:2:16:");
}

#[test]
fn a_reference_in_mm_for_m_is_refused_unless_forced() {
    let d = tempfile::tempdir().unwrap();
    write(
        d.path(),
        "mm.toml",
        "[references.big]\nkind = \"cosines\"\nt_end = 2.0\nterms = [{ amplitude_m = 5.0, freq_hz = 1.0 }]\n[[schedule]]\nreference = \"big\"\ntrials = 1\n",
    );
    let out = pilc(
        d.path(),
        &["run", "--config", "mm.toml", "--plant", "embedded"],
    );
    assert_error(&out, "reference `big` needs");
    assert!(String::from_utf8_lossy(&out.stderr).contains("current_limit = 10 A"));
    assert!(
        !d.path().join("out").exists(),
        "refused before anything ran"
    );
}

#[test]
fn a_convergence_figure_near_1_warns_with_its_digits() {
    let d = tempfile::tempdir().unwrap();
    write(
        d.path(),
        "q0.toml",
        "methods = [\"s-ilc\"]\n[design]\nn_q = 0\n",
    );
    let out = pilc(
        d.path(),
        &[
            "run", "--config", "q0.toml", "--plant", "embedded", "--trials", "1", "-q",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("warning: the convergence figure"),
        "{stderr}"
    );
    assert!(!stdout.contains("= 1.0000"), "{stdout}");
    assert!(stdout.contains("= 0.99999"), "{stdout}");
}

/// Every command's help is wrapped: no line wider than 100 columns when not on a terminal (clap
/// wraps to the terminal's width on one, at most 100).
#[test]
fn help_lines_are_wrapped() {
    let d = tempfile::tempdir().unwrap();
    let top = pilc(d.path(), &["--help"]);
    assert!(top.status.success());
    let text = String::from_utf8_lossy(&top.stdout).to_string();
    // The commands as the top-level help lists them.
    let commands: Vec<String> = text
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        // A command's line; a wrapped description continues further in.
        .filter(|l| !l[2..].starts_with(' '))
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|c| c != "help")
        .collect();
    assert!(commands.len() >= 8, "{commands:?}");
    for c in std::iter::once(None).chain(commands.iter().map(Some)) {
        let args: Vec<&str> = c
            .map(String::as_str)
            .into_iter()
            .chain(["--help"])
            .collect();
        let out = pilc(d.path(), &args);
        assert!(out.status.success(), "{args:?}");
        for line in String::from_utf8_lossy(&out.stdout).lines() {
            assert!(line.chars().count() <= 100, "{args:?}: {line}");
        }
    }
}
