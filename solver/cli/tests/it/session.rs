//! `pilc init`, `pilc step`, `pilc feedforward` on the command line: what they write, and on bad
//! input one `error:` line, a non-zero exit and the session exactly as it was.

use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};
use std::time::Instant;

use pilc::closed_loop::run_closed_loop;
use pilc::config::Method;
use pilc::plant::EmbeddedPlant;
use pilc::session::{feedforward_rel, Session};

use crate::{assert_error, assert_ok, pilc, pilc_in};

/// Every file under `dir` with its bytes, and every folder, sorted.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Option<Vec<u8>>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(dir).unwrap().to_path_buf();
            if p.is_dir() {
                out.push((rel, None));
                stack.push(p);
            } else {
                out.push((rel, Some(std::fs::read(&p).unwrap())));
            }
        }
    }
    out.sort();
    out
}

/// Names in `dir` (not recursive) that only a running pilc may leave.
fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-") || n.ends_with(".lock") || n.contains(".old-"))
        .collect()
}

/// The machine: the embedded model runs trial `j` of `method` from the session's file; writes
/// `t_s,x_m` (and the extra `columns` given as (name, values)) to `out`.
fn measure(session_dir: &Path, j: usize, method: Method, out: &Path) -> Vec<f64> {
    let session = Session::open(session_dir).unwrap();
    let text = std::fs::read_to_string(session_dir.join(feedforward_rel(j, method))).unwrap();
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
        csv += &format!("{t:?},{x:?}\n");
    }
    std::fs::write(out, csv).unwrap();
    s.x
}

/// A session of `methods` in `root/s` with `trials` steps done; returns its folder.
fn session(root: &Path, methods: &str, trials: usize) -> PathBuf {
    assert_ok(&pilc(
        root,
        &["init", "--case", "1", "--methods", methods, "--out", "s"],
    ));
    let dir = root.join("s");
    for j in 1..=trials {
        step_all(root, &dir, j, &[]);
    }
    dir
}

/// Measures trial `j` of every method and runs `pilc step` (with `extra` arguments).
fn step_all(root: &Path, dir: &Path, j: usize, extra: &[&str]) -> Output {
    let methods = Session::open(dir).unwrap().state.config.methods.clone();
    let mut args = vec!["step".to_string(), "s".into(), "--no-report".into()];
    for m in methods {
        let file = root.join(format!("m{j:02}-{}.csv", m.name()));
        measure(dir, j, m, &file);
        args.push("--measured".into());
        args.push(format!("{}={}", m.name(), file.display()));
    }
    args.extend(extra.iter().map(|s| s.to_string()));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = pilc(root, &args);
    assert_ok(&o);
    o
}

#[test]
fn init_writes_the_files_of_trial_one() {
    let d = tempfile::tempdir().unwrap();
    let o = pilc(d.path(), &["init", "--case", "2", "--out", "s"]);
    assert_ok(&o);
    let s = d.path().join("s");
    for m in ["s-ilc", "conv-pilc", "prop-pilc"] {
        let text = std::fs::read_to_string(s.join(format!("trial01/{m}.csv"))).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "t_s,r_m,f_A");
        assert_eq!(lines.len(), 3002, "header and N+1 rows");
        assert_eq!(lines[3001].split(',').next().unwrap(), "3.0");
    }
    let c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(s.join("controller.json")).unwrap()).unwrap();
    assert_eq!(c["ts_s"], 0.001);
    assert_eq!(c["num"].as_array().unwrap().len(), 3);
    assert_eq!(c["den"][0], 1.0);
    assert!(s.join("session.json").is_file() && s.join("theta.json").is_file());
    assert!(leftovers(d.path()).is_empty());
    // An existing folder is refused, and kept.
    let before = snapshot(&s);
    let o = pilc(d.path(), &["init", "--out", "s"]);
    assert_error(&o, "already exists");
    assert_eq!(snapshot(&s), before);
    assert_ok(&pilc(
        d.path(),
        &["init", "--out", "s", "--overwrite", "--methods", "s-ilc"],
    ));
    assert!(!s.join("trial01/prop-pilc.csv").exists());
}

#[test]
fn step_writes_the_next_trial_summary_and_report() {
    let d = tempfile::tempdir().unwrap();
    let dir = session(d.path(), "s-ilc,prop-pilc", 1);
    // With the report this time.
    let mut args = vec!["step".to_string(), "s".into()];
    for m in [Method::SIlc, Method::PropPilc] {
        let file = d.path().join(format!("r-{}.csv", m.name()));
        measure(&dir, 2, m, &file);
        args.extend([
            "--measured".into(),
            format!("{}={}", m.name(), file.display()),
        ]);
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = pilc(d.path(), &args);
    assert_ok(&o);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("    2  ref1   prop-pilc"), "{out}");
    for f in [
        "trial03/s-ilc.csv",
        "trial03/prop-pilc.csv",
        "s-ilc/trial01.csv",
        "prop-pilc/trial02.csv",
        "summary.json",
        "report.html",
        "figures/fig12a.png",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    assert!(leftovers(d.path()).is_empty(), "{:?}", leftovers(d.path()));
    // `pilc report` accepts the session as a run folder.
    assert_ok(&pilc(d.path(), &["report", "s"]));
    // The same schema as `pilc run`: the one summary type reads it.
    let f = pilc::run_folder::RunFolder::open(&dir).unwrap();
    assert_eq!(f.summary.trials(Method::PropPilc).len(), 2);
}

#[test]
fn bad_measured_files_are_refused_and_change_nothing() {
    let d = tempfile::tempdir().unwrap();
    let root = d.path();
    let dir = session(root, "s-ilc,prop-pilc", 1);
    let good_s = root.join("good-s.csv");
    let good_p = root.join("good-p.csv");
    let x = measure(&dir, 2, Method::SIlc, &good_s);
    measure(&dir, 2, Method::PropPilc, &good_p);
    let write = |name: &str, text: String| {
        let p = root.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let rows = |f: &dyn Fn(usize, f64) -> String| -> String {
        x.iter().enumerate().map(|(k, &x)| f(k, x)).collect()
    };
    let t = |k: usize| k as f64 * 1e-3;
    let header = write(
        "header.csv",
        "time,x\n".to_string() + &rows(&|k, x| format!("{:?},{x:?}\n", t(k))),
    );
    let nan = write(
        "nan.csv",
        "t_s,x_m\n".to_string()
            + &rows(&|k, x| {
                if k == 1500 {
                    format!("{:?},NaN\n", t(k))
                } else {
                    format!("{:?},{x:?}\n", t(k))
                }
            }),
    );
    let short = write(
        "short.csv",
        "t_s,x_m\n".to_string()
            + &rows(&|k, x| {
                if k < 3000 {
                    format!("{:?},{x:?}\n", t(k))
                } else {
                    String::new()
                }
            }),
    );
    let grid = write(
        "grid.csv",
        "t_s,x_m\n".to_string() + &rows(&|k, x| format!("{:?},{x:?}\n", 2.0 * t(k))),
    );
    // The machine echoes the feedforward: trial 2's of s-ilc given as prop-pilc's.
    let f_s: Vec<String> = std::fs::read_to_string(dir.join("trial02/s-ilc.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap().to_string())
        .collect();
    let echo = write(
        "echo.csv",
        "t_s,x_m,f_A\n".to_string() + &rows(&|k, x| format!("{:?},{x:?},{}\n", t(k), f_s[k])),
    );
    let trial1 = root.join("m01-prop-pilc.csv");
    let gs = format!("s-ilc={}", good_s.display());
    let gp = format!("prop-pilc={}", good_p.display());
    let arg = |m: &str, p: &Path| format!("{m}={}", p.display());
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![gs.clone(), arg("prop-pilc", &header)],
            "the header must be `t_s,x_m`",
        ),
        (
            vec![gs.clone(), arg("prop-pilc", &nan)],
            "line 1502: x_m = NaN is not finite",
        ),
        (
            vec![gs.clone(), arg("prop-pilc", &short)],
            "3000 rows of data, but trial 2 has 3001 samples",
        ),
        (
            vec![gs.clone(), arg("prop-pilc", &grid)],
            "line 3: t_s = 0.002 s is off the trial's time grid",
        ),
        (
            vec![gs.clone(), arg("prop-pilc", &echo)],
            "this file belongs to another trial or method",
        ),
        (
            vec![gs.clone(), arg("prop-pilc", &trial1)],
            "the file learned as trial 1 of prop-pilc",
        ),
        (
            vec![gs.clone(), arg("prop-pilc", &good_s)],
            "one file belongs to the other method",
        ),
        (vec![gs.clone()], "missing: prop-pilc"),
        (
            vec![gs.clone(), gp.clone(), arg("conv-pilc", &good_p)],
            "does not learn conv-pilc",
        ),
        (
            vec![gs.clone(), gs.clone(), gp.clone()],
            "names s-ilc twice",
        ),
        (
            vec![gs.clone(), "prop-pilc".into()],
            "expected <method>=FILE",
        ),
        (
            vec![gs.clone(), arg("prop-pilc", &root.join("none.csv"))],
            "none.csv: cannot read it",
        ),
    ];
    let before = snapshot(&dir);
    for (measured, needle) in cases {
        let mut args = vec!["step", "s"];
        for m in &measured {
            args.extend(["--measured", m]);
        }
        let o = pilc(root, &args);
        assert_error(&o, needle);
        assert_eq!(snapshot(&dir), before, "{needle}: the session changed");
        assert!(
            leftovers(root).is_empty(),
            "{needle}: {:?}",
            leftovers(root)
        );
    }
    let o = pilc(
        root,
        &[
            "step",
            "s",
            "--measured",
            &gs,
            "--measured",
            &gp,
            "--reference",
            "refX",
        ],
    );
    assert_error(&o, "--reference refX: unknown reference");
    assert_eq!(snapshot(&dir), before);
    // Not a session.
    let o = pilc(root, &["step", "nowhere", "--measured", &gs]);
    assert_error(&o, "nowhere is not a pilc session: no such folder");
    std::fs::create_dir(root.join("empty")).unwrap();
    let o = pilc(root, &["step", "empty", "--measured", &gs]);
    assert_error(&o, "is not a pilc session: it has no session.json");
    assert!(leftovers(root).is_empty());
    // A feedforward file changed behind pilc's back.
    let ff = dir.join("trial02/prop-pilc.csv");
    let text = std::fs::read_to_string(&ff).unwrap();
    std::fs::write(
        &ff,
        text.replacen("t_s,r_m,f_A\n0.0,0.0,", "t_s,r_m,f_A\n0.0,0.0,1", 1),
    )
    .unwrap();
    let o = pilc(root, &["step", "s", "--measured", &gs, "--measured", &gp]);
    assert_error(&o, "trial02/prop-pilc.csv: changed since pilc wrote it");
    std::fs::write(&ff, text).unwrap();
    // The good files still learn.
    assert_ok(&pilc(
        root,
        &[
            "step",
            "s",
            "--no-report",
            "--measured",
            &gs,
            "--measured",
            &gp,
        ],
    ));
    // ... and once only.
    let o = pilc(root, &["step", "s", "--measured", &gs, "--measured", &gp]);
    assert_error(&o, "the file learned as trial 2 of s-ilc");
}

#[test]
fn feedforward_for_any_reference() {
    let d = tempfile::tempdir().unwrap();
    let root = d.path();
    let dir = session(root, "prop-pilc,s-ilc", 2);
    let o = pilc(
        root,
        &["feedforward", "s", "--reference", "ref2", "--out", "f.csv"],
    );
    assert_ok(&o);
    let text = std::fs::read_to_string(root.join("f.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "t_s,r_m,f_A");
    assert_eq!(lines.len(), 3002);
    // theta of the last trial applied to ref2 is what trial 3 would apply, had it run ref2.
    let session = Session::open(&dir).unwrap();
    let (name, r) = session.reference("ref2").unwrap();
    let (_, f) = session
        .feedforward_for(Method::PropPilc, &name, &r)
        .unwrap();
    for (line, f) in lines[1..].iter().zip(&f) {
        let v: f64 = line.rsplit(',').next().unwrap().parse().unwrap();
        assert_eq!(v.to_bits(), f.to_bits());
    }
    let peak = f.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(
        peak > 3.0,
        "the learned friction feedforward is there: {peak}"
    );
    // The default reference is the next trial's: the trial file's f.
    assert_ok(&pilc(root, &["feedforward", "s", "--out", "g.csv"]));
    assert_eq!(
        std::fs::read(root.join("g.csv")).unwrap(),
        std::fs::read(dir.join("trial03/prop-pilc.csv")).unwrap()
    );
    // A CSV reference over its own span.
    let mut table = String::from("t,r\n");
    for k in 0..=1500 {
        let t = k as f64 * 1e-3;
        table += &format!("{t},{}\n", 1e-3 * (std::f64::consts::PI * t).sin().powi(2));
    }
    std::fs::write(root.join("r.csv"), table).unwrap();
    assert_ok(&pilc(
        root,
        &["feedforward", "s", "--reference", "r.csv", "--out", "h.csv"],
    ));
    assert_eq!(
        std::fs::read_to_string(root.join("h.csv"))
            .unwrap()
            .lines()
            .count(),
        1502
    );
    // Errors.
    assert_error(
        &pilc(root, &["feedforward", "s", "--out", "f.csv"]),
        "f.csv already exists",
    );
    assert_error(
        &pilc(
            root,
            &["feedforward", "s", "--method", "s-ilc", "--out", "x.csv"],
        ),
        "s-ilc learns a signal for one reference, not parameters",
    );
    assert_error(
        &pilc(
            root,
            &[
                "feedforward",
                "s",
                "--method",
                "conv-pilc",
                "--out",
                "x.csv",
            ],
        ),
        "the session does not learn conv-pilc",
    );
    assert_error(
        &pilc(
            root,
            &["feedforward", "s", "--reference", "nope", "--out", "x.csv"],
        ),
        "unknown reference `nope`",
    );
    assert!(!root.join("x.csv").exists());
}

#[test]
fn the_figures_folder_is_the_reports() {
    assert_eq!(
        pilc::run_folder::REPORT_FIGURES_DIR,
        pilc_report::FIGURES_DIR
    );
}

/// A step stopped by a real signal at any moment leaves the session as it was or as the step
/// made it, never between; SIGINT and SIGTERM leave no temporary file, and after SIGKILL the
/// next step clears what the killed one left.
#[test]
fn a_signal_during_a_step_leaves_the_old_or_the_new_session() {
    let d = tempfile::tempdir().unwrap();
    let root = d.path();
    let dir = session(root, "s-ilc,prop-pilc", 1);
    let measured: Vec<String> = [Method::SIlc, Method::PropPilc]
        .iter()
        .map(|&m| {
            let file = root.join(format!("t2-{}.csv", m.name()));
            measure(&dir, 2, m, &file);
            format!("{}={}", m.name(), file.display())
        })
        .collect();
    let before = snapshot(&dir);
    // How long a whole step (with its report) takes here.
    let copy = root.join("copy");
    std::fs::create_dir(&copy).unwrap();
    for (rel, bytes) in &before {
        let p = copy.join(rel);
        match bytes {
            None => std::fs::create_dir_all(&p).unwrap(),
            Some(b) => std::fs::write(&p, b).unwrap(),
        }
    }
    let args = |folder: &str| {
        let mut a = vec!["step".to_string(), folder.to_string()];
        for m in &measured {
            a.extend(["--measured".to_string(), m.clone()]);
        }
        a
    };
    let clock = Instant::now();
    assert_ok(&pilc(
        root,
        &args("copy").iter().map(String::as_str).collect::<Vec<_>>(),
    ));
    let whole = clock.elapsed();
    let after = snapshot(&copy);
    let state = |snap: &[(PathBuf, Option<Vec<u8>>)]| -> Vec<u8> {
        snap.iter()
            .find(|(p, _)| p == Path::new("session.json"))
            .and_then(|(_, b)| b.clone())
            .unwrap()
    };
    let (mut saw_old, mut saw_new) = (false, false);
    for (k, sig) in [libc::SIGINT, libc::SIGTERM, libc::SIGKILL]
        .into_iter()
        .cycle()
        .take(12)
        .enumerate()
    {
        let delay = whole.mul_f64(k as f64 / 10.0);
        let mut child = pilc_in(root)
            .args(args("s"))
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(delay);
        // SAFETY: kill(2) on our own child with a valid signal number.
        unsafe { libc::kill(child.id() as libc::pid_t, sig) };
        let status = child.wait().unwrap();
        let now = snapshot(&dir);
        let old = now == before;
        let new = state(&now) != state(&before);
        assert!(
            old || new,
            "{delay:?} signal {sig}: neither the old nor a new session"
        );
        // Whichever it is, it is whole: it opens, and its files match its summary.
        let s = Session::open(&dir).unwrap();
        if new {
            assert_eq!(s.state.next_trial, 3, "{delay:?}");
            pilc::run_folder::RunFolder::open(&dir).unwrap();
            let paths = |snap: &[(PathBuf, Option<Vec<u8>>)]| -> Vec<PathBuf> {
                snap.iter().map(|(p, _)| p.clone()).collect()
            };
            assert_eq!(
                paths(&now),
                paths(&after),
                "{delay:?}: the files of a whole step"
            );
            saw_new = true;
            // Back to the old session for the next round.
            let _ = std::fs::remove_dir_all(&dir);
            std::fs::create_dir(&dir).unwrap();
            for (rel, bytes) in &before {
                let p = dir.join(rel);
                match bytes {
                    None => std::fs::create_dir_all(&p).unwrap(),
                    Some(b) => std::fs::write(&p, b).unwrap(),
                }
            }
        } else {
            saw_old = true;
        }
        if sig != libc::SIGKILL {
            assert!(
                leftovers(root).is_empty(),
                "{delay:?} signal {sig} ({status}): {:?}",
                leftovers(root)
            );
        }
    }
    assert!(saw_old, "no signal came early enough to stop a step");
    // The next step clears what a killed one left, and learns.
    assert_ok(&pilc(
        root,
        &args("s").iter().map(String::as_str).collect::<Vec<_>>(),
    ));
    assert!(leftovers(root).is_empty(), "{:?}", leftovers(root));
    eprintln!("signals found the old session: {saw_old}, a new one: {saw_new}");
}
