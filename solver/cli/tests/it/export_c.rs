//! `pilc export --c`: C99 that reproduces `pilc feedforward`. Compiled with
//! `gcc -std=c99 -Wall -Wextra -Werror -pedantic`; the object file of the default lists calls
//! nothing (no library, no allocation), that of a list with periodic terms only sin and cos; on
//! ref1..ref6 its f[k] equals pilc's within 1e-12 A (the requirement; the same operations in the
//! same order give the same bits, and the test reports the largest difference; the list with
//! jerk and periodic terms is checked bit for bit).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use pilc::closed_loop::run_closed_loop;
use pilc::plant::EmbeddedPlant;
use pilc::reference::Reference;
use pilc::session::{feedforward_rel, Session};

use crate::{ok, pilc};

/// A Case 1 session of `methods` with `trials` trials learned from the embedded model.
fn learned_session(root: &Path, methods: &str, trials: usize) -> PathBuf {
    learned_session_with(root, methods, trials, &[])
}

/// The same, with more `pilc init` arguments (`--config FILE`, which stands for `--case 1`).
fn learned_session_with(root: &Path, methods: &str, trials: usize, more: &[&str]) -> PathBuf {
    let mut args = vec!["init", "--methods", methods, "--out", "s"];
    if more.is_empty() {
        args.extend(["--case", "1"]);
    }
    args.extend(more);
    ok(pilc(root, &args));
    let dir = root.join("s");
    for j in 1..=trials {
        let session = Session::open(&dir).unwrap();
        let mut args = vec!["step".to_string(), "s".into(), "--no-report".into()];
        for &m in &session.state.config.methods {
            let text = std::fs::read_to_string(dir.join(feedforward_rel(j, m))).unwrap();
            let (mut r, mut f) = (Vec::new(), Vec::new());
            for l in text.lines().skip(1) {
                let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
                r.push(v[1]);
                f.push(v[2]);
            }
            let mut plant = EmbeddedPlant::new(&session.config().plant).unwrap();
            let s = run_closed_loop(&mut plant, session.design(), &r, f, 1.0).unwrap();
            let mut csv = String::from("t_s,x_m\n");
            for (t, x) in s.t.iter().zip(&s.x) {
                let _ = writeln!(csv, "{t:?},{x:?}");
            }
            let file = root.join(format!("m{j}-{}.csv", m.name()));
            std::fs::write(&file, csv).unwrap();
            args.extend([
                "--measured".into(),
                format!("{}={}", m.name(), file.display()),
            ]);
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        ok(pilc(root, &args));
    }
    dir
}

const GCC: [&str; 6] = [
    "-std=c99",
    "-Wall",
    "-Wextra",
    "-Werror",
    "-pedantic",
    "-O2",
];

/// Reads `r r_dot r_ddot` per line from argv[1], prints f[k] with 17 digits.
const HARNESS: &str = r#"#include <stdio.h>
#include <stdlib.h>
#include "pilc_feedforward.h"

int main(int argc, char **argv)
{
    static double r[100000], v[100000], a[100000];
    double peak = 0.0;
    size_t n = 0, k;
    pilc_ff_state s;
    FILE *in;
    if (argc != 2 || (in = fopen(argv[1], "r")) == NULL) {
        return 2;
    }
    while (n < 100000 && fscanf(in, "%lf %lf %lf", &r[n], &v[n], &a[n]) == 3) {
        double speed = v[n] < 0.0 ? -v[n] : v[n];
        peak = speed > peak ? speed : peak;
        n++;
    }
    fclose(in);
    pilc_ff_init(&s, PILC_FF_REST_REL_TOL * peak);
    for (k = 0; k < n; k++) {
        printf("%.17g\n", pilc_ff_step(&s, r[k], v[k], a[k]));
    }
    return 0;
}
"#;

fn gcc(dir: &Path, args: &[&str]) -> Output {
    Command::new("gcc")
        .args(GCC)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("gcc runs")
}

/// Reads `r r_dot r_ddot r_dddot` per line from argv[1], prints f[k] with 17 digits: the
/// harness of a list with the jerk.
const HARNESS_JERK: &str = r#"#include <stdio.h>
#include <stdlib.h>
#include "pilc_feedforward.h"

int main(int argc, char **argv)
{
    static double r[100000], v[100000], a[100000], j[100000];
    double peak = 0.0;
    size_t n = 0, k;
    pilc_ff_state s;
    FILE *in;
    if (argc != 2 || (in = fopen(argv[1], "r")) == NULL) {
        return 2;
    }
    while (n < 100000 && fscanf(in, "%lf %lf %lf %lf", &r[n], &v[n], &a[n], &j[n]) == 4) {
        double speed = v[n] < 0.0 ? -v[n] : v[n];
        peak = speed > peak ? speed : peak;
        n++;
    }
    fclose(in);
    pilc_ff_init(&s, PILC_FF_REST_REL_TOL * peak);
    for (k = 0; k < n; k++) {
        printf("%.17g\n", pilc_ff_step(&s, r[k], v[k], a[k], j[k]));
    }
    return 0;
}
"#;

/// Compiles the export in `c_dir` with the harness; returns the executable.
fn build(c_dir: &Path) -> PathBuf {
    build_with(c_dir, HARNESS, &[])
}

/// Compiles the export with `harness`; `libm` lists the only symbols it may call (sin, cos, or
/// sincos, which gcc -O2 makes of the two on one argument).
fn build_with(c_dir: &Path, harness: &str, libm: &[&str]) -> PathBuf {
    std::fs::write(c_dir.join("harness.c"), harness).unwrap();
    ok(gcc(
        c_dir,
        &["-c", "pilc_feedforward.c", "-o", "pilc_feedforward.o"],
    ));
    // Dependency-free and allocation-free: the object refers to no symbol it does not define.
    let nm = ok(Command::new("nm")
        .args(["-u", "pilc_feedforward.o"])
        .current_dir(c_dir)
        .output()
        .unwrap());
    let undefined: Vec<String> = String::from_utf8_lossy(&nm.stdout)
        .split_whitespace()
        .filter(|w| *w != "U")
        .map(str::to_string)
        .collect();
    assert!(
        undefined.iter().all(|u| libm.contains(&u.as_str())),
        "undefined symbols {undefined:?}, allowed {libm:?}"
    );
    ok(gcc(
        c_dir,
        &["harness.c", "pilc_feedforward.o", "-o", "harness", "-lm"],
    ));
    c_dir.join("harness")
}

fn parse_f(csv: &str) -> Vec<f64> {
    csv.lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect()
}

fn check_method(root: &Path, method: &str, c_dir: &str) {
    check_export(root, method, c_dir, List::Plain);
}

/// What a list asks of the harness and the object.
#[derive(Clone, Copy, PartialEq)]
enum List {
    /// r_ddot, r_dot, b_rf: no library call.
    Plain,
    /// With the jerk and periodic terms: an r_dddot input, sin/cos, bitwise.
    Jerk,
    /// With b_dahl and periodic terms: exp, sin/cos, bitwise.
    Math,
}

/// A Prop. P-ILC session learned with the basis list `bases` (a `[bases]` value), exported
/// into `c_dir` and checked by [`check_export`]; returns the header written.
fn export_list(root: &Path, bases: &str, c_dir: &str, list: List) -> String {
    std::fs::write(
        root.join("bases.toml"),
        format!(
            "schedule = [{{ reference = \"ref2\", trials = 5 }}]\n[bases]\nprop-pilc = {bases}\n"
        ),
    )
    .unwrap();
    learned_session_with(root, "prop-pilc", 3, &["--config", "bases.toml"]);
    check_export(root, "prop-pilc", c_dir, list);
    std::fs::read_to_string(root.join(c_dir).join("pilc_feedforward.h")).unwrap()
}

/// Exports `method` into `c_dir`, runs it on ref1..ref6 and compares with `pilc feedforward`.
fn check_export(root: &Path, method: &str, c_dir: &str, list: List) {
    let jerk_list = list == List::Jerk;
    ok(pilc(
        root,
        &["export", "s", "--method", method, "--c", c_dir],
    ));
    let c_dir = root.join(c_dir);
    let harness = match list {
        List::Jerk => build_with(&c_dir, HARNESS_JERK, &["cos", "sin", "sincos"]),
        List::Math => build_with(&c_dir, HARNESS, &["exp", "cos", "sin", "sincos"]),
        List::Plain => build(&c_dir),
    };
    let session = Session::open(&root.join("s")).unwrap();
    let ts = session.config().design.ts;
    let n = session.config().n_samples();
    let mut worst: f64 = 0.0;
    for k in 1..=6 {
        let name = format!("ref{k}");
        let sig = Reference::builtin(k).unwrap().sample(ts, n).unwrap();
        let mut input = String::new();
        for i in 0..sig.len() {
            let _ = write!(
                input,
                "{:?} {:?} {:?}",
                sig.r[i], sig.r_dot[i], sig.r_ddot[i]
            );
            let _ = match jerk_list {
                true => writeln!(input, " {:?}", sig.r_dddot[i]),
                false => writeln!(input),
            };
        }
        let file = root.join(format!("{name}.txt"));
        std::fs::write(&file, input).unwrap();
        let out = ok(Command::new(&harness).arg(&file).output().unwrap());
        let c_f: Vec<f64> = String::from_utf8_lossy(&out.stdout)
            .lines()
            .map(|l| l.parse().unwrap())
            .collect();
        let ff = format!("{method}-{name}.csv");
        ok(pilc(
            root,
            &[
                "feedforward",
                "s",
                "--method",
                method,
                "--reference",
                &name,
                "--out",
                &ff,
            ],
        ));
        let pilc_f = parse_f(&std::fs::read_to_string(root.join(&ff)).unwrap());
        assert_eq!(c_f.len(), pilc_f.len(), "{name}");
        let diff = c_f
            .iter()
            .zip(&pilc_f)
            .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            diff <= 1e-12,
            "{method} {name}: C and pilc differ by {diff:e} A"
        );
        if list != List::Plain {
            let same = c_f
                .iter()
                .zip(&pilc_f)
                .all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same, "{method} {name}: C and pilc differ in the last bits");
        }
        let peak = pilc_f.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(
            peak > 0.01,
            "{method} {name}: a learned feedforward, not zero ({peak})"
        );
        worst = worst.max(diff);
    }
    eprintln!("{method}: largest |f_C - f_pilc| over ref1..ref6: {worst:e} A");
}

#[test]
fn c_export_reproduces_pilc_feedforward() {
    let d = tempfile::tempdir().unwrap();
    let root = d.path();
    learned_session(root, "prop-pilc,conv-pilc", 3);
    check_method(root, "prop-pilc", "c-prop");
    check_method(root, "conv-pilc", "c-conv");
    // The header says what the numbers are.
    let h = std::fs::read_to_string(root.join("c-prop/pilc_feedforward.h")).unwrap();
    for needle in [
        "J/(R K_T) [A s^2/m]",
        "D/(R K_T) [A s/m]",
        "T_c/K_T [A]",
        "#define PILC_FF_X_MU 5e-6",
        "theta estimated from trial 3",
    ] {
        assert!(h.contains(needle), "{needle}");
    }
}

/// A list with the jerk and the periodic friction terms (and a b_rf of its own x_mu): the C
/// export computes every term causally and equals `pilc feedforward` bit for bit.
#[test]
fn c_export_of_a_list_with_jerk_and_periodic_terms() {
    let d = tempfile::tempdir().unwrap();
    let root = d.path();
    // On Ref. 1 (one cosine) the jerk is -w^2 r_dot: not identifiable; Ref. 2 (the schedule
    // of export_list) separates them.
    let h = export_list(
        root,
        "[\"r_ddot\", \"r_dot\", \"b_rf\", \"r_dddot\", \
         { fn = \"b_rf_sin\", lambda = 2e-3, x_mu = 1e-5 }, { fn = \"b_rf_cos\", lambda = 2e-3 }]",
        "c-list",
        List::Jerk,
    );
    for needle in [
        "#define PILC_FF_N_THETA 6",
        "k_jerk [A s^3/m]: r_dddot",
        "k_rf_sin [A]: b_rf_sin",
        "#define PILC_FF_LAMBDA_5 0.002",
        "#define PILC_FF_X_MU_5 0.00001",
        "#define PILC_FF_X_MU_6 5e-6",
        "double r_ddot, double r_dddot);",
    ] {
        assert!(h.contains(needle), "{needle}\n{h}");
    }
    // The controller FMU computes r_ddot, r_dot and one b_rf only: refused before anything
    // is written.
    let o = pilc(
        root,
        &[
            "export",
            "s",
            "--c",
            "c2",
            "--fmu",
            "o.fmu",
            "--template",
            "no.fmu",
        ],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains(
            "PilcController.fmu computes the bases [r_ddot, r_dot] and [r_ddot, r_dot, b_rf] only"
        ),
        "{err}"
    );
    assert!(!root.join("c2").exists() && !root.join("o.fmu").exists());
}

/// The Dahl-shaped friction term with its own region width next to a periodic one: exp, sin
/// of the C library, bit for bit against `pilc feedforward`.
#[test]
fn c_export_of_b_dahl() {
    let d = tempfile::tempdir().unwrap();
    let root = d.path();
    let h = export_list(
        root,
        "[\"r_ddot\", \"r_dot\", { fn = \"b_dahl\", x_region = 8e-6 }, \
         { fn = \"b_rf_sin\", lambda = 2e-3 }]",
        "c-dahl",
        List::Math,
    );
    let (x_e, x_0) = pilc::basis::dahl_constants(8e-6);
    for needle in [
        "T_c/K_T [A]: b_dahl".to_string(),
        format!("#define PILC_FF_X_E_3 {}", zmij::Buffer::new().format(x_e)),
        format!("#define PILC_FF_X_0_3 {}", zmij::Buffer::new().format(x_0)),
    ] {
        assert!(h.contains(&needle), "{needle}\n{h}");
    }
}

#[test]
fn c_files_of_two_exports_do_not_compile_together() {
    let d = tempfile::tempdir().unwrap();
    let root = d.path();
    learned_session(root, "prop-pilc", 1);
    ok(pilc(root, &["export", "s", "--c", "a"]));
    let o = pilc(root, &["export", "s", "--c", "a"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("already exists"));
    ok(pilc(
        root,
        &["export", "s", "--method", "prop-pilc", "--c", "b"],
    ));
    // The same session and trial: the same export.
    assert_eq!(
        std::fs::read(root.join("a/pilc_feedforward.h")).unwrap(),
        std::fs::read(root.join("b/pilc_feedforward.h")).unwrap()
    );
    // Other numbers (a new session: theta = 0) make another export, and mixing the files of
    // two exports is a compile error.
    ok(pilc(
        root,
        &[
            "init",
            "--case",
            "1",
            "--methods",
            "prop-pilc",
            "--out",
            "s",
            "--overwrite",
        ],
    ));
    ok(pilc(root, &["export", "s", "--c", "b", "--overwrite"]));
    std::fs::copy(
        root.join("a/pilc_feedforward.c"),
        root.join("b/pilc_feedforward.c"),
    )
    .unwrap();
    let o = gcc(&root.join("b"), &["-c", "pilc_feedforward.c", "-o", "x.o"]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("come from different exports"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = pilc(root, &["export", "s", "--method", "s-ilc", "--c", "c"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("does not learn s-ilc"));
    // An FMU that cannot be made stops the export before the C files are written.
    let o = pilc(
        root,
        &[
            "export",
            "s",
            "--c",
            "c",
            "--fmu",
            "o.fmu",
            "--template",
            "no.fmu",
        ],
    );
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--template no.fmu: no such file"));
    assert!(!root.join("c").exists() && !root.join("o.fmu").exists());
}
