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
        let mut out = vec![0.0; self.n1];
        self.solve_into(f, e, &mut out, false);
        out
    }

    /// The next feedforward f + df.
    pub fn update(&self, f: &[f64], e: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.n1];
        self.solve_into(f, e, &mut out, true);
        out
    }

    /// df (or f + df with `add_f`) into `out`: the backward costate pass leaves kff in `out`,
    /// the forward pass overwrites it with df. Fixed-size state arrays for the usual orders.
    fn solve_into(&self, f: &[f64], e: &[f64], out: &mut [f64], add_f: bool) {
        assert_eq!(f.len(), self.n1, "feedforward length");
        assert_eq!(e.len(), self.n1, "error length");
        match self.ss.order() {
            1 => self.solve_fixed::<1>(f, e, out, add_f),
            2 => self.solve_fixed::<2>(f, e, out, add_f),
            3 => self.solve_fixed::<3>(f, e, out, add_f),
            4 => self.solve_fixed::<4>(f, e, out, add_f),
            5 => self.solve_fixed::<5>(f, e, out, add_f),
            6 => self.solve_fixed::<6>(f, e, out, add_f),
            7 => self.solve_fixed::<7>(f, e, out, add_f),
            8 => self.solve_fixed::<8>(f, e, out, add_f),
            9 => self.solve_fixed::<9>(f, e, out, add_f),
            10 => self.solve_fixed::<10>(f, e, out, add_f),
            11 => self.solve_fixed::<11>(f, e, out, add_f),
            12 => self.solve_fixed::<12>(f, e, out, add_f),
            _ => self.solve_any(f, e, out, add_f),
        }
    }

    /// The two passes with the state order `N` known at compile time (no bounds checks, the
    /// state in registers). The companion A: `(A x)[i] = x[i+1] - a[i] x[0]`,
    /// `A^T s = (-a . s, s[0], .., s[N-2])`.
    fn solve_fixed<const N: usize>(&self, f: &[f64], e: &[f64], out: &mut [f64], add_f: bool) {
        let a_dense = self.ss.a_dense();
        let a: [f64; N] = std::array::from_fn(|i| -a_dense[i][0]);
        let b: [f64; N] = self.ss.b().try_into().expect("order");
        let (d, rho_f) = (self.ss.d(), self.rho_f);
        let (out, f, e, inv_h) = (
            &mut out[..self.n1],
            &f[..self.n1],
            &e[..self.n1],
            &self.inv_h[..self.n1],
        );
        let (gains, _) = self.k.as_chunks::<N>();
        // Backward: the costate s_k and kff_k = c_k / H_k.
        let mut s = [0.0; N];
        for k in (0..self.n1).rev() {
            let mut bs = 0.0;
            let mut as_ = 0.0;
            for i in 0..N {
                bs += b[i] * s[i];
                as_ += a[i] * s[i];
            }
            let c = d * e[k] - rho_f * f[k] + bs;
            out[k] = c * inv_h[k];
            let g = &gains[k];
            for i in (1..N).rev() {
                s[i] = s[i - 1] - g[i] * c;
            }
            s[0] = e[k] - as_ - g[0] * c;
        }
        // Forward: df_k = kff_k - K_k x_k from x_0 = 0.
        let mut x = [0.0; N];
        for k in 0..self.n1 {
            let g = &gains[k];
            let mut gx = 0.0;
            for i in 0..N {
                gx += g[i] * x[i];
            }
            let u = out[k] - gx;
            out[k] = if add_f { f[k] + u } else { u };
            let x0 = x[0];
            for i in 0..N - 1 {
                x[i] = x[i + 1] - a[i] * x0 + b[i] * u;
            }
            x[N - 1] = -a[N - 1] * x0 + b[N - 1] * u;
        }
    }

    /// The two passes for any order.
    fn solve_any(&self, f: &[f64], e: &[f64], out: &mut [f64], add_f: bool) {
        let n = self.ss.order();
        let (b, d) = (self.ss.b(), self.ss.d());
        let mut s = vec![0.0; n];
        let mut ats = vec![0.0; n];
        for k in (0..self.n1).rev() {
            let c =
                d * e[k] - self.rho_f * f[k] + b.iter().zip(&s).map(|(b, s)| b * s).sum::<f64>();
            out[k] = c * self.inv_h[k];
            self.ss.at_times(&s, &mut ats);
            ats[0] += e[k];
            let gh = &self.k[k * n..(k + 1) * n];
            for i in 0..n {
                s[i] = ats[i] - gh[i] * c;
            }
        }
        let mut x = vec![0.0; n];
        let mut ax = vec![0.0; n];
        for ((o, gain), f) in out.iter_mut().zip(self.k.chunks_exact(n)).zip(f) {
            let u = *o - gain.iter().zip(&x).map(|(g, x)| g * x).sum::<f64>();
            *o = if add_f { f + u } else { u };
            self.ss.a_times(&x, &mut ax);
            for i in 0..n {
                x[i] = ax[i] + b[i] * u;
            }
        }
    }
}
