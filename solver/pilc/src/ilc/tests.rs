//! The O(N) updates against the dense lifted formulas on Case 1 data (N + 1 = 3001 samples).

use nalgebra::{DMatrix, DVector};

use super::*;
use crate::config::{Config, Method};
use crate::learner::Learner;
use crate::plant::EmbeddedPlant;

/// Relative agreement the O(N) recursions must reach with the dense solves: both are backward
/// stable, and the dense normal equations of norm-optimal ILC have a condition number of about
/// sigma_max(G)^2 / rho_df ~ 1e5 at the default weights, so ~1e-11 is what round-off leaves.
const TOL: f64 = 1e-9;

/// Trial 2 of S-ILC on Case 1, embedded plant: (design, f, e), f nonzero.
fn case1_trial2() -> (crate::design::Design, Vec<f64>, Vec<f64>) {
    let mut c = Config::case(1).unwrap();
    c.methods = vec![Method::SIlc];
    c.set_total_trials(2);
    let mut learner = Learner::new(c.clone()).unwrap();
    let mut plant = EmbeddedPlant::new(&c.plant).unwrap();
    learner.run_trial(&mut plant).unwrap();
    let t = learner.run_trial(&mut plant).unwrap().remove(0);
    (learner.design().clone(), t.series.f, t.series.e)
}

/// The lifted G: lower-triangular Toeplitz of the TF's impulse response (by long division).
fn lifted(tf: &crate::design::DiscreteTf, n1: usize) -> DMatrix<f64> {
    let (k0, h) = tf.impulse_response(n1);
    assert!(k0 >= 0);
    let mut g = DMatrix::zeros(n1, n1);
    for j in 0..n1 {
        for i in j + k0 as usize..n1 {
            g[(i, j)] = h[i - j - k0 as usize];
        }
    }
    g
}

fn rel(a: &[f64], b: &DVector<f64>) -> f64 {
    let d: f64 = a.iter().zip(b.iter()).map(|(x, y)| (x - y).powi(2)).sum();
    (d / b.norm_squared()).sqrt()
}

#[test]
fn norm_optimal_and_gradient_equal_the_dense_lifted_formulas() {
    let (design, f, e) = case1_trial2();
    let n1 = f.len();
    assert_eq!(n1, 3001);
    let g = lifted(&design.sp, n1);
    let gt = g.transpose();
    let gtg = &gt * &g;
    let (fv, ev) = (
        DVector::from_column_slice(&f),
        DVector::from_column_slice(&e),
    );
    let gte = &gt * &ev;

    for (rho_f, rho_df) in [(0.0, 1e-14), (1e-13, 1e-14), (0.0, 1e-11)] {
        let no = NormOptimal::new(&design.sp, n1, rho_f, rho_df);
        let df = no.delta(&f, &e);
        let a = &gtg + DMatrix::identity(n1, n1) * (rho_f + rho_df);
        let want = a.cholesky().unwrap().solve(&(&gte - &fv * rho_f));
        let r = rel(&df, &want);
        assert!(
            r <= TOL,
            "rho_f {rho_f}, rho_df {rho_df}: relative difference {r:.3e}"
        );
    }

    let sm = sigma_max_squared(&design.sp, n1);
    assert!(sm.converged, "{sm:?}");
    let dense = gtg.symmetric_eigenvalues().max();
    let r = (sm.sigma2 - dense).abs() / dense;
    // The power iteration stops when its estimate changes by less than 1e-9 relative; the
    // clustered top singular values of a long Toeplitz G leave it ~3e-6 below the largest
    // eigenvalue after ~6500 iterations: a lower bound, harmless for beta (stable below 2).
    assert!(
        r <= 1e-5 && sm.sigma2 <= dense * (1.0 + 1e-12),
        "sigma_max^2 {:.9e}, dense {dense:.9e} ({} iterations)",
        sm.sigma2,
        sm.iterations
    );
    let beta = 1.0 / sm.sigma2;
    let next = Gradient::new(&design.sp, beta).update(&f, &e);
    let want = &fv + &gte * beta;
    let r = rel(&next, &want);
    assert!(r <= TOL, "gradient: relative difference {r:.3e}");
}
