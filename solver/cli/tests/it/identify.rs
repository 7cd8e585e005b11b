//! `pilc identify` as a user runs it: the folder it writes, `pilc run --config` on the
//! nominal model it wrote, and what a failure leaves. Needs `cargo xtask fmu` first.

use std::path::Path;

use crate::{common, pilc};

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn first_line(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string()
}

#[test]
fn identify_then_run_with_the_written_nominal_model() {
    let d = tempfile::tempdir().unwrap();
    let fmu = common::packaged_fmu();
    let fmu = fmu.to_str().unwrap();
    let out = pilc(d.path(), &["identify", "--fmu", fmu, "--out", "id"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let dir = d.path().join("id");
    for f in [
        "identified.json",
        "nominal.toml",
        "frf.csv",
        "friction.csv",
        "frf_experiment.csv",
        "friction_experiment.csv",
        "fig04.svg",
        "fig04.png",
        "fig05.svg",
        "fig05.png",
        "report.html",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let id = json(&dir.join("identified.json"));
    for key in ["m_A_s2_per_m", "c_A_s_per_m", "coulomb_A", "x_region_m"] {
        assert!(id[key].is_f64(), "{key} is {}", id[key]);
    }
    for key in [
        "m_std_A_s2_per_m",
        "c_std_A_s_per_m",
        "coulomb_std_A",
        "x_region_std_m",
    ] {
        assert!(id[key].is_f64(), "{key} is {}", id[key]);
    }
    assert_eq!(id["completed"], true);
    // The ideal stage is rigid: no mode; eq. (12) on its measured response stays below 1.
    assert!(id["resonance"].is_null(), "{}", id["resonance"]);
    let measured = id["convergence_measured"]["max_gain"].as_f64().unwrap();
    assert!(measured < 1.0, "{measured}");
    assert!(first_line(&dir.join("frf.csv")).starts_with("f_Hz,magnitude_m_per_A,phase_deg"));
    assert_eq!(
        first_line(&dir.join("friction.csv")),
        "t_s,x_m,i_A,friction_A,T_f_Nm"
    );
    let page = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(page.contains("fig04.svg") && page.contains("fig05.svg"));
    // The second command of "Your own axis": a run on the identified model.
    let run = pilc(
        d.path(),
        &[
            "run",
            "--fmu",
            fmu,
            "--config",
            "id/nominal.toml",
            "--trials",
            "2",
            "--no-report",
            "--out",
            "run",
        ],
    );
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let summary = json(&d.path().join("run/summary.json"));
    // nominal.toml points at identified.json: the run evaluates eq. (12) on it too, with the
    // design on the identified model, as the identification did.
    let on_run = summary["convergence"]["measured"]["max_gain"]
        .as_f64()
        .unwrap();
    assert!(
        (on_run - measured).abs() <= 1e-12 * measured,
        "{on_run} vs {measured}"
    );
    let nominal = &summary["settings"]["nominal"];
    let m = id["m_A_s2_per_m"].as_f64().unwrap();
    // K_T = R = 1 (not given): J is m itself, to the last digit written.
    assert_eq!(nominal["J"].as_f64().unwrap(), m);
    assert_eq!(nominal["K_T"].as_f64().unwrap(), 1.0);
    assert_eq!(
        summary["settings"]["x_mu"].as_f64().unwrap(),
        id["x_mu_m"].as_f64().unwrap()
    );
    // The output folder holds one identification: a second one is refused, --overwrite
    // replaces it whole.
    let again = pilc(d.path(), &["identify", "--fmu", fmu, "--out", "id"]);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("already exists"));
}

#[test]
fn a_diverging_identification_keeps_what_was_measured() {
    let d = tempfile::tempdir().unwrap();
    // 1000 times the plant's inertia and viscosity: the FRF controller gets 1000 times the
    // gain the plant needs.
    std::fs::write(
        d.path().join("bad.toml"),
        "[nominal]\nJ = 15.0\nD = 100.0\n",
    )
    .unwrap();
    let fmu = common::packaged_fmu();
    let out = pilc(
        d.path(),
        &[
            "identify",
            "--fmu",
            fmu.to_str().unwrap(),
            "--config",
            "bad.toml",
            "--out",
            "id",
        ],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "{stderr}");
    assert!(errors[0].contains("divergence bound"), "{}", errors[0]);
    let dir = d.path().join("id");
    let id = json(&dir.join("identified.json"));
    assert_eq!(id["completed"], false);
    assert!(id["error"].as_str().unwrap().contains("divergence bound"));
    assert!(id["m_A_s2_per_m"].is_null());
    assert!(
        dir.join("frf_experiment.csv").is_file(),
        "the samples are kept"
    );
    assert!(!dir.join("nominal.toml").exists(), "no model to write");
    assert!(dir.join("report.html").is_file());
}

/// Your own axis end to end, as the README's "Your own axis" does it: FeedAxis.fmu (C,
/// other names, mm, no FMU state, steps of at most 0.5 ms) identified through the packaged
/// FMU, then Case 1 on the nominal model it wrote. Identification: within 2 % (10 % for
/// region 1) and, because the simulation is noise-free and the fitted model is the
/// exact ZOH of the axis between reversals, 1e-6 for m, c and T_c/K_T and 0.5 % for region 1
/// (its tanh law reaches 95 % after `presliding` = 8 um by construction). The run: claims 1-3
/// with the protocol's thresholds, and no true theta (the FMU does not report one).
#[test]
fn own_axis_from_identify_to_the_claims() {
    let d = tempfile::tempdir().unwrap();
    let fmu = common::artefact(
        "FEED_AXIS_FMU",
        "fmu/fixtures/FeedAxis.fmu",
        "run `bash tests/c-axis-fmu/build.sh` first",
    );
    let fmu = fmu.to_str().unwrap();
    std::fs::write(
        d.path().join("axis.toml"),
        "[plant]\nsubsteps = 2\n\n[plant.variables]\ncurrent = \"drive.iq\"\n\
         position = \"table.position\"\nfriction = \"table.friction\"\n",
    )
    .unwrap();
    let out = pilc(
        d.path(),
        &[
            "identify",
            "--fmu",
            fmu,
            "--config",
            "axis.toml",
            "--out",
            "id",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let id = json(&d.path().join("id/identified.json"));
    let r = 10e-3 / (2.0 * std::f64::consts::PI);
    for (key, want, goal, tight) in [
        ("m_A_s2_per_m", 0.012 / (r * 0.9), 0.02, 1e-6),
        ("c_A_s_per_m", 0.15 / (r * 0.9), 0.02, 1e-6),
        ("coulomb_A", 2.5 / 0.9, 0.02, 1e-6),
        ("x_region_m", 8e-6, 0.10, 5e-3),
    ] {
        let e = (id[key].as_f64().unwrap() - want) / want;
        assert!(e.abs() <= goal && e.abs() <= tight, "{key}: {e:+.3e}");
    }
    let run = pilc(
        d.path(),
        &[
            "run",
            "--fmu",
            fmu,
            "--config",
            "id/nominal.toml",
            "--out",
            "run",
            "--quiet",
        ],
    );
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = std::fs::read_to_string(d.path().join("run/summary.json")).unwrap();
    let summary: pilc::run_folder::Summary = serde_json::from_str(&text).unwrap();
    assert!(summary.completed, "{:?}", summary.error);
    assert_eq!(summary.theta_true, None);
    assert_eq!(
        summary.plant.fmu.as_ref().unwrap().reset,
        Some(pilc::plant::ResetStrategy::Reset)
    );
    let trials = pilc::claims::ClaimTrials::of(&summary);
    assert_eq!(
        (trials.before, trials.after, trials.last),
        (5, 6, 10),
        "Case 1"
    );
    assert_eq!(
        pilc::claims::claim_1(&summary, trials),
        Some(true),
        "claim 1"
    );
    assert_eq!(
        pilc::claims::claim_2(&summary, trials),
        Some(true),
        "claim 2"
    );
    assert_eq!(
        pilc::claims::claim_3(&summary, trials),
        Some(true),
        "claim 3"
    );
    assert!(d.path().join("run/report.html").is_file());
}

/// A `measured_frf` that is not there, or not an identification, stops the run before its
/// first trial with one `error:` line naming the file.
#[test]
fn a_bad_measured_frf_is_one_error() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(
        d.path().join("missing.toml"),
        "measured_frf = \"nope.json\"\n",
    )
    .unwrap();
    std::fs::write(d.path().join("other.json"), "{\"a\": 1}").unwrap();
    std::fs::write(
        d.path().join("other.toml"),
        "measured_frf = \"other.json\"\n",
    )
    .unwrap();
    for (config, why) in [
        ("missing.toml", "nope.json"),
        ("other.toml", "not an identified.json"),
    ] {
        let out = pilc(
            d.path(),
            &[
                "run",
                "--config",
                config,
                "--trials",
                "1",
                "--no-report",
                "--out",
                "run",
            ],
        );
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines.len(), 1, "{err}");
        assert!(
            lines[0].starts_with("error: ") && lines[0].contains(why),
            "{err}"
        );
        assert!(!d.path().join("run").exists());
    }
}
