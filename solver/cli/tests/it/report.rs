//! `pilc report DIR` rebuilds a run folder's page and figures without running a trial;
//! `pilc run --no-report` skips them.

use pilc_report::FIGURES_DIR;

use crate::pilc;

/// The paper's figures in the paper's order.
const FIGURE_IDS: [&str; 8] = [
    "fig09", "fig10", "fig11", "fig12a", "fig12b", "fig12c-f", "fig12g-i", "fig12j-k",
];

#[test]
fn pilc_report_rebuilds_the_report_and_no_report_skips_it() {
    let d = tempfile::tempdir().unwrap();
    let out = pilc(
        d.path(),
        &[
            "run",
            "--plant",
            "embedded",
            "--trials",
            "2",
            "--methods",
            "prop-pilc",
            "--out",
            "plain",
            "--no-report",
            "-q",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let dir = d.path().join("plain");
    assert!(dir.join("summary.json").is_file());
    assert!(
        !dir.join("report.html").exists(),
        "--no-report writes no page"
    );
    assert!(!dir.join(FIGURES_DIR).exists(), "--no-report draws nothing");

    let summary = std::fs::read(dir.join("summary.json")).unwrap();
    let csv = std::fs::read(dir.join("prop-pilc").join("trial02.csv")).unwrap();
    let out = pilc(d.path(), &["report", "plain"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("report.html"));
    for id in FIGURE_IDS {
        for ext in ["svg", "png"] {
            let f = dir.join(FIGURES_DIR).join(format!("{id}.{ext}"));
            assert!(f.is_file(), "{}", f.display());
        }
    }
    assert!(dir.join("report.html").is_file());
    assert_eq!(
        std::fs::read(dir.join("summary.json")).unwrap(),
        summary,
        "no trial re-run"
    );
    assert_eq!(
        std::fs::read(dir.join("prop-pilc").join("trial02.csv")).unwrap(),
        csv
    );

    // A folder that is not a run: one error line, exit code non-zero, nothing written.
    std::fs::create_dir(d.path().join("empty")).unwrap();
    let out = pilc(d.path(), &["report", "empty"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "{stderr}");
    assert!(errors[0].contains("summary.json"), "{stderr}");
    assert_eq!(
        std::fs::read_dir(d.path().join("empty")).unwrap().count(),
        0
    );
}
