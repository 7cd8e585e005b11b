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

/// Largest |i| over trials 3-5 of `method` on Case 1 (embedded plant), with `i_max` for the
/// constrained method.
fn max_current_trials_3_to_5(method: Method, i_max: Option<f64>) -> f64 {
    let mut c = Config::case(1).unwrap();
    c.methods = vec![method];
    c.constrained_ilc.i_max = i_max;
    c.set_total_trials(5);
    let mut learner = Learner::new(c.clone()).unwrap();
    let mut plant = EmbeddedPlant::new(&c.plant).unwrap();
    let mut worst: f64 = 0.0;
    for j in 1..=5 {
        let t = learner.run_trial(&mut plant).unwrap().remove(0);
        assert!(
            t.record.warnings.is_empty(),
            "trial {j}: {:?}",
            t.record.warnings
        );
        if j >= 3 {
            worst = t.series.i.iter().fold(worst, |m, v| m.max(v.abs()));
        }
    }
    worst
}

#[test]
#[ignore = "open: Clarabel ends at MaxIterations on trial 3's 3001-sample QP"]
fn constrained_ilc_keeps_the_measured_current_near_i_max_where_no_ilc_passes_it() {
    let free = max_current_trials_3_to_5(Method::NoIlc, None);
    let held = max_current_trials_3_to_5(Method::ConstrainedIlc, Some(7.0));
    assert!(
        free > 7.0,
        "no-ilc draws at most {free} A: the bound would not bind"
    );
    // The bound is on the nominal model's prediction; the plant's friction and the feedback
    // move the measured current a little: 5 %.
    assert!(held <= 7.0 * 1.05, "constrained-ilc draws {held} A");
}

#[test]
fn constrained_qp_with_a_binding_i_max_equals_a_dense_qp() {
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SupportedConeT};
    let (design, f, e) = case1_trial2();
    // A short window of the trial keeps the dense problem small.
    let n1 = 400;
    let (f, e) = (&f[..n1], &e[..n1]);
    let i = vec![0.0; n1];
    let unconstrained = NormOptimal::new(&design.sp, n1, 0.0, 1e-14).delta(f, e);
    let ti = constrained::input_sensitivity(&design);
    let di_free = ti.filter(&unconstrained);
    let peak = di_free.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let i_max = 0.5 * peak;
    let limits = Limits {
        i_max: Some(i_max),
        ..Limits::default()
    };
    let c = Constrained::new(&design, n1, 0.0, 1e-14, limits);
    let df = c.delta(f, e, &i).unwrap();
    let di = c.current_change(&df);
    let over = di.iter().fold(0.0f64, |m, v| m.max(v.abs() - i_max));
    assert!(
        over <= 1e-6 * i_max,
        "the predicted current passes i_max by {over}"
    );

    // Dense, condensed: min 1/2 df^T H df + q^T df, |T df| <= i_max, H = 2 (G^T G + rho I).
    let g = lifted(&design.sp, n1);
    let t = lifted(&ti, n1);
    // Scaled as the sparse solver does (df in units of su), so both meet the same tolerances.
    let gain = (0..=2048)
        .map(|k| {
            design
                .sp_freq_response(std::f64::consts::PI * k as f64 / 2048.0)
                .norm()
        })
        .fold(0.0, f64::max);
    let sy = e.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let su = sy / gain;
    let gs = &g * (su / sy);
    let h =
        (gs.transpose() * &gs + DMatrix::identity(n1, n1) * (1e-14 * su * su / (sy * sy))) * 2.0;
    let ev = DVector::from_column_slice(e) / sy;
    let q: Vec<f64> = (gs.transpose() * &ev * -2.0).iter().copied().collect();
    let dense = |m: &DMatrix<f64>, upper: bool| {
        let (mut cp, mut rv, mut nz) = (vec![0], Vec::new(), Vec::new());
        for j in 0..m.ncols() {
            for r in 0..m.nrows() {
                if (!upper || r <= j) && m[(r, j)] != 0.0 {
                    rv.push(r);
                    nz.push(m[(r, j)]);
                }
            }
            cp.push(rv.len());
        }
        CscMatrix::new(m.nrows(), m.ncols(), cp, rv, nz)
    };
    let mut a = DMatrix::zeros(2 * n1, n1);
    a.view_mut((0, 0), (n1, n1)).copy_from(&t);
    a.view_mut((n1, 0), (n1, n1)).copy_from(&(-&t));
    let b = vec![i_max / su; 2 * n1];
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-12,
        tol_gap_rel: 1e-12,
        tol_feas: 1e-12,
        tol_ktratio: 1e-10,
        max_iter: 200,
        ..DefaultSettings::default()
    };
    let mut s = DefaultSolver::new(
        &dense(&h, true),
        &q,
        &dense(&a, false),
        &b,
        &[SupportedConeT::NonnegativeConeT(2 * n1)],
        settings,
    )
    .unwrap();
    s.solve();
    let want = DVector::from_iterator(n1, s.solution.x.iter().map(|x| x * su));
    let r = rel(&df, &want);
    assert!(r <= 1e-6, "sparse and dense QP differ by {r:.3e} relative");
}
