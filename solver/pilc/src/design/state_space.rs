//! A proper SISO discrete TF as a state-space model in observable companion form (the states
//! of direct form II transposed), for the time-domain ILC methods: the lifted matrix of the TF
//! over a trial (zero initial state) is the lower-triangular Toeplitz matrix of its impulse
//! response, and the model applies it, its transpose, and the LQ recursions on it in O(N).

use super::filters::ControllerState;
use super::tf::DiscreteTf;

/// `x[k+1] = A x[k] + B u[k]`, `y[k] = x_0[k] + D u[k]`, with the companion
/// `A[i][0] = -a[i+1]`, `A[i][i+1] = 1` (a: the monic denominator in powers of z^-1).
/// A and its transpose are applied in O(n), not O(n^2).
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// Denominator coefficients a\[1..=n\] (a\[0\] = 1 left out).
    a: Vec<f64>,
    /// B.
    b: Vec<f64>,
    /// D (the direct feedthrough).
    d: f64,
    /// The TF, for filtering signals the ordinary way.
    tf: DiscreteTf,
}

impl StateSpace {
    /// The realisation of `tf`. Panics if `tf` is improper.
    pub fn new(tf: &DiscreteTf) -> Self {
        assert!(tf.relative_degree() >= 0, "StateSpace: improper TF");
        let q = tf.den.degree();
        let d0 = tf.den.lead();
        let bz = |i: usize| tf.num.coeffs().get(q - i).copied().unwrap_or(0.0) / d0;
        let a: Vec<f64> = (1..=q).map(|i| tf.den.coeffs()[q - i] / d0).collect();
        let d = bz(0);
        let b = (1..=q).map(|i| bz(i) - a[i - 1] * d).collect();
        Self {
            a,
            b,
            d,
            tf: tf.clone(),
        }
    }

    /// The order n.
    pub fn order(&self) -> usize {
        self.a.len()
    }

    /// B.
    pub fn b(&self) -> &[f64] {
        &self.b
    }

    /// D.
    pub fn d(&self) -> f64 {
        self.d
    }

    /// `out = A x`.
    #[inline]
    pub fn a_times(&self, x: &[f64], out: &mut [f64]) {
        let n = self.a.len();
        for i in 0..n {
            let next = if i + 1 < n { x[i + 1] } else { 0.0 };
            out[i] = next - self.a[i] * x[0];
        }
    }

    /// `out = A^T x`.
    #[inline]
    pub fn at_times(&self, x: &[f64], out: &mut [f64]) {
        let n = self.a.len();
        out[0] = -self.a.iter().zip(x).map(|(a, x)| a * x).sum::<f64>();
        out[1..n].copy_from_slice(&x[..n - 1]);
    }

    /// The dense A (for the Riccati recursion's matrix products and for tests).
    pub fn a_dense(&self) -> Vec<Vec<f64>> {
        let n = self.a.len();
        let mut m = vec![vec![0.0; n]; n];
        for i in 0..n {
            m[i][0] = -self.a[i];
            if i + 1 < n {
                m[i][i + 1] = 1.0;
            }
        }
        m
    }

    /// G u: the TF over the trial from zero state (causal).
    pub fn apply(&self, u: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; u.len()];
        ControllerState::new(&self.tf).run_into(u, &mut out);
        out
    }

    /// G^T u: the TF run backwards in time (anti-causal, zero state after the trial's end).
    pub fn apply_transpose(&self, u: &[f64]) -> Vec<f64> {
        let rev: Vec<f64> = u.iter().rev().copied().collect();
        let mut out = self.apply(&rev);
        out.reverse();
        out
    }

    /// The first `len` samples of the impulse response (the first column of G).
    pub fn impulse_response(&self, len: usize) -> Vec<f64> {
        let mut u = vec![0.0; len];
        if len > 0 {
            u[0] = 1.0;
        }
        self.apply(&u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::Poly;

    /// The companion form's own simulation equals the DF2T filter to round-off.
    #[test]
    fn companion_form_simulates_the_tf() {
        let tf = DiscreteTf::new(
            Poly::new(vec![0.2, -0.1, 0.5]),
            Poly::new(vec![0.1, -0.4, 0.3, 1.0]),
            1e-3,
        );
        let ss = StateSpace::new(&tf);
        let u: Vec<f64> = (0..50).map(|k| ((k * 7 % 11) as f64 - 5.0) / 3.0).collect();
        let want = tf.filter(&u);
        let mut x = vec![0.0; ss.order()];
        let mut nx = x.clone();
        for (k, &uk) in u.iter().enumerate() {
            let y = x[0] + ss.d() * uk;
            assert!(
                (y - want[k]).abs() <= 1e-12 * (1.0 + want[k].abs()),
                "k = {k}"
            );
            ss.a_times(&x, &mut nx);
            for i in 0..x.len() {
                x[i] = nx[i] + ss.b()[i] * uk;
            }
        }
        // A^T is the transpose of A.
        let a = ss.a_dense();
        let v = [0.3, -1.0, 2.0];
        let mut at = [0.0; 3];
        ss.at_times(&v, &mut at);
        for j in 0..3 {
            let want: f64 = (0..3).map(|i| a[i][j] * v[i]).sum();
            assert!((at[j] - want).abs() < 1e-15);
        }
    }
}
