//! `pilc bench`: the learning update's cost against trial length, beside the same update done with
//! dense lifted matrices, and a whole Case 1 run. Figures are medians of repeated runs measured
//! side by side in one process.

use std::time::Instant;

use nalgebra::{DMatrix, DVector};

use std::path::Path;

use pilc::basis::{self, Basis};
use pilc::config::Config;
use pilc::design::Design;
use pilc::lsq::{self, LsOptions};
use pilc::plant::{EmbeddedPlant, FmuPlant, Plant};
use pilc::reference::{CosTerm, RefSignal, Reference};
use pilc::schedule::run_schedule;

use crate::run::packaged_fmu;
use crate::Failure;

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

/// Peak resident memory of this process [bytes] (VmHWM), where the OS reports it.
fn peak_rss() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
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

/// One learning update of both kinds with the O(N) filters: S-ILC step and P-ILC least squares.
fn update_filters(d: &Design, p: &Problem, psi: &[Vec<f64>]) -> f64 {
    let le = d.apply_l(&p.e);
    let sum: Vec<f64> = p.f.iter().zip(&le).map(|(a, b)| a + b).collect();
    let f_tilde = d.apply_q(&sum);
    let cols: Vec<Vec<f64>> = psi.iter().map(|c| d.apply_sp(c)).collect();
    let b = d.apply_sp(&f_tilde);
    let est = lsq::least_squares(&cols, &b, &LsOptions::default()).expect("bench LS");
    est.theta[0]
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

struct Lifted {
    l: DMatrix<f64>,
    q: DMatrix<f64>,
    sp: DMatrix<f64>,
}

/// The same update as `update_filters` with dense lifted matrices, as in eq. (8) and (23b).
fn update_lifted(m: &Lifted, p: &Problem, psi: &DMatrix<f64>) -> f64 {
    let e = DVector::from_column_slice(&p.e);
    let f = DVector::from_column_slice(&p.f);
    let f_tilde = &m.q * (f + &m.l * e);
    let a = &m.sp * psi;
    let b = &m.sp * f_tilde;
    let theta = a.svd(true, true).solve(&b, 1e-14).expect("lifted LS");
    theta[0]
}

/// `pilc bench [--fmu PATH]`: Case 1 timed through the FMU (the packaged one by default) when
/// it exists, and through the embedded model.
pub fn cmd_bench(fmu: Option<&Path>) -> Result<(), Failure> {
    let config = Config::case(1).expect("case 1");
    let fmu_path = fmu.map(Path::to_path_buf).unwrap_or_else(packaged_fmu);
    let mut embedded = EmbeddedPlant::new(&config.plant)?;
    let mut plants: Vec<(&str, &mut dyn Plant)> = vec![("embedded", &mut embedded)];
    let mut fmu_plant;
    if fmu_path.is_file() {
        fmu_plant = FmuPlant::load(&fmu_path, &config.plant, config.trial_length)?;
        plants.insert(0, ("FMU", &mut fmu_plant));
    } else {
        eprintln!(
            "note: {} not found; Case 1 timed on the embedded model only",
            fmu_path.display()
        );
    }
    print!("{}", measure(&config, &mut plants)?);
    Ok(())
}

/// Runs the benchmark and returns the report text.
fn measure(
    config: &Config,
    case1_plants: &mut [(&str, &mut dyn Plant)],
) -> Result<String, Failure> {
    let design = Design::new(&config.nominal, &config.design)?;
    let ts = config.design.ts;
    let mut out = String::from(
        "learning update (S-ILC step + P-ILC least squares), median wall time\n\
         N          O(N) filters     dense lifted (build once / per update, memory)\n",
    );
    // The O(N) path first, so that the peak memory figure is its own.
    let mut rows = Vec::new();
    for &(n, reps) in &[
        (3_000usize, 101usize),
        (10_000, 41),
        (100_000, 11),
        (1_000_000, 5),
    ] {
        let p = problem(n, ts);
        let psi = basis::regressor(Basis::Proposed, &p.r_sig, config.x_mu);
        let t = time_median(reps, || {
            std::hint::black_box(update_filters(&design, &p, &psi));
        });
        rows.push((n, t, p, psi));
    }
    let peak = peak_rss();
    for (n, t_filters, p, psi) in &rows {
        let n = *n;
        let mut line = format!("{n:<10} {:>10.3} ms", t_filters * 1e3);
        if n <= 10_000 {
            let n1 = n + 1;
            let t0 = Instant::now();
            let m = Lifted {
                l: lifted(n1, |u| design.apply_l(u)),
                q: lifted(n1, |u| design.apply_q(u)),
                sp: lifted(n1, |u| design.apply_sp(u)),
            };
            let build = t0.elapsed().as_secs_f64();
            let psi_m = DMatrix::from_fn(n1, psi.len(), |i, j| psi[j][i]);
            let t_lifted = time_median(if n <= 3_000 { 5 } else { 3 }, || {
                std::hint::black_box(update_lifted(&m, p, &psi_m));
            });
            let theta_f = update_filters(&design, p, psi);
            let theta_l = update_lifted(&m, p, &psi_m);
            line += &format!(
                "     {:>8.3} s / {:>9.3} ms, {:>6.0} MB  ({:.0}x slower; theta_1 agrees to {:.1e})",
                build,
                t_lifted * 1e3,
                3.0 * (n1 * n1 * 8) as f64 / 1e6,
                t_lifted / t_filters,
                ((theta_f - theta_l) / theta_l).abs()
            );
        }
        out += &line;
        out.push('\n');
    }
    if let Some(b) = peak {
        out += &format!(
            "peak resident memory of the O(N) path up to N = 1e6 (whole process): {:.0} MB\n",
            b as f64 / 1e6
        );
    }
    out += "\nwhole Case 1 (3 methods x 10 trials x 3001 steps), median of 3 runs\n";
    for (name, plant) in case1_plants.iter_mut() {
        let mut err = None;
        let t = time_median(3, || {
            if let Err(e) = run_schedule(config, &mut **plant, |_| {}) {
                err = Some(e);
            }
        });
        if let Some(e) = err {
            return Err(e.into());
        }
        out += &format!("{name:<10} {:>8.3} s\n", t);
    }
    if let Some((_, plant)) = case1_plants.first_mut() {
        out += &report_timing(config, &mut **plant)?;
    }
    Ok(out)
}

/// Writing Case 1's results (what `--no-report` still does) beside writing its report.
fn report_timing(config: &Config, plant: &mut dyn Plant) -> Result<String, Failure> {
    let output = run_schedule(config, plant, |_| {})?;
    let dir = std::env::temp_dir().join(format!("pilc-bench-report-{}", std::process::id()));
    let mut err: Option<Failure> = None;
    let t_results = time_median(3, || {
        if let Err(e) = output.write(&dir) {
            err = Some(e.into());
        }
    });
    let mut report = |threads| {
        let opts = pilc_report::ReportOptions {
            threads,
            ..Default::default()
        };
        time_median(5, || {
            if let Err(e) = pilc_report::write_report_with(&dir, &opts) {
                err = Some(e.into());
            }
        })
    };
    // The anchor: the same report drawn on one thread.
    let (t_report, t_report_1) = (report(0), report(1));
    let _ = std::fs::remove_dir_all(&dir);
    if let Some(e) = err {
        return Err(e);
    }
    Ok(format!(
        "\nCase 1 output, median of 3 (plotting runs after the trials, never during them)\n\
         summary.json + trial CSVs (also with --no-report) {t_results:>8.3} s\n\
         report.html + 8 figures, SVG and 2x PNG (median of 5) {:>6.1} ms  (target 30 ms; \
         one thread {:.1} ms)\n",
        t_report * 1e3,
        t_report_1 * 1e3
    ))
}
