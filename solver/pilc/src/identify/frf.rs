//! The frequency response from current to position at the excited lines, from whole periods of
//! a periodic steady state. Only the excited lines are needed, so each is one direct DFT sum
//! (O(M) per line and period) rather than a whole FFT.

use std::f64::consts::PI;

use nalgebra::Complex;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The measured frequency response at the excited lines.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Frf {
    /// Frequency of each line \[Hz\].
    pub freq_hz: Vec<f64>,
    /// Real part of X/I at each line [m/A].
    pub re: Vec<f64>,
    /// Imaginary part of X/I [m/A].
    pub im: Vec<f64>,
    /// Standard error of X/I over the measured periods [m/A] (0 with one period).
    pub std: Vec<f64>,
}

impl Frf {
    /// Exact data (no standard error): the response `h` at the lines `freq_hz`.
    #[cfg(test)]
    pub(crate) fn exact(freq_hz: &[f64], h: &[Complex<f64>]) -> Self {
        Frf {
            freq_hz: freq_hz.to_vec(),
            re: h.iter().map(|v| v.re).collect(),
            im: h.iter().map(|v| v.im).collect(),
            std: vec![0.0; freq_hz.len()],
        }
    }

    /// X/I at line `l` [m/A].
    pub fn value(&self, l: usize) -> Complex<f64> {
        Complex::new(self.re[l], self.im[l])
    }

    /// Number of lines.
    pub fn len(&self) -> usize {
        self.freq_hz.len()
    }

    /// Whether it has no lines.
    pub fn is_empty(&self) -> bool {
        self.freq_hz.is_empty()
    }
}

/// DFT coefficient of `y[0..m]` at harmonic `h` of 1/m, with `table[q] = e^{-j 2 pi q / m}`.
fn dft_line(y: &[f64], h: usize, table: &[Complex<f64>]) -> Complex<f64> {
    let m = table.len();
    y.iter()
        .enumerate()
        .fold(Complex::new(0.0, 0.0), |acc, (n, &v)| {
            acc + table[(n * h) % m] * v
        })
}

/// X/I at `harmonics` of the period of `m` samples, from the `periods` whole periods that start
/// at sample `start` of `x` (the position's periodic part \[m\]) and `i` (current \[A\]). The
/// estimate is the ratio of the spectra summed over periods; its standard error is that of the
/// per-period ratios.
pub fn estimate(
    x: &[f64],
    i: &[f64],
    harmonics: &[usize],
    m: usize,
    start: usize,
    periods: usize,
    ts: f64,
) -> Frf {
    assert!(
        start + periods * m <= x.len().min(i.len()),
        "record too short"
    );
    let table: Vec<Complex<f64>> = (0..m)
        .map(|q| Complex::from_polar(1.0, -2.0 * PI * q as f64 / m as f64))
        .collect();
    let mut frf = Frf {
        freq_hz: Vec::with_capacity(harmonics.len()),
        re: Vec::with_capacity(harmonics.len()),
        im: Vec::with_capacity(harmonics.len()),
        std: Vec::with_capacity(harmonics.len()),
    };
    for &h in harmonics {
        let mut xs = Complex::new(0.0, 0.0);
        let mut is = Complex::new(0.0, 0.0);
        let mut ratios = Vec::with_capacity(periods);
        for p in 0..periods {
            let w = start + p * m..start + (p + 1) * m;
            let xp = dft_line(&x[w.clone()], h, &table);
            let ip = dft_line(&i[w], h, &table);
            xs += xp;
            is += ip;
            ratios.push(xp / ip);
        }
        let value = xs / is;
        let std = if periods > 1 {
            let var =
                ratios.iter().map(|r| (r - value).norm_sqr()).sum::<f64>() / (periods - 1) as f64;
            (var / periods as f64).sqrt()
        } else {
            0.0
        };
        frf.freq_hz.push(h as f64 / (m as f64 * ts));
        frf.re.push(value.re);
        frf.im.push(value.im);
        frf.std.push(std);
    }
    frf
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A known filter's steady-state response gives its frequency response back at each line.
    #[test]
    fn recovers_a_first_order_lag() {
        let (m, ts, a) = (400, 1e-3, 0.9);
        let harmonics = [1, 5, 20, 77];
        let n = 4 * m;
        let u: Vec<f64> = (0..n)
            .map(|k| {
                harmonics
                    .iter()
                    .map(|&h| (2.0 * PI * (h * k % m) as f64 / m as f64 + h as f64).cos())
                    .sum()
            })
            .collect();
        // y[k] = a y[k-1] + u[k-1]: H(z) = z^-1 / (1 - a z^-1).
        let mut y = vec![0.0; n];
        for k in 1..n {
            y[k] = a * y[k - 1] + u[k - 1];
        }
        let frf = estimate(&y, &u, &harmonics, m, 2 * m, 2, ts);
        for (l, &h) in harmonics.iter().enumerate() {
            let z = Complex::from_polar(1.0, 2.0 * PI * h as f64 / m as f64);
            let want = 1.0 / (z - a);
            let got = frf.value(l);
            // a^(2m) = 0.9^800 ~ 1e-37: the start-up transient is gone; round-off remains.
            assert!((got - want).norm() < 1e-10 * want.norm(), "line {h}");
            assert!((frf.freq_hz[l] - h as f64 / 0.4).abs() < 1e-12);
        }
    }
}
