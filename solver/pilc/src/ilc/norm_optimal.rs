//! Norm-optimal ILC on a state-space model of S_n P_n, solved as an LQ tracking problem:
//!
//! ```text
//! df = argmin ||e - G df||^2 + rho_f ||f + df||^2 + rho_df ||df||^2,   f_next = f + df
//! ```
//!
//! G is the lifted S_n P_n over the trial (zero initial state). The minimiser is the optimal
//! control of `x[k+1] = A x[k] + B df[k]`, `y[k] = C x[k] + D df[k]` with stage cost
//! `(e[k] - y[k])^2 + rho_f (f[k] + df[k])^2 + rho_df df[k]^2`: a backward Riccati recursion
//! gives time-varying gains, which depend on the trial's length only and are kept; each trial
//! then costs one backward pass (the costate) and one forward pass, O(N n) with n the model's
//! order. No N x N matrix is formed.

use crate::design::state_space::StateSpace;
use crate::design::DiscreteTf;

/// The gains of the norm-optimal update for trials of one length.
#[derive(Debug, Clone)]
pub struct NormOptimal {
    ss: StateSpace,
    rho_f: f64,
    n1: usize,
    /// Gains K_k = g_k / H_k, n per sample: df\[k\] = kff\[k\] - K_k x\[k\], and the
    /// costate's correction.
    k: Vec<f64>,
    /// 1 / H_k.
    inv_h: Vec<f64>,
}

impl NormOptimal {
    /// The gains for trials of `n1` samples through `sp` (proper), with weights `rho_f`,
    /// `rho_df` >= 0 \[m^2/A^2\]. `rho_f + rho_df` must be positive when `sp` is strictly
    /// proper (the last sample's feedforward then has no effect on e).
    pub fn new(sp: &DiscreteTf, n1: usize, rho_f: f64, rho_df: f64) -> Self {
        let ss = StateSpace::new(sp);
        let n = ss.order();
        let (b, d) = (ss.b().to_vec(), ss.d());
        let r = d * d + rho_f + rho_df;
        let mut p = vec![0.0; n * n]; // P_{k+1}, row-major
        let mut k = vec![0.0; n1 * n];
        let mut inv_h = vec![0.0; n1];
        let (mut pb, mut g, mut row, mut tmp) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut pa = vec![0.0; n * n];
        let mut next = vec![0.0; n * n];
        for s in (0..n1).rev() {
            for i in 0..n {
                pb[i] = (0..n).map(|j| p[i * n + j] * b[j]).sum();
            }
            let h = r + b.iter().zip(&pb).map(|(b, v)| b * v).sum::<f64>();
            ss.at_times(&pb, &mut g);
            g[0] += d;
            // P A, row by row: (P A)[i, :] = A^T P[i, :].
            for i in 0..n {
                row.copy_from_slice(&p[i * n..(i + 1) * n]);
                ss.at_times(&row, &mut tmp);
                pa[i * n..(i + 1) * n].copy_from_slice(&tmp);
            }
            // A^T (P A), column by column.
            for j in 0..n {
                for i in 0..n {
                    row[i] = pa[i * n + j];
                }
                ss.at_times(&row, &mut tmp);
                for i in 0..n {
                    next[i * n + j] = tmp[i];
                }
            }
            next[0] += 1.0;
            for i in 0..n {
                for j in 0..n {
                    next[i * n + j] -= g[i] * g[j] / h;
                }
            }
            for i in 0..n {
                for j in 0..i {
                    let m = 0.5 * (next[i * n + j] + next[j * n + i]);
                    next[i * n + j] = m;
                    next[j * n + i] = m;
                }
            }
            p.copy_from_slice(&next);
            inv_h[s] = 1.0 / h;
            for i in 0..n {
                k[s * n + i] = g[i] / h;
            }
        }
        Self {
            ss,
            rho_f,
            n1,
            k,
            inv_h,
        }
    }

    /// Samples per trial the gains are for.
    pub fn len(&self) -> usize {
        self.n1
    }

    /// Whether the gains are for empty trials.
    pub fn is_empty(&self) -> bool {
        self.n1 == 0
    }

    /// df for a trial that applied `f` and measured `e` (both of [`NormOptimal::len`] samples).
    pub fn delta(&self, f: &[f64], e: &[f64]) -> Vec<f64> {
        assert_eq!(f.len(), self.n1, "feedforward length");
        assert_eq!(e.len(), self.n1, "error length");
        let n = self.ss.order();
        let (b, d) = (self.ss.b(), self.ss.d());
        // Backward: the costate s_k and the feedforward term kff_k = c_k / H_k.
        let mut kff = vec![0.0; self.n1];
        let mut s = vec![0.0; n];
        let mut ats = vec![0.0; n];
        for k in (0..self.n1).rev() {
            let c =
                d * e[k] - self.rho_f * f[k] + b.iter().zip(&s).map(|(b, s)| b * s).sum::<f64>();
            kff[k] = c * self.inv_h[k];
            self.ss.at_times(&s, &mut ats);
            ats[0] += e[k];
            let gh = &self.k[k * n..(k + 1) * n];
            for i in 0..n {
                s[i] = ats[i] - gh[i] * c;
            }
        }
        // Forward: df_k = kff_k - K_k x_k from x_0 = 0.
        let mut x = vec![0.0; n];
        let mut ax = vec![0.0; n];
        for (kf, gain) in kff.iter_mut().zip(self.k.chunks_exact(n)) {
            let u = *kf - gain.iter().zip(&x).map(|(g, x)| g * x).sum::<f64>();
            *kf = u;
            self.ss.a_times(&x, &mut ax);
            for i in 0..n {
                x[i] = ax[i] + b[i] * u;
            }
        }
        kff
    }

    /// The next feedforward f + df.
    pub fn update(&self, f: &[f64], e: &[f64]) -> Vec<f64> {
        let df = self.delta(f, e);
        f.iter().zip(&df).map(|(f, d)| f + d).collect()
    }
}
