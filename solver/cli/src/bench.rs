//! `pilc bench`: every speed figure of the README beside its anchor, the same work done another
//! way in the same run, and the ratio; medians of repeated runs, measured side by side in one
//! process. Prints a Markdown table (the README's Speed section is a copy of it).
//!
//! Anchors: the learning update done by numpy and scipy (`scripts/bench_numpy.py`, built into
//! this binary and run with the project's `.venv` python: the same filters and the same least
//! squares on the same inputs, checked by comparing theta); the trial loop and whole runs on
//! the embedded model (the same physics without FMI); serial runs (`--jobs 1`).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use nalgebra::{DMatrix, DVector};

use pilc::basis::BasisSet;
use pilc::config::Config;
use pilc::design::Design;
use pilc::learner::{learning_step, sp_least_squares};
use pilc::lsq::LsOptions;
use pilc::plant::{EmbeddedPlant, EmbeddedSource, FmuFile, FmuLog, FmuSource, Plant, PlantSource};
use pilc::reference::{CosTerm, RefSignal, Reference};
use pilc::run_folder::SignalFormat;
use pilc::schedule::{run_parallel, run_schedule};
use pilc::sweep::{Sweep, SweepPlant, SweepSpec};

use crate::run::{cores, packaged_fmu};
use crate::Failure;

/// The numpy anchor, run with the project's python.
const NUMPY_SCRIPT: &str = include_str!("../../../scripts/bench_numpy.py");

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// Median wall time [s] of `reps` calls of `f`.
fn time_median(reps: usize, mut f: impl FnMut()) -> f64 {
    let mut t = Vec::with_capacity(reps);
    for _ in 0..reps {
        let s = Instant::now();
        f();
        t.push(s.elapsed().as_secs_f64());
    }
    median(t)
}

/// Median wall times [s] of `reps` rounds of the alternatives, run in turn within each round so
/// that a change of the machine's load hits them all alike.
fn interleaved(reps: usize, fs: &mut [&mut dyn FnMut()]) -> Vec<f64> {
    let mut t = vec![Vec::with_capacity(reps); fs.len()];
    for _ in 0..reps {
        for (k, f) in fs.iter_mut().enumerate() {
            let s = Instant::now();
            f();
            t[k].push(s.elapsed().as_secs_f64());
        }
    }
    t.into_iter().map(median).collect()
}

/// Peak resident memory of this process [bytes] since the last [`reset_peak_rss`] (VmHWM).
fn peak_rss() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Restarts the peak-memory count from the current resident size (Linux: clear_refs 5).
fn reset_peak_rss() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

fn ms(s: f64) -> String {
    format!("{:.3} ms", s * 1e3)
}

fn mb(b: u64) -> String {
    format!("{:.0} MB", b as f64 / 1e6)
}

/// A table row: what, pilc, anchor, ratio, target.
fn row(out: &mut String, cells: [&str; 5]) {
    out.push_str(&format!("| {} |\n", cells.join(" | ")));
}

/// A test signal of N+1 samples: a reference with several reversals over the whole trial, and a
/// tracking error shaped like a real one.
struct Problem {
    r_sig: RefSignal,
    e: Vec<f64>,
    f: Vec<f64>,
}

fn problem(n: usize, ts: f64) -> Problem {
    let t_end = n as f64 * ts;
    let reference = Reference::Cosines {
        terms: vec![CosTerm {
            amplitude_m: 5e-3,
            freq_hz: 3.0 / t_end,
        }],
        t_end,
    };
    let r_sig = reference.sample(ts, n).expect("bench reference samples");
    let e = r_sig
        .r_dot
        .iter()
        .map(|v| 1e-4 * v.signum() * v.abs().sqrt())
        .collect();
    let f = r_sig.r_ddot.iter().map(|a| 11.0 * a).collect();
    Problem { r_sig, e, f }
}

/// One learning update as the learner does it: the S-ILC step f~ = Q(f + L e) and P-ILC's least
/// squares of S_n P_n f~ on S_n P_n Psi. Returns theta.
fn update(d: &Design, p: &Problem, psi: &[Vec<f64>]) -> Vec<f64> {
    let f_tilde = learning_step(d, &p.f, &p.e);
    let cols: Vec<&[f64]> = psi.iter().map(Vec::as_slice).collect();
    let est = sp_least_squares(d, &cols, &f_tilde, &LsOptions::default()).expect("bench LS");
    est.theta
}

/// The lifted matrix of a linear operator on N+1 samples, column by column.
fn lifted(n1: usize, op: impl Fn(&[f64]) -> Vec<f64>) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(n1, n1);
    let mut unit = vec![0.0; n1];
    for j in 0..n1 {
        unit[j] = 1.0;
        let col = op(&unit);
        m.set_column(j, &DVector::from_vec(col));
        unit[j] = 0.0;
    }
    m
}

/// The same update with dense lifted matrices, as eqs. (8) and (23b) are written.
fn update_lifted(d: &Design, p: &Problem, psi: &[Vec<f64>]) -> (f64, f64) {
    let n1 = p.e.len();
    let t0 = Instant::now();
    let l = lifted(n1, |u| d.apply_l(u));
    let q = lifted(n1, |u| d.apply_q(u));
    let sp = lifted(n1, |u| d.apply_sp(u));
    let build = t0.elapsed().as_secs_f64();
    let psi_m = DMatrix::from_fn(n1, psi.len(), |i, j| psi[j][i]);
    let t = time_median(5, || {
        let e = DVector::from_column_slice(&p.e);
        let f = DVector::from_column_slice(&p.f);
        let f_tilde = &q * (f + &l * e);
        let a = &sp * &psi_m;
        let b = &sp * f_tilde;
        std::hint::black_box(a.svd(true, true).solve(&b, 1e-14).expect("lifted LS"));
    });
    (build, t)
}

/// The python of the project's venv: PILC_PYTHON, else `.venv/bin/python` in the current
/// folder or one above it.
fn python() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("PILC_PYTHON") {
        return Some(PathBuf::from(p));
    }
    let cwd = std::env::current_dir().ok()?;
    cwd.ancestors()
        .map(|d| d.join(".venv/bin/python"))
        .find(|p| p.is_file())
}

fn write_f64(path: &Path, v: &[f64]) -> std::io::Result<()> {
    let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    std::fs::write(path, bytes)
}

/// Design filters as bench_numpy.py reads them: S_n P_n and L in powers of z^-1, Q's taps.
fn design_json(d: &Design, cases: &[(usize, usize, usize)]) -> String {
    let coeffs = |tf: &pilc::design::DiscreteTf| {
        let q = tf.den.degree();
        let d0 = tf.den.lead();
        let b: Vec<f64> = (0..=q)
            .map(|i| tf.num.coeffs().get(q - i).copied().unwrap_or(0.0) / d0)
            .collect();
        let a: Vec<f64> = (0..=q).map(|i| tf.den.coeffs()[q - i] / d0).collect();
        (b, a)
    };
    let (sp_b, sp_a) = coeffs(&d.sp);
    // 1 / prod (1 + a1 z^-1 + a2 z^-2), as one polynomial in z^-1.
    let mut l_den = vec![1.0];
    for s in &d.zpetc.sections {
        let mut next = vec![0.0; l_den.len() + 2];
        for (i, c) in l_den.iter().enumerate() {
            next[i] += c;
            next[i + 1] += c * s[0];
            next[i + 2] += c * s[1];
        }
        l_den = next;
    }
    let cases: Vec<serde_json::Value> = cases
        .iter()
        .map(|&(n, reps, p)| serde_json::json!({"n": n, "reps": reps, "p": p}))
        .collect();
    serde_json::json!({
        "sp_b": sp_b, "sp_a": sp_a,
        "l_advance": d.zpetc.advance, "l_fir": d.zpetc.fir, "l_den": l_den,
        "q_taps": d.q_taps,
        "cases": cases,
    })
    .to_string()
}

/// Runs bench_numpy.py on the inputs of `problems`: per N, (median [s], theta).
fn numpy_times(
    d: &Design,
    problems: &[(usize, usize, &Problem, &[Vec<f64>])],
) -> Result<Vec<(f64, Vec<f64>)>, String> {
    let py =
        python().ok_or("no .venv/bin/python (bash scripts/venv.sh makes it) and no PILC_PYTHON")?;
    let dir = std::env::temp_dir().join(format!("pilc-bench-numpy-{}", std::process::id()));
    let io = |e: std::io::Error| e.to_string();
    std::fs::create_dir_all(&dir).map_err(io)?;
    let result = (|| {
        let mut cases = Vec::new();
        for &(n, reps, p, psi) in problems {
            write_f64(&dir.join(format!("n{n}_e.f64")), &p.e).map_err(io)?;
            write_f64(&dir.join(format!("n{n}_f.f64")), &p.f).map_err(io)?;
            for (i, c) in psi.iter().enumerate() {
                write_f64(&dir.join(format!("n{n}_psi{i}.f64")), c).map_err(io)?;
            }
            cases.push((n, reps, psi.len()));
        }
        std::fs::write(dir.join("design.json"), design_json(d, &cases)).map_err(io)?;
        let script = dir.join("bench_numpy.py");
        std::fs::write(&script, NUMPY_SCRIPT).map_err(io)?;
        // Older OpenBLAS builds need these on some processors and are slowed by them: a
        // current numpy runs without (they are left alone everywhere else). One BLAS thread,
        // as pilc's update has: on a busy machine a second one spins and slows numpy down
        // (1e4 rows: 12 ms with two threads against ~0.5 ms with one), an unfairly easy anchor.
        let out = Command::new(&py)
            .arg(&script)
            .arg(&dir)
            .env_remove("OPENBLAS_CORETYPE")
            .env_remove("OPENBLAS_L2_SIZE")
            .env("OPENBLAS_NUM_THREADS", "1")
            .env("OMP_NUM_THREADS", "1")
            .output()
            .map_err(|e| format!("{}: {e}", py.display()))?;
        if !out.status.success() {
            return Err(format!(
                "bench_numpy.py failed: {}",
                String::from_utf8_lossy(&out.stderr).trim()
            ));
        }
        let text = String::from_utf8_lossy(&out.stdout).to_string();
        text.lines()
            .map(|l| {
                let v: serde_json::Value = serde_json::from_str(l).map_err(|e| e.to_string())?;
                let theta = v["theta"]
                    .as_array()
                    .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
                    .unwrap_or_default();
                Ok((v["median_s"].as_f64().unwrap_or(f64::NAN), theta))
            })
            .collect()
    })();
    let _ = std::fs::remove_dir_all(&dir);
    result
}

fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    if a.len() != b.len() {
        return f64::INFINITY;
    }
    a.iter()
        .zip(b)
        .map(|(x, y)| ((x - y) / y).abs())
        .fold(0.0, f64::max)
}

/// The learning update section.
fn learning_update(out: &mut String, config: &Config) -> Result<(), Failure> {
    let d = Design::new(&config.nominal, &config.design)?;
    let ts = config.design.ts;
    let sizes = [
        (3_000usize, 201usize, 5e-5),
        (10_000, 101, f64::NAN),
        (100_000, 21, f64::NAN),
        (1_000_000, 7, 20e-3),
    ];
    let problems: Vec<(Problem, Vec<Vec<f64>>)> = sizes
        .iter()
        .map(|&(n, _, _)| {
            let p = problem(n, ts);
            let psi = BasisSet::proposed()
                .columns(&p.r_sig, config.x_mu)
                .expect("a built-in reference has every column but a user one");
            (p, psi)
        })
        .collect();
    let mut pilc_t = Vec::new();
    let mut memory = None;
    for (&(n, reps, _), (p, psi)) in sizes.iter().zip(&problems) {
        std::hint::black_box(update(&d, p, psi));
        if n == 1_000_000 && reset_peak_rss() {
            let before = peak_rss();
            std::hint::black_box(update(&d, p, psi));
            memory = before.zip(peak_rss());
        }
        pilc_t.push(time_median(reps, || {
            std::hint::black_box(update(&d, p, psi));
        }));
    }
    let inputs: Vec<(usize, usize, &Problem, &[Vec<f64>])> = sizes
        .iter()
        .zip(&problems)
        .map(|(&(n, reps, _), (p, psi))| (n, reps, p, psi.as_slice()))
        .collect();
    let numpy = numpy_times(&d, &inputs);
    for (k, &(n, _, target)) in sizes.iter().enumerate() {
        let what = format!("learning update (S-ILC step + P-ILC LS), N = {n:.0e}");
        let target = if target.is_nan() {
            ">= 3x".to_string()
        } else {
            format!("<= {}, >= 3x", ms(target))
        };
        match &numpy {
            Ok(np) => {
                let (t_np, theta_np) = &np[k];
                let theta = update(&d, &problems[k].0, &problems[k].1);
                let agree = max_rel(&theta, theta_np);
                row(
                    out,
                    [
                        &what,
                        &ms(pilc_t[k]),
                        &format!("numpy + scipy {} (theta agrees to {agree:.0e})", ms(*t_np)),
                        &format!("{:.1}x faster", t_np / pilc_t[k]),
                        &target,
                    ],
                );
            }
            Err(e) => row(
                out,
                [
                    &what,
                    &ms(pilc_t[k]),
                    &format!("numpy not run: {e}"),
                    "",
                    &target,
                ],
            ),
        }
    }
    if let Some((before, peak)) = memory {
        let inputs = (problems[3].0.e.len() * 8 * 8) as u64;
        row(
            out,
            [
                "memory of the O(N) update at N = 1e6 (peak resident, whole process)",
                &mb(peak),
                &format!("its inputs (e, f, r, r_dot, r_ddot, Psi) {}", mb(inputs)),
                &format!(
                    "{} above the resident size before",
                    mb(peak.saturating_sub(before))
                ),
                "<= 150 MB",
            ],
        );
    }
    // Dense lifted matrices, at the one size where they fit comfortably (O(N^2) memory).
    let (p, psi) = &problems[0];
    let (build, t_lifted) = update_lifted(&d, p, psi);
    let n1 = p.e.len();
    row(
        out,
        [
            "the same update with dense lifted matrices (eqs. 8, 23b), N = 3e3",
            &ms(pilc_t[0]),
            &format!(
                "{} per update ({:.2} s to build, {})",
                ms(t_lifted),
                build,
                mb(3 * (n1 * n1 * 8) as u64)
            ),
            &format!("{:.0}x faster", t_lifted / pilc_t[0]),
            "",
        ],
    );
    Ok(())
}

/// The serial Case 1 run on `plant`, keeping the first error.
fn serial_run<'a>(
    config: &'a Config,
    plant: &'a mut dyn Plant,
    err: &'a std::cell::RefCell<Option<Failure>>,
) -> impl FnMut() + 'a {
    move || {
        if let Err(e) = run_schedule(config, plant, |_| {}) {
            err.borrow_mut().get_or_insert(e.into());
        }
    }
}

/// The parallel Case 1 run on `source` with `jobs` workers, keeping the first error.
fn parallel_run<'a>(
    config: &'a Config,
    source: &'a dyn PlantSource,
    jobs: usize,
    err: &'a std::cell::RefCell<Option<Failure>>,
) -> impl FnMut() + 'a {
    move || {
        if let Err(e) = run_parallel(config, source, jobs, |_| {}, &Default::default()) {
            err.borrow_mut().get_or_insert(e.into());
        }
    }
}

/// Median wall time of `pilc run` (this binary) with `args`, runs of the alternatives
/// interleaved so that a change of load hits all alike.
fn process_times(variants: &[Vec<String>], reps: usize) -> Result<Vec<f64>, Failure> {
    let exe = std::env::current_exe()?;
    let mut times = vec![Vec::new(); variants.len()];
    for _ in 0..reps {
        for (k, args) in variants.iter().enumerate() {
            let t0 = Instant::now();
            let out = Command::new(&exe).args(args).output()?;
            times[k].push(t0.elapsed().as_secs_f64());
            if !out.status.success() {
                return Err(format!(
                    "pilc {}: {}",
                    args.join(" "),
                    String::from_utf8_lossy(&out.stderr).trim()
                )
                .into());
            }
        }
    }
    Ok(times.into_iter().map(median).collect())
}

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// Case 1: the trial loop, the whole run as a process, the outputs, the report.
fn case1(out: &mut String, config: &Config, fmu: &Path, tmp: &Path) -> Result<(), Failure> {
    let file = FmuFile::open(fmu, &config.plant)?;
    let mut emb = EmbeddedPlant::new(&config.plant)?;
    let mut quiet = file.instantiate(config.trial_length, FmuLog::Problems)?;
    let mut loud = file.instantiate(config.trial_length, FmuLog::All)?;
    let err = std::cell::RefCell::new(None);
    let t = interleaved(
        9,
        &mut [
            &mut serial_run(config, &mut emb, &err),
            &mut serial_run(config, &mut quiet, &err),
            &mut serial_run(config, &mut loud, &err),
        ],
    );
    let (t_emb, t_fmu, t_loud) = (t[0], t[1], t[2]);
    drop((quiet, loud));
    row(
        out,
        [
            "Case 1 trial loop through the FMU (30 trials, serial, warning/error log categories)",
            &ms(t_fmu),
            &format!("embedded model {}", ms(t_emb)),
            &format!("{:.2}x", t_fmu / t_emb),
            "<= 1.3x",
        ],
    );
    row(
        out,
        [
            "the same with every log category on (`--fmu-log`)",
            &ms(t_loud),
            &format!("warning/error categories {}", ms(t_fmu)),
            &format!("{:.2}x", t_loud / t_fmu),
            "",
        ],
    );
    let source = FmuSource {
        file: file.clone(),
        stop_time: config.trial_length,
        log: FmuLog::Problems,
    };
    let jobs = cores();
    let embedded = EmbeddedSource(config.plant.clone());
    let t = interleaved(
        9,
        &mut [
            &mut parallel_run(config, &source, jobs, &err),
            &mut parallel_run(config, &embedded, jobs, &err),
        ],
    );
    let (t_par, t_par_emb) = (t[0], t[1]);
    if let Some(e) = err.into_inner() {
        return Err(e);
    }
    row(
        out,
        [
            &format!("Case 1 trial loop through the FMU, methods on {jobs} cores"),
            &ms(t_par),
            &format!(
                "serial {} (embedded on {jobs} cores: {})",
                ms(t_fmu),
                ms(t_par_emb)
            ),
            &format!("{:.2}x speed-up", t_fmu / t_par),
            "",
        ],
    );

    // Whole processes, as a user runs them.
    let dir = tmp.join("run");
    let dir_s = dir.to_string_lossy().to_string();
    let fmu_s = fmu.to_string_lossy().to_string();
    // Each run replaces the last one's folder (an existing --out is refused otherwise).
    let base = [
        "run",
        "--case",
        "1",
        "--quiet",
        "--overwrite",
        "--out",
        &dir_s,
    ];
    let variant = |extra: &[&str]| -> Vec<String> {
        let mut v = strings(&base);
        v.extend(strings(extra));
        v
    };
    let variants = [
        variant(&["--fmu", &fmu_s, "--no-report"]),
        variant(&["--plant", "embedded", "--no-report"]),
        variant(&["--fmu", &fmu_s, "--no-report", "--jobs", "1"]),
        variant(&["--fmu", &fmu_s]),
    ];
    let t = process_times(&variants, 9)?;
    row(
        out,
        [
            "whole `pilc run --case 1 --no-report` through the FMU (process wall time)",
            &ms(t[0]),
            &format!(
                "embedded {}; through the FMU with `--jobs 1` {}",
                ms(t[1]),
                ms(t[2])
            ),
            &format!("{:.2}x embedded", t[0] / t[1]),
            "<= 40 ms",
        ],
    );
    row(
        out,
        [
            "whole `pilc run --case 1` with the report",
            &ms(t[3]),
            &format!("without the report {}", ms(t[0])),
            &format!("{:.2}x", t[3] / t[0]),
            "<= 80 ms",
        ],
    );

    // The outputs of one run.
    let output = run_parallel(config, &source, jobs, |_| {}, &Default::default())?;
    // A fresh folder per format and repetition, as `pilc run` writes into a new folder (into
    // the same one, each write would also free the last one's files); a folder holds the
    // signals of one format only (the report of the CSV one refuses files its summary.json
    // does not name).
    let dir_of = |format: SignalFormat, rep: usize| tmp.join(format!("outputs-{format:?}-{rep}"));
    let out_dir = dir_of(SignalFormat::Csv, 0);
    let err = std::cell::RefCell::new(None::<Failure>);
    let write = |format: SignalFormat| {
        let (output, err) = (&output, &err);
        let mut rep = 0;
        move || {
            if let Err(e) = output.write_as(&dir_of(format, rep), format) {
                err.borrow_mut().get_or_insert(e.into());
            }
            rep += 1;
        }
    };
    let t = interleaved(
        9,
        &mut [
            &mut write(SignalFormat::Csv),
            &mut write(SignalFormat::Parquet),
            &mut write(SignalFormat::None),
        ],
    );
    let (t_csv, t_parquet, t_none) = (t[0], t[1], t[2]);
    let mut err = err.into_inner();
    let mut report = |threads| {
        let opts = pilc_report::ReportOptions {
            threads,
            ..Default::default()
        };
        time_median(5, || {
            if let Err(e) = pilc_report::write_report_with(&out_dir, &opts) {
                err = Some(e.into());
            }
        })
    };
    // The anchor: the same report drawn on one thread.
    let (t_report, t_report_1) = (report(0), report(1));
    if let Some(e) = err {
        return Err(e);
    }
    row(
        out,
        [
            "Case 1 `summary.json` + 30 trial CSVs",
            &ms(t_csv),
            &format!(
                "as Parquet {}; `summary.json` alone {}",
                ms(t_parquet),
                ms(t_none)
            ),
            &format!("{:.2}x Parquet", t_csv / t_parquet),
            "<= 15 ms",
        ],
    );
    row(
        out,
        [
            "Case 1 report (its figures as SVG and 2x PNG, and the page)",
            &ms(t_report),
            &format!(
                "on one thread {}; the run's outputs {}",
                ms(t_report_1),
                ms(t_csv)
            ),
            &format!("{:.2}x one thread", t_report / t_report_1),
            "<= 30 ms",
        ],
    );
    Ok(())
}

/// The machine's load average over the last minute, as /proc/loadavg says.
fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|l| l.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "?".into())
}

/// A sweep of `runs` Case 1 runs (each with its own T_c, so each sets the parameters of its
/// worker's instance again) on `threads` threads, as `pilc sweep` runs it, rows written;
/// its wall time [s].
fn sweep_time(fmu: &Path, dir: &Path, runs: usize, threads: usize) -> Result<f64, Failure> {
    std::fs::create_dir_all(dir)?;
    let spec_path = dir.join("sweep.toml");
    std::fs::write(
        &spec_path,
        format!("case = 1\n[vary]\nT_c = {{ from = 2.4, to = 4.0, count = {runs} }}\n"),
    )?;
    let sweep = Sweep::new(&SweepSpec::from_file(&spec_path)?)?;
    let plants = SweepPlant::fmu(fmu, &sweep.base.plant, FmuLog::Problems)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let out = dir.join("out");
    let t0 = Instant::now();
    let record = pool
        .install(|| sweep.execute(&out, None, false, &plants, &Default::default(), &|_, _| {}))?;
    let t = t0.elapsed().as_secs_f64();
    let table = std::fs::read_to_string(out.join("results.csv"))?;
    let ok_rows = table.lines().filter(|l| l.contains(",ok,")).count();
    if !record.complete || ok_rows != runs * sweep.methods.len() {
        return Err(format!("the bench sweep gave {ok_rows} rows of {}", runs * 3).into());
    }
    Ok(t)
}

/// `pilc sweep` of 1000 Case 1 runs through the FMU on every core, beside 1000 x the trial
/// loop of one `pilc run --jobs 1` (median of 9 before and 9 after); and 100 runs on one
/// thread, the sweep's own cost per run without two threads sharing a busy machine.
fn sweep_runs(out: &mut String, config: &Config, fmu: &Path, tmp: &Path) -> Result<(), Failure> {
    const RUNS: usize = 1000;
    const SERIAL_RUNS: usize = 100;
    let file = FmuFile::open(fmu, &config.plant)?;
    let mut plant = file.instantiate(config.trial_length, FmuLog::Problems)?;
    let err = std::cell::RefCell::new(None);
    let mut loops = Vec::new();
    let mut anchor = |loops: &mut Vec<f64>| {
        let mut once = serial_run(config, &mut plant, &err);
        for _ in 0..9 {
            let t0 = Instant::now();
            once();
            loops.push(t0.elapsed().as_secs_f64());
        }
    };
    anchor(&mut loops);
    let load = load_average();
    let threads = cores();
    let t_sweep = sweep_time(fmu, &tmp.join("sweep"), RUNS, threads)?;
    let t_serial = sweep_time(fmu, &tmp.join("sweep-serial"), SERIAL_RUNS, 1)?;
    anchor(&mut loops);
    if let Some(e) = err.into_inner() {
        return Err(e);
    }
    let t_loop = median(loops);
    let per_run = t_sweep / RUNS as f64;
    let per_serial = t_serial / SERIAL_RUNS as f64;
    row(
        out,
        [
            &format!("{RUNS} Case 1 runs through the FMU (pilc sweep)"),
            &format!(
                "{t_sweep:.1} s on {threads} threads, {} per run (load average {load} before); \
                 on 1 thread {} per run",
                ms(per_run),
                ms(per_serial)
            ),
            &format!(
                "{RUNS} x the trial loop of one `pilc run --jobs 1`: {:.1} s ({} per run)",
                RUNS as f64 * t_loop,
                ms(t_loop)
            ),
            &format!(
                "{:.2}x the anchor; per run on 1 thread {:.2}x the trial loop ({:.2}x on each of \
                 {threads})",
                per_run / t_loop,
                per_serial / t_loop,
                per_run * threads as f64 / t_loop
            ),
            "<= 60 s; per run <= 1.2x",
        ],
    );
    Ok(())
}

/// Long trials: N = 1e6, 3 methods x 2 trials through the FMU on every core, with each signal
/// format; wall time and peak memory of the run and its outputs, in this process.
fn long_trials(out: &mut String, fmu: &Path, tmp: &Path) -> Result<(), Failure> {
    let config = Config::from_toml(include_str!("../../../examples/long.toml"))?;
    let source = FmuSource {
        file: FmuFile::open(fmu, &config.plant)?,
        stop_time: config.trial_length,
        log: FmuLog::Problems,
    };
    let mut measured = Vec::new();
    for (name, format) in [
        ("none", SignalFormat::None),
        ("parquet", SignalFormat::Parquet),
        ("csv", SignalFormat::Csv),
    ] {
        let dir = tmp.join(format!("long-{name}"));
        let reset = reset_peak_rss();
        let t0 = Instant::now();
        let output = run_parallel(&config, &source, cores(), |_| {}, &Default::default())?;
        let t_run = t0.elapsed().as_secs_f64();
        output.write_as(&dir, format)?;
        let t_all = t0.elapsed().as_secs_f64();
        drop(output);
        let size: u64 = walk_size(&dir);
        let _ = std::fs::remove_dir_all(&dir);
        measured.push((name, t_run, t_all, reset.then(peak_rss).flatten(), size));
    }
    for (name, t_run, t_all, peak, size) in &measured {
        row(
            out,
            [
                &format!(
                    "N = 1e6 (1000 s trials), 3 methods x 2 trials through the FMU, `--signals {name}`"
                ),
                &format!("{t_all:.2} s, {}", peak.map_or("?".into(), mb)),
                &format!("trials alone {t_run:.2} s; files {}", mb(*size)),
                &format!("{:.2}x the trials", t_all / t_run),
                "<= 3 s, <= 600 MB",
            ],
        );
    }
    Ok(())
}

fn walk_size(dir: &Path) -> u64 {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    entries
        .flatten()
        .map(|e| match e.metadata() {
            Ok(m) if m.is_dir() => walk_size(&e.path()),
            Ok(m) => m.len(),
            Err(_) => 0,
        })
        .sum()
}

/// `pilc bench [--fmu PATH]`: everything through the FMU (the packaged one by default); the
/// learning update alone when there is none.
/// A part of `pilc bench` (`--only`).
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Part {
    /// The learning update against numpy and scipy, and its memory.
    Update,
    /// Case 1: the trial loop, whole processes, the outputs and the report.
    Case1,
    /// 1000 Case 1 runs through `pilc sweep`.
    Sweep,
    /// Trials of N = 1e6 samples with each signal format.
    Long,
}

pub fn cmd_bench(fmu: Option<&Path>, only: &[Part]) -> Result<(), Failure> {
    let wanted = |p: Part| only.is_empty() || only.contains(&p);
    let config = Config::case(1).expect("case 1");
    let fmu_path = fmu
        .map(Path::to_path_buf)
        .or_else(packaged_fmu)
        .unwrap_or_default();
    // The machine is shared: say how busy it was.
    let load = load_average();
    let mut out = format!(
        "pilc bench: medians, every figure beside its anchor measured in the same run \
         ({} cores, load average {load} at the start)\n\n\
         | what | pilc | anchor | ratio | target |\n|---|---|---|---|---|\n",
        cores()
    );
    if wanted(Part::Update) {
        learning_update(&mut out, &config)?;
    }
    let with_fmu = [Part::Case1, Part::Sweep, Part::Long];
    if with_fmu.iter().any(|&p| wanted(p)) {
        if !fmu_path.is_file() {
            eprintln!(
                "note: {} not found; only the learning update was measured",
                fmu_path.display()
            );
        } else {
            let tmp = std::env::temp_dir().join(format!("pilc-bench-{}", std::process::id()));
            let result = (|| {
                if wanted(Part::Case1) {
                    case1(&mut out, &config, &fmu_path, &tmp)?;
                }
                if wanted(Part::Sweep) {
                    sweep_runs(&mut out, &config, &fmu_path, &tmp)?;
                }
                if wanted(Part::Long) {
                    long_trials(&mut out, &fmu_path, &tmp)?;
                }
                Ok::<(), Failure>(())
            })();
            let _ = std::fs::remove_dir_all(&tmp);
            result?;
        }
    }
    crate::out::say_raw(&out);
    Ok(())
}
