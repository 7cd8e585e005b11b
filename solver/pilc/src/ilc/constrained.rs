//! Constrained norm-optimal ILC: the norm-optimal cost under the bounds a drive has, as a
//! sparse QP solved by Clarabel.
//!
//! ```text
//! min ||e - G df||^2 + rho_f ||f + df||^2 + rho_df ||df||^2
//! s.t. |i + T_i df| <= i_max,  |f + df| <= f_max,  |df| <= df_max   (each optional)
//! ```
//!
//! G (the lifted S_n P_n) and T_i (the lifted nominal input sensitivity 1/(1 + C P_n), from the
//! feedforward to the current) enter as their difference equations, with the predicted output
//! and current change as variables: 2 or 3 N variables and O(N) nonzeros, never an N x N
//! matrix. When the unconstrained minimiser (the Riccati solution of [`NormOptimal`]) keeps
//! every bound it is the QP's solution and Clarabel is not run.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

use super::NormOptimal;
use crate::design::{Design, DiscreteTf};

/// The bounds of a constrained update, each optional.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Limits {
    /// |i + T_i df| <= i_max \[A\].
    pub i_max: Option<f64>,
    /// |f + df| <= f_max \[A\].
    pub f_max: Option<f64>,
    /// |df| <= df_max \[A per sample\].
    pub df_max: Option<f64>,
}

/// Why a constrained update has no solution to apply.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConstrainedError {
    /// Clarabel could not set the problem up.
    #[error("the constrained QP cannot be set up: {0}")]
    Setup(String),
    /// Clarabel ended without a solution (infeasible bounds, or no convergence).
    #[error("the constrained QP ended {0}: the bounds may leave no feasible feedforward")]
    Status(String),
}

/// The nominal input sensitivity T_i = 1 / (1 + C P_n), from the feedforward to the current.
pub fn input_sensitivity(design: &Design) -> DiscreteTf {
    let (pn, c) = (&design.pn, &design.controller.discrete);
    DiscreteTf::new(
        &pn.den * &c.den,
        &(&pn.den * &c.den) + &(&pn.num * &c.num),
        design.settings.ts,
    )
    .normalized()
}

/// The difference equation of a proper TF: `y[k] + sum a[i] y[k-i] = sum b[i] u[k-i]`
/// (monic, powers of z^-1; a[0] = 1).
fn difference_equation(tf: &DiscreteTf) -> (Vec<f64>, Vec<f64>) {
    let q = tf.den.degree();
    let d0 = tf.den.lead();
    let b = (0..=q)
        .map(|i| tf.num.coeffs().get(q - i).copied().unwrap_or(0.0) / d0)
        .collect();
    let a = (0..=q).map(|i| tf.den.coeffs()[q - i] / d0).collect();
    (b, a)
}

/// The constrained update for trials of one length.
#[derive(Debug, Clone)]
pub struct Constrained {
    unconstrained: NormOptimal,
    sp: (Vec<f64>, Vec<f64>),
    ti: (Vec<f64>, Vec<f64>),
    ti_tf: DiscreteTf,
    /// max |S_n P_n(e^jw)| \[m/A\], the scale of the output variables.
    gain: f64,
    rho_f: f64,
    rho_df: f64,
    limits: Limits,
}

impl Constrained {
    /// For trials of `n1` samples with the weights and bounds.
    pub fn new(design: &Design, n1: usize, rho_f: f64, rho_df: f64, limits: Limits) -> Self {
        let ti_tf = input_sensitivity(design);
        let gain = (0..=2048)
            .map(|k| {
                design
                    .sp_freq_response(std::f64::consts::PI * k as f64 / 2048.0)
                    .norm()
            })
            .fold(0.0, f64::max);
        Self {
            unconstrained: NormOptimal::new(&design.sp, n1, rho_f, rho_df),
            sp: difference_equation(&design.sp),
            ti: difference_equation(&ti_tf),
            ti_tf,
            gain,
            rho_f,
            rho_df,
            limits,
        }
    }

    /// The bounds.
    pub fn limits(&self) -> Limits {
        self.limits
    }

    /// T_i df: the change of the current the nominal model predicts.
    pub fn current_change(&self, df: &[f64]) -> Vec<f64> {
        self.ti_tf.filter(df)
    }

    /// Whether `df` keeps every bound (to `tol` \[A\]) for a trial with feedforward `f` and
    /// current `i`.
    pub fn keeps_bounds(&self, f: &[f64], i: &[f64], df: &[f64], tol: f64) -> bool {
        let l = self.limits;
        let ok = |v: f64, max: Option<f64>| max.is_none_or(|m| v.abs() <= m + tol);
        let di = l.i_max.map(|_| self.current_change(df));
        (0..df.len()).all(|k| {
            ok(df[k], l.df_max)
                && ok(f[k] + df[k], l.f_max)
                && di.as_ref().is_none_or(|di| ok(i[k] + di[k], l.i_max))
        })
    }

    /// df for a trial that applied `f`, measured `e` and drew the current `i`.
    pub fn delta(&self, f: &[f64], e: &[f64], i: &[f64]) -> Result<Vec<f64>, ConstrainedError> {
        let df = self.unconstrained.delta(f, e);
        if self.keeps_bounds(f, i, &df, 0.0) {
            return Ok(df);
        }
        self.solve_qp(f, e, i)
    }

    /// The QP through Clarabel, in scaled variables: u = df / su, y = G df / sy, w = T_i df / su
    /// with sy = max |e| and su = sy / gain, so that all are about 1.
    fn solve_qp(&self, f: &[f64], e: &[f64], i: &[f64]) -> Result<Vec<f64>, ConstrainedError> {
        let n1 = f.len();
        let sy = e.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
        let su = sy / self.gain;
        let l = self.limits;
        let with_i = l.i_max.is_some();
        let nv = if with_i { 3 * n1 } else { 2 * n1 };
        let (iu, iy, iw) = (0, n1, 2 * n1);
        let ru = (self.rho_f + self.rho_df) * su * su / (sy * sy);
        let mut p = Triplets::default();
        let mut q = vec![0.0; nv];
        for k in 0..n1 {
            p.push(iu + k, iu + k, 2.0 * ru);
            p.push(iy + k, iy + k, 2.0);
            q[iu + k] = 2.0 * self.rho_f * su * su / (sy * sy) * (f[k] / su);
            q[iy + k] = -2.0 * e[k] / sy;
        }
        let mut a = Triplets::default();
        let mut rhs = Vec::new();
        // y[k] + sum a y[k-i] - (su/sy) sum b u[k-i] = 0, and the same for w with T_i.
        let equations = |a: &mut Triplets,
                         rhs: &mut Vec<f64>,
                         (b, den): &(Vec<f64>, Vec<f64>),
                         out: usize,
                         scale: f64| {
            for k in 0..n1 {
                let row = rhs.len();
                for (j, &c) in den.iter().enumerate().take(k + 1) {
                    if c != 0.0 {
                        a.push(row, out + k - j, c);
                    }
                }
                for (j, &c) in b.iter().enumerate().take(k + 1) {
                    if c != 0.0 {
                        a.push(row, iu + k - j, -c * scale);
                    }
                }
                rhs.push(0.0);
            }
        };
        equations(&mut a, &mut rhs, &self.sp, iy, su / sy);
        if with_i {
            equations(&mut a, &mut rhs, &self.ti, iw, 1.0);
        }
        let n_eq = rhs.len();
        let bound = |a: &mut Triplets, rhs: &mut Vec<f64>, var: usize, lo: f64, hi: f64| {
            a.push(rhs.len(), var, 1.0);
            rhs.push(hi);
            a.push(rhs.len(), var, -1.0);
            rhs.push(-lo);
        };
        for k in 0..n1 {
            if let Some(m) = l.df_max {
                bound(&mut a, &mut rhs, iu + k, -m / su, m / su);
            }
            if let Some(m) = l.f_max {
                bound(&mut a, &mut rhs, iu + k, (-m - f[k]) / su, (m - f[k]) / su);
            }
            if let Some(m) = l.i_max {
                bound(&mut a, &mut rhs, iw + k, (-m - i[k]) / su, (m - i[k]) / su);
            }
        }
        let n_in = rhs.len() - n_eq;
        let cones = [
            SupportedConeT::ZeroConeT(n_eq),
            SupportedConeT::NonnegativeConeT(n_in),
        ];
        let settings = DefaultSettings {
            verbose: false,
            tol_gap_abs: 1e-10,
            tol_gap_rel: 1e-10,
            tol_feas: 1e-10,
            max_iter: 500,
            ..DefaultSettings::default()
        };
        let p_csc = p.upper_csc(nv, nv);
        let a_csc = a.csc(rhs.len(), nv);
        let mut solver = DefaultSolver::new(&p_csc, &q, &a_csc, &rhs, &cones, settings)
            .map_err(|e| ConstrainedError::Setup(e.to_string()))?;
        solver.solve();
        let sol = &solver.solution;
        if !matches!(
            sol.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ) {
            return Err(ConstrainedError::Status(sol.status.to_string()));
        }
        Ok(sol.x[iu..iu + n1].iter().map(|u| u * su).collect())
    }
}

/// A sparse matrix by its entries.
#[derive(Default)]
struct Triplets(Vec<(usize, usize, f64)>);

impl Triplets {
    fn push(&mut self, row: usize, col: usize, v: f64) {
        self.0.push((row, col, v));
    }

    fn csc(mut self, rows: usize, cols: usize) -> CscMatrix<f64> {
        self.0.sort_by_key(|&(r, c, _)| (c, r));
        let mut colptr = vec![0; cols + 1];
        let (mut rowval, mut nzval) = (
            Vec::with_capacity(self.0.len()),
            Vec::with_capacity(self.0.len()),
        );
        for &(r, c, v) in &self.0 {
            colptr[c + 1] += 1;
            rowval.push(r);
            nzval.push(v);
        }
        for c in 0..cols {
            colptr[c + 1] += colptr[c];
        }
        CscMatrix::new(rows, cols, colptr, rowval, nzval)
    }

    /// The upper triangle only (Clarabel's P).
    fn upper_csc(mut self, rows: usize, cols: usize) -> CscMatrix<f64> {
        self.0.retain(|&(r, c, _)| r <= c);
        self.csc(rows, cols)
    }
}
