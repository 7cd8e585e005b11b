//! The blocked QR of the least squares (`pilc::lsq`) against one whole Householder QR: on the
//! regressors of Cases 1-3, from real closed-loop trials, and on an ill-conditioned one.

use nalgebra::{DMatrix, DVector};
use pilc::basis::{feedforward, BasisSet};
use pilc::closed_loop::run_closed_loop;
use pilc::config::Config;
use pilc::design::Design;
use pilc::estimator::motion_rows;
use pilc::lsq::{least_squares, LsOptions};
use pilc::plant::EmbeddedPlant;

/// Deterministic uniform numbers in [-1, 1) (64-bit LCG, Knuth's constants).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// The unbounded solution as pilc computed it before the blocked QR: the column-scaled A copied
/// whole into a matrix and reduced by one Householder QR (nalgebra), then R y = c. Kept as the
/// reference the blocked QR must agree with.
fn householder_whole(cols: &[Vec<f64>], b: &[f64], mask: Option<&[bool]>) -> (Vec<f64>, f64) {
    let rows: Vec<usize> = (0..b.len())
        .filter(|&k| mask.is_none_or(|m| m[k]))
        .collect();
    let p = cols.len();
    let mut a = DMatrix::from_fn(rows.len(), p, |j, i| cols[i][rows[j]]);
    let mut bv = DVector::from_fn(rows.len(), |j, _| b[rows[j]]);
    let col_norm: Vec<f64> = (0..p).map(|i| a.column(i).norm()).collect();
    for (i, nrm) in col_norm.iter().enumerate() {
        a.column_mut(i).unscale_mut(*nrm);
    }
    let b_norm = bv.norm();
    bv.unscale_mut(b_norm);
    let qr = a.qr();
    qr.q_tr_mul(&mut bv);
    let r = qr.r();
    let y = r
        .solve_upper_triangular(&bv.rows(0, p).into_owned())
        .unwrap();
    let sv = r.singular_values();
    let cond = sv.max() / sv.min();
    let theta = (0..p).map(|i| y[i] * b_norm / col_norm[i]).collect();
    (theta, cond)
}

/// Largest |x - y| / |y| over the components.
fn max_rel(x: &[f64], y: &[f64]) -> f64 {
    x.iter()
        .zip(y)
        .map(|(a, b)| ((a - b) / b).abs())
        .fold(0.0, f64::max)
}

/// The least squares pilc solves in Cases 1-3, from real trials: for each reference of the
/// three cases, one closed-loop trial on the embedded plant with the nominal feedforward, then
/// A = S_n P_n Psi and b = S_n P_n Q(f + L e), both bases, with and without the estimator
/// options. The blocked QR agrees with one whole Householder QR to 1e-10 relative (the bound
/// the least squares is held to); both are backward stable, so they differ by a small multiple of cond * eps.
#[test]
fn agrees_with_one_householder_qr_on_the_three_cases() {
    let mut worst: f64 = 0.0;
    for case in 1..=3 {
        let config = Config::case(case).unwrap();
        let design = Design::new(&config.nominal, &config.design).unwrap();
        let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
        for phase in &config.schedule {
            let sig = config
                .reference(&phase.reference)
                .unwrap()
                .sample(config.design.ts, config.n_samples())
                .unwrap();
            for basis in [BasisSet::conventional(), BasisSet::proposed()] {
                let psi = basis.columns(&sig, config.x_mu).unwrap();
                let nominal = [10.0, 70.0, 4.0];
                let f = feedforward(&psi, &nominal[..basis.len()]);
                let s = run_closed_loop(&mut plant, &design, &sig.r, f, 0.05).unwrap();
                let le = design.apply_l(&s.e);
                let sum: Vec<f64> = s.f.iter().zip(&le).map(|(a, b)| a + b).collect();
                let b = design.apply_sp(&design.apply_q(&sum));
                for filtered in [false, true] {
                    let cols: Vec<Vec<f64>> = psi
                        .iter()
                        .map(|c| match filtered {
                            true => design.apply_sp(&design.apply_q(c)),
                            false => design.apply_sp(c),
                        })
                        .collect();
                    for rows in [None, Some(motion_rows(&sig.r_dot))] {
                        let opts = LsOptions {
                            rows: rows.clone(),
                            ..Default::default()
                        };
                        let e = least_squares(&cols, &b, &opts).unwrap();
                        let (theta, cond) = householder_whole(&cols, &b, rows.as_deref());
                        let at = format!("case {case} {} {basis}", phase.reference);
                        let dev = max_rel(&e.theta, &theta);
                        assert!(dev <= 1e-10, "{at}: {:?} vs {theta:?} ({dev:e})", e.theta);
                        assert!(((e.cond - cond) / cond).abs() <= 1e-10, "{at}: cond");
                        worst = worst.max(dev);
                    }
                }
            }
        }
    }
    eprintln!("largest deviation from one whole Householder QR: {worst:e}");
}

/// An ill-conditioned regressor (two nearly parallel columns, scaled condition number ~2e5,
/// with columns of very different scales and a residual): the blocked QR agrees with one
/// whole Householder QR to 1e-10 relative (measured: 2e-11; at a condition number of 2e6 the
/// two differ by 1.3e-10, as cond * eps allows).
#[test]
fn agrees_with_one_householder_qr_when_ill_conditioned() {
    let m = 100_000;
    let mut rng = Lcg(11);
    let t: Vec<f64> = (0..m).map(|k| k as f64 / m as f64).collect();
    let c0: Vec<f64> = t.iter().map(|t| (6.0 * t).sin()).collect();
    let c1: Vec<f64> = t
        .iter()
        .zip(&c0)
        .map(|(t, c)| 1e3 * (c + 1e-5 * (40.0 * t).cos()))
        .collect();
    let c2: Vec<f64> = (0..m).map(|_| 1e-4 * rng.next()).collect();
    let theta = [2.0, -1e-3, 5e3];
    let b: Vec<f64> = (0..m)
        .map(|k| theta[0] * c0[k] + theta[1] * c1[k] + theta[2] * c2[k] + 1e-9 * rng.next())
        .collect();
    let cols = vec![c0, c1, c2];
    let e = least_squares(&cols, &b, &LsOptions::default()).unwrap();
    let (whole, cond) = householder_whole(&cols, &b, None);
    eprintln!(
        "ill-conditioned: cond {:.3e}, blocked {:?}, whole {whole:?}, deviation {:e}",
        e.cond,
        e.theta,
        max_rel(&e.theta, &whole)
    );
    assert!(
        cond > 1e5,
        "the test needs an ill-conditioned regressor: {cond:e}"
    );
    assert!(max_rel(&e.theta, &whole) <= 1e-10);
    assert!(((e.cond - cond) / cond).abs() <= 1e-10);
}
