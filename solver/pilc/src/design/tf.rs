//! Continuous and discrete SISO transfer functions, ZOH and Tustin discretisation.

use nalgebra::{Complex, DMatrix, DVector};

use super::poly::Poly;

/// `num(s) / den(s)`.
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuousTf {
    /// Numerator in s.
    pub num: Poly,
    /// Denominator in s.
    pub den: Poly,
}

impl ContinuousTf {
    /// `num / den`.
    pub fn new(num: Poly, den: Poly) -> Self {
        Self { num, den }
    }

    /// The value at complex frequency `s`.
    pub fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        self.num.eval_c(s) / self.den.eval_c(s)
    }

    /// Tustin (bilinear) transform: substitute `s = (2/ts)(z-1)/(z+1)` and multiply numerator and
    /// denominator by `(z+1)^m`, m = max(deg num, deg den). The result is normalised to a monic
    /// denominator.
    pub fn tustin(&self, ts: f64) -> DiscreteTf {
        let m = self.num.degree().max(self.den.degree());
        let k = 2.0 / ts;
        let zm1 = Poly::new(vec![-k, k]); // (2/ts)(z - 1)
        let zp1 = Poly::new(vec![1.0, 1.0]); // z + 1
        let subst = |p: &Poly| -> Poly {
            let mut acc = Poly::constant(0.0);
            for (i, &a) in p.coeffs().iter().enumerate() {
                if a == 0.0 {
                    continue;
                }
                let term = (&zm1.pow(i) * &zp1.pow(m - i)).scale(a);
                acc = &acc + &term;
            }
            acc
        };
        DiscreteTf::new(subst(&self.num), subst(&self.den), ts).normalized()
    }
}

/// `num(z) / den(z)` at sample time `ts`. May be improper (a non-causal operator, e.g. L).
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteTf {
    /// Numerator in z.
    pub num: Poly,
    /// Denominator in z.
    pub den: Poly,
    /// Sample time \[s\].
    pub ts: f64,
}

impl DiscreteTf {
    /// `num / den` at sample time `ts`.
    pub fn new(num: Poly, den: Poly, ts: f64) -> Self {
        Self { num, den, ts }
    }

    /// The same TF with a monic denominator.
    pub fn normalized(&self) -> Self {
        let l = self.den.lead();
        Self::new(self.num.scale(1.0 / l), self.den.scale(1.0 / l), self.ts)
    }

    /// deg den - deg num (negative: non-causal).
    pub fn relative_degree(&self) -> isize {
        self.den.degree() as isize - self.num.degree() as isize
    }

    /// Frequency response at `w` [rad/sample] (z = e^{jw}).
    pub fn freq_response(&self, w: f64) -> Complex<f64> {
        let z = Complex::from_polar(1.0, w);
        self.num.eval_c(z) / self.den.eval_c(z)
    }

    /// Roots of the numerator.
    pub fn zeros(&self) -> Vec<Complex<f64>> {
        self.num.roots()
    }

    /// Roots of the denominator.
    pub fn poles(&self) -> Vec<Complex<f64>> {
        self.den.roots()
    }

    /// Two-sided impulse response by long division in powers of z^-1:
    /// `num/den = sum_k h[k] z^-k`. Returns `(k0, h)` with `h[i]` the response at sample
    /// `k0 + i`, i = 0..len; `k0 = deg den - deg num` (negative for an improper TF).
    pub fn impulse_response(&self, len: usize) -> (isize, Vec<f64>) {
        let nr: Vec<f64> = self.num.coeffs().iter().rev().copied().collect();
        let dr: Vec<f64> = self.den.coeffs().iter().rev().copied().collect();
        let mut g = vec![0.0; len];
        for k in 0..len {
            let mut acc = nr.get(k).copied().unwrap_or(0.0);
            for i in 1..dr.len().min(k + 1) {
                acc -= dr[i] * g[k - i];
            }
            g[k] = acc / dr[0];
        }
        (self.relative_degree(), g)
    }

    /// Causal filtering of `u` (zero initial conditions) in direct form I. Requires a proper TF.
    pub fn filter(&self, u: &[f64]) -> Vec<f64> {
        assert!(
            self.relative_degree() >= 0,
            "filter: improper transfer function"
        );
        let q = self.den.degree();
        let d0 = self.den.lead();
        // In powers of z^-1: b[i] multiplies z^-i.
        let b: Vec<f64> = (0..=q)
            .map(|i| self.num.coeffs().get(q - i).copied().unwrap_or(0.0) / d0)
            .collect();
        let a: Vec<f64> = (0..=q).map(|i| self.den.coeffs()[q - i] / d0).collect();
        let mut y = vec![0.0; u.len()];
        for k in 0..u.len() {
            let mut acc = 0.0;
            for i in 0..=q.min(k) {
                acc += b[i] * u[k - i];
            }
            for i in 1..=q.min(k) {
                acc -= a[i] * y[k - i];
            }
            y[k] = acc;
        }
        y
    }
}

/// Zero-order-hold discretisation of `dx/dt = A x + B u, y = c^T x` at `ts`:
/// `[[Ad, Bd], [0, 1]] = exp([[A, B], [0, 0]] ts)` (nalgebra's Pade matrix exponential), then
/// `G(z) = c^T adj(zI - Ad) Bd / det(zI - Ad)` by the Faddeev-LeVerrier recursion.
/// The denominator is monic.
pub fn zoh(a: &DMatrix<f64>, b: &DVector<f64>, c: &DVector<f64>, ts: f64) -> DiscreteTf {
    let n = a.nrows();
    let mut m = DMatrix::<f64>::zeros(n + 1, n + 1);
    m.view_mut((0, 0), (n, n)).copy_from(&(a * ts));
    m.view_mut((0, n), (n, 1)).copy_from(&(b * ts));
    let e = m.exp();
    let ad = e.view((0, 0), (n, n)).into_owned();
    let bd = e.view((0, n), (n, 1)).into_owned();
    // Faddeev-LeVerrier: M_1 = I, c_{n-1} = -tr(Ad); M_k = Ad M_{k-1} + c_{n-k+1} I,
    // c_{n-k} = -tr(Ad M_k)/k; adj(zI - Ad) = sum_{k=1}^n M_k z^{n-k}.
    let mut den = vec![0.0; n + 1];
    den[n] = 1.0;
    let mut num = vec![0.0; n];
    let mut mk = DMatrix::<f64>::identity(n, n);
    for k in 1..=n {
        if k > 1 {
            mk = &ad * &mk + DMatrix::<f64>::identity(n, n) * den[n - k + 1];
        }
        num[n - k] = (c.transpose() * &mk * &bd)[(0, 0)];
        den[n - k] = -(&ad * &mk).trace() / k as f64;
    }
    DiscreteTf::new(Poly::new(num), Poly::new(den), ts)
}
