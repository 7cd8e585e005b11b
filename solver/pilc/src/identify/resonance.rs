//! A vibration mode in the measured frequency response: the rigid model (1) in series with a
//! second-order mode `G(s) = (2 zeta w_r s + w_r^2) / (s^2 + 2 zeta w_r s + w_r^2)`, the exact
//! ratio of a two-inertia drive train (current on the motor side, position on the table side,
//! no viscous term) to its rigid body. The series model is discretised with the zero-order
//! hold, like the rigid fit ([`super::fit`]), and m, c, w_r and zeta are fitted together to
//! every line by Levenberg-Marquardt on ln(H/P). The lines of an identification are log-spaced
//! (17 % apart by default), coarser than a lightly damped peak: the fit, not the highest line,
//! gives the frequency.

use std::f64::consts::PI;

use nalgebra::{Complex, DMatrix, DVector};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::fit::RigidFit;
use super::frf::Frf;
use crate::design::tf;

/// A mode is reported when it fits the lines at least this many times better (RMS of ln(H/P))
/// than the rigid model does.
const BETTER_BY: f64 = 2.0;
/// Damping ratios the coarse search starts from.
const ZETA_GRID: [f64; 4] = [0.01, 0.03, 0.1, 0.3];
/// Resonance frequencies the coarse search tries, as a share of each line's frequency.
const SHARES: [f64; 5] = [0.85, 0.92, 1.0, 1.08, 1.17];

/// The fitted mode and the rigid part fitted with it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ResonanceFit {
    /// Resonance frequency w_r / (2 pi) \[Hz\].
    pub frequency_hz: f64,
    /// Damping ratio of the mode.
    pub damping_ratio: f64,
    /// J/(R K_T) [A s^2/m] fitted with the mode.
    pub m: f64,
    /// D/(R K_T) [A s/m] fitted with the mode.
    pub c: f64,
    /// RMS of ln(H/P) over all lines, with the mode.
    pub rms_relative_misfit: f64,
    /// RMS of ln(H/P) over all lines, with the rigid model alone.
    pub rigid_rms_relative_misfit: f64,
}

/// The ZOH response at `freq_hz` of `1/(m s^2 + c s)` in series with the mode `(f_r, zeta)`.
pub fn zoh_response(
    m: f64,
    c: f64,
    f_r: f64,
    zeta: f64,
    ts: f64,
    freq_hz: &[f64],
) -> Vec<Complex<f64>> {
    let w = 2.0 * PI * f_r;
    // States: the mode (q, q'), then the rigid body's position and speed.
    #[rustfmt::skip]
    let a = DMatrix::from_row_slice(4, 4, &[
        0.0,        1.0,              0.0, 0.0,
        -w * w,     -2.0 * zeta * w,  0.0, 0.0,
        0.0,        0.0,              0.0, 1.0,
        w * w / m,  2.0 * zeta * w / m, 0.0, -c / m,
    ]);
    let b = DVector::from_vec(vec![0.0, 1.0, 0.0, 0.0]);
    let out = DVector::from_vec(vec![0.0, 0.0, 1.0, 0.0]);
    let p = tf::zoh(&a, &b, &out, ts);
    freq_hz
        .iter()
        .map(|f| p.freq_response(2.0 * PI * f * ts))
        .collect()
}

/// ln(H/P) as [log-magnitude, phase] per line for parameters `[m, c, f_r, zeta]`.
fn residuals(h: &[Complex<f64>], freq: &[f64], ts: f64, p: &[f64; 4]) -> DVector<f64> {
    let model = zoh_response(p[0], p[1], p[2], p[3], ts, freq);
    let mut r = DVector::zeros(2 * h.len());
    for (l, (hl, pl)) in h.iter().zip(model).enumerate() {
        let q = (hl / pl).ln();
        r[2 * l] = q.re;
        r[2 * l + 1] = q.im; // the principal branch: the phase error in (-pi, pi]
    }
    r
}

fn cost(h: &[Complex<f64>], freq: &[f64], ts: f64, p: &[f64; 4]) -> f64 {
    let c = residuals(h, freq, ts, p).norm_squared();
    if c.is_finite() {
        c
    } else {
        f64::INFINITY
    }
}

fn admissible(p: &[f64; 4], f_max: f64) -> bool {
    p[0] > 0.0 && p[1].is_finite() && p[2] > 0.0 && p[2] < f_max && p[3] > 0.0 && p[3] < 1.0
}

/// Fits a mode to `frf`, starting from `rigid`; `None` when no mode in the measured band fits
/// the lines `BETTER_BY` times better than the rigid model.
pub fn fit_resonance(frf: &Frf, ts: f64, rigid: &RigidFit) -> Option<ResonanceFit> {
    if frf.len() < 4 {
        return None;
    }
    let h: Vec<Complex<f64>> = (0..frf.len()).map(|l| frf.value(l)).collect();
    let freq = &frf.freq_hz;
    let f_max = 0.5 / ts;
    let rigid_cost = {
        let model = super::fit::zoh_response(rigid.m, rigid.c, ts, freq);
        h.iter()
            .zip(model)
            .map(|(hl, pl)| (hl / pl).ln().norm_sqr())
            .sum::<f64>()
    };
    // Coarse search: a mode near each line, at a few dampings.
    let mut best = [rigid.m, rigid.c, freq[freq.len() / 2], 0.1];
    let mut best_cost = f64::INFINITY;
    for &f in freq {
        for share in SHARES {
            for zeta in ZETA_GRID {
                let p = [rigid.m, rigid.c, f * share, zeta];
                if !admissible(&p, f_max) {
                    continue;
                }
                let c = cost(&h, freq, ts, &p);
                if c < best_cost {
                    best_cost = c;
                    best = p;
                }
            }
        }
    }
    if !best_cost.is_finite() {
        return None;
    }
    let (p, c) = levenberg_marquardt(&h, freq, ts, best, best_cost, f_max);
    let lines = (2 * h.len()) as f64;
    let fit = ResonanceFit {
        frequency_hz: p[2],
        damping_ratio: p[3],
        m: p[0],
        c: p[1],
        rms_relative_misfit: (c / lines).sqrt(),
        rigid_rms_relative_misfit: (rigid_cost / lines).sqrt(),
    };
    let in_band = fit.frequency_hz >= freq[0] && fit.frequency_hz <= freq[freq.len() - 1];
    (in_band && fit.rms_relative_misfit * BETTER_BY <= fit.rigid_rms_relative_misfit).then_some(fit)
}

/// Levenberg-Marquardt on the four parameters with a central-difference Jacobian (the loop is
/// the rigid fit's, in four dimensions; see [`super::fit`] for why it is written here).
fn levenberg_marquardt(
    h: &[Complex<f64>],
    freq: &[f64],
    ts: f64,
    mut p: [f64; 4],
    mut c: f64,
    f_max: f64,
) -> ([f64; 4], f64) {
    let mut r = residuals(h, freq, ts, &p);
    let mut lambda = 1e-3;
    for _ in 0..200 {
        let mut j = DMatrix::zeros(r.len(), 4);
        for k in 0..4 {
            let step = 1e-6 * p[k].abs().max(if k == 1 { p[0] } else { 1e-12 });
            let (mut up, mut down) = (p, p);
            up[k] += step;
            down[k] -= step;
            let d = (residuals(h, freq, ts, &up) - residuals(h, freq, ts, &down)) / (2.0 * step);
            j.set_column(k, &d);
        }
        let jtj = j.transpose() * &j;
        let g = j.transpose() * &r;
        let mut improved = false;
        for _ in 0..30 {
            let damped = &jtj + DMatrix::from_diagonal(&jtj.diagonal()) * lambda;
            let Some(step) = damped.lu().solve(&(-&g)) else {
                lambda *= 10.0;
                continue;
            };
            let trial = [
                p[0] + step[0],
                p[1] + step[1],
                p[2] + step[2],
                p[3] + step[3],
            ];
            if !admissible(&trial, f_max) {
                lambda *= 10.0;
                continue;
            }
            let r_new = residuals(h, freq, ts, &trial);
            let c_new = r_new.norm_squared();
            if c_new.is_finite() && c_new <= c {
                let small = (0..4).all(|k| (step[k] / p[k].abs().max(1e-300)).abs() < 1e-12);
                p = trial;
                r = r_new;
                lambda = (lambda / 10.0).max(1e-12);
                improved = !small && c_new < c;
                c = c_new;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    (p, c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::fit::fit_rigid;

    /// The default identification's 40 log-spaced lines from 0.5 to 250 Hz.
    fn lines() -> Vec<f64> {
        let ratio: f64 = (250.0f64 / 0.5).powf(1.0 / 39.0);
        (0..40).map(|k| 0.5 * ratio.powi(k)).collect()
    }

    /// Exact ZOH data of a 143 Hz, zeta = 0.03 mode midway between two lines (132 and 155 Hz):
    /// the fit finds the mode to 1e-6 relative (the data are exact; the bound allows the
    /// finite-difference Jacobian's stopping point), though no line lies within 10 Hz of it.
    #[test]
    fn finds_a_mode_between_the_lines() {
        let (m, c, ts) = (10.984, 73.225, 1e-3);
        let freq = lines();
        assert!(freq.iter().all(|f| (f - 143.0).abs() > 10.0));
        let frf = Frf::exact(&freq, &zoh_response(m, c, 143.0, 0.03, ts, &freq));
        let rigid = fit_rigid(&frf, ts, Some(50.0)).unwrap();
        let fit = fit_resonance(&frf, ts, &rigid).expect("a mode");
        assert!((fit.frequency_hz / 143.0 - 1.0).abs() < 1e-6, "{fit:?}");
        assert!((fit.damping_ratio / 0.03 - 1.0).abs() < 1e-6, "{fit:?}");
        assert!((fit.m / m - 1.0).abs() < 1e-6, "{fit:?}");
        assert!(fit.rms_relative_misfit < 1e-6);
    }

    /// A rigid body has no mode to report.
    #[test]
    fn a_rigid_body_has_none() {
        let (m, c, ts) = (10.984, 73.225, 1e-3);
        let freq = lines();
        let h = crate::identify::fit::zoh_response(m, c, ts, &freq);
        // 0.1 % multiplicative noise so that the rigid misfit is not 0.
        let h: Vec<Complex<f64>> = h
            .iter()
            .enumerate()
            .map(|(k, v)| v * (1.0 + 1e-3 * ((k * 7919) % 13) as f64 / 13.0))
            .collect();
        let frf = Frf::exact(&freq, &h);
        let rigid = fit_rigid(&frf, ts, None).unwrap();
        assert_eq!(fit_resonance(&frf, ts, &rigid), None);
    }
}
