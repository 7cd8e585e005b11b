//! The learning update: pilc's O(N) update at N = 3e3 to 1e6 against numpy and scipy doing the
//! same, its peak memory at 1e6, and the same update with dense lifted matrices at 3e3.

use std::time::Instant;

use nalgebra::{DMatrix, DVector};

use pilc::basis::BasisSet;
use pilc::config::Config;
use pilc::design::Design;
use pilc::learner::pilc_update;
use pilc::reference::{CosTerm, RefSignal, Reference};

use crate::measure::{peak_rss, reset_peak_rss, time_median};
use crate::numpy::{numpy_times, NumpyCase};
use crate::table::{mb, ms, row};
use crate::BenchError;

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
    let cols: Vec<&[f64]> = psi.iter().map(Vec::as_slice).collect();
    let est = pilc_update(d, &p.f, &p.e, &cols).expect("bench LS");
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

/// The same update with dense lifted matrices, as eqs. (8) and (23b) are written: the time to
/// build the matrices and the median time of an update [s].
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

/// The largest relative difference of `a` from `b` (infinite for different lengths).
fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    if a.len() != b.len() {
        return f64::INFINITY;
    }
    a.iter()
        .zip(b)
        .map(|(x, y)| ((x - y) / y).abs())
        .fold(0.0, f64::max)
}

/// The learning update's rows of the table.
pub fn learning_update(out: &mut String, config: &Config) -> Result<(), BenchError> {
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
    let cases: Vec<NumpyCase> = sizes
        .iter()
        .zip(&problems)
        .map(|(&(n, reps, _), (p, psi))| NumpyCase {
            n,
            reps,
            e: &p.e,
            f: &p.f,
            psi,
        })
        .collect();
    let numpy = numpy_times(&d, &cases);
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
                    &format!("numpy not run: {}", pilc::error::chain(e)),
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
