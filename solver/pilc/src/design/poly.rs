//! Real polynomials with f64 coefficients (in z or s), and their roots.

use std::fmt;
use std::ops::{Add, Mul, Sub};

use nalgebra::{Complex, DMatrix};

/// A real polynomial `c[0] + c[1] x + ... + c[n] x^n` (ascending powers).
///
/// Trailing (highest-power) coefficients that are exactly zero are trimmed, so `degree()` is
/// that of the highest nonzero coefficient; the zero polynomial is `[0.0]` with degree 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Poly {
    c: Vec<f64>,
}

impl Poly {
    /// From ascending coefficients.
    pub fn new(mut c: Vec<f64>) -> Self {
        while c.len() > 1 && c[c.len() - 1] == 0.0 {
            c.pop();
        }
        if c.is_empty() {
            c.push(0.0);
        }
        Self { c }
    }

    /// The constant polynomial `a`.
    pub fn constant(a: f64) -> Self {
        Self::new(vec![a])
    }

    /// `x - a`.
    pub fn linear_root(a: f64) -> Self {
        Self::new(vec![-a, 1.0])
    }

    /// `x^n`.
    pub fn monomial(n: usize) -> Self {
        let mut c = vec![0.0; n + 1];
        c[n] = 1.0;
        Self::new(c)
    }

    /// Ascending coefficients.
    pub fn coeffs(&self) -> &[f64] {
        &self.c
    }

    /// The degree (0 for a constant).
    pub fn degree(&self) -> usize {
        self.c.len() - 1
    }

    /// Coefficient of the highest power.
    pub fn lead(&self) -> f64 {
        self.c[self.c.len() - 1]
    }

    /// The value at `x` (Horner).
    pub fn eval(&self, x: f64) -> f64 {
        self.c.iter().rev().fold(0.0, |acc, &a| acc * x + a)
    }

    /// The value at complex `z` (Horner).
    pub fn eval_c(&self, z: Complex<f64>) -> Complex<f64> {
        self.c
            .iter()
            .rev()
            .fold(Complex::new(0.0, 0.0), |acc, &a| acc * z + a)
    }

    /// `k p`.
    pub fn scale(&self, k: f64) -> Self {
        Self::new(self.c.iter().map(|&a| a * k).collect())
    }

    /// `self^n`.
    pub fn pow(&self, n: usize) -> Self {
        let mut p = Self::constant(1.0);
        for _ in 0..n {
            p = &p * self;
        }
        p
    }

    /// The reversed polynomial `x^deg p(1/x)` (coefficients in reverse order).
    pub fn reversed(&self) -> Self {
        Self::new(self.c.iter().rev().copied().collect())
    }

    /// `dp/dx`.
    pub fn derivative(&self) -> Self {
        if self.c.len() == 1 {
            return Self::constant(0.0);
        }
        Self::new(
            self.c
                .iter()
                .enumerate()
                .skip(1)
                .map(|(i, &a)| a * i as f64)
                .collect(),
        )
    }

    /// All complex roots (with multiplicity), as eigenvalues of the companion matrix (real Schur
    /// form, nalgebra), each simple root then polished by a few Newton steps when that lowers the
    /// residual. Complex roots come in exact conjugate pairs. Sorted by descending modulus.
    /// Multiple roots are ill-conditioned (a 4-fold root is only known to ~eps^(1/4)).
    pub fn roots(&self) -> Vec<Complex<f64>> {
        let n = self.degree();
        if n == 0 {
            return Vec::new();
        }
        let lead = self.lead();
        let mut comp = DMatrix::<f64>::zeros(n, n);
        for i in 1..n {
            comp[(i, i - 1)] = 1.0;
        }
        for i in 0..n {
            comp[(i, n - 1)] = -self.c[i] / lead;
        }
        let eig = comp.complex_eigenvalues();
        let dp = self.derivative();
        let polish = |z0: Complex<f64>| -> Complex<f64> {
            let mut z = z0;
            let mut res = self.eval_c(z).norm();
            for _ in 0..4 {
                let d = dp.eval_c(z);
                if d.norm() == 0.0 {
                    break;
                }
                let zn = z - self.eval_c(z) / d;
                let rn = self.eval_c(zn).norm();
                if rn.is_finite() && rn < res {
                    z = zn;
                    res = rn;
                } else {
                    break;
                }
            }
            z
        };
        let mut out = Vec::with_capacity(n);
        for z in eig.iter() {
            if z.im == 0.0 {
                let zr = polish(*z);
                out.push(Complex::new(zr.re, 0.0));
            } else if z.im > 0.0 {
                let zp = polish(*z);
                let zp = if zp.im > 0.0 { zp } else { *z };
                out.push(zp);
                out.push(zp.conj());
            }
        }
        if out.len() != n {
            // Unpaired complex eigenvalues (should not happen for a real matrix): raw values.
            out = eig.iter().copied().collect();
        }
        out.sort_by(|a, b| {
            b.norm()
                .total_cmp(&a.norm())
                .then(b.re.total_cmp(&a.re))
                .then(b.im.total_cmp(&a.im))
        });
        out
    }

    /// The monic real polynomial with the given roots: real roots (im == 0) give `x - a`, each
    /// root with im > 0 gives `x^2 - 2 Re x + |r|^2` with its conjugate; roots with im < 0 are
    /// taken to be those conjugates and skipped.
    pub fn from_roots(roots: &[Complex<f64>]) -> Self {
        let mut p = Self::constant(1.0);
        for r in roots {
            if r.im == 0.0 {
                p = &p * &Self::linear_root(r.re);
            } else if r.im > 0.0 {
                p = &p * &Self::new(vec![r.norm_sqr(), -2.0 * r.re, 1.0]);
            }
        }
        p
    }

    /// Formatted with the given variable name, descending powers.
    pub fn display(&self, var: &str) -> String {
        let mut s = String::new();
        for (i, &a) in self.c.iter().enumerate().rev() {
            if a == 0.0 && self.c.len() > 1 {
                continue;
            }
            if !s.is_empty() {
                s.push_str(if a < 0.0 { " - " } else { " + " });
            } else if a < 0.0 {
                s.push('-');
            }
            let m = a.abs();
            match i {
                0 => s.push_str(&format!("{m:.10e}")),
                1 => s.push_str(&format!("{m:.10e} {var}")),
                _ => s.push_str(&format!("{m:.10e} {var}^{i}")),
            }
        }
        if s.is_empty() {
            s.push('0');
        }
        s
    }
}

impl fmt::Display for Poly {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.display("x"))
    }
}

impl Mul for &Poly {
    type Output = Poly;
    fn mul(self, o: &Poly) -> Poly {
        let mut c = vec![0.0; self.c.len() + o.c.len() - 1];
        for (i, &a) in self.c.iter().enumerate() {
            for (j, &b) in o.c.iter().enumerate() {
                c[i + j] += a * b;
            }
        }
        Poly::new(c)
    }
}

impl Add for &Poly {
    type Output = Poly;
    fn add(self, o: &Poly) -> Poly {
        let n = self.c.len().max(o.c.len());
        Poly::new(
            (0..n)
                .map(|i| self.c.get(i).unwrap_or(&0.0) + o.c.get(i).unwrap_or(&0.0))
                .collect(),
        )
    }
}

impl Sub for &Poly {
    type Output = Poly;
    fn sub(self, o: &Poly) -> Poly {
        let n = self.c.len().max(o.c.len());
        Poly::new(
            (0..n)
                .map(|i| self.c.get(i).unwrap_or(&0.0) - o.c.get(i).unwrap_or(&0.0))
                .collect(),
        )
    }
}
