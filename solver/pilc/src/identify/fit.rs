//! The rigid model (1) fitted to a measured frequency response. The plant is driven through a
//! zero-order hold and sampled at Ts, so the model fitted is the ZOH discretisation of
//! `1/(m s^2 + c s)` (`design::tf::zoh`), with `m = J/(R K_T)` [A s^2/m] and `c = D/(R K_T)`
//! [A s/m]. The residual of each line is `ln(H / P(m, c))` (log-magnitude error and phase
//! error), so every line counts by its relative error whatever its magnitude.
//!
//! The two-parameter Levenberg-Marquardt loop is written here: the `levenberg-marquardt` crate
//! is built on another nalgebra than the workspace's, and the loop is a few lines.

use nalgebra::{Complex, DMatrix, DVector, Matrix2, Vector2};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::frf::Frf;
use crate::design::{tf, NominalPlant};

/// The fitted rigid model and its uncertainty.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RigidFit {
    /// J/(R K_T) [A s^2/m].
    pub m: f64,
    /// D/(R K_T) [A s/m].
    pub c: f64,
    /// Standard error of m from the residual and the Jacobian (the usual least-squares
    /// covariance s^2 (J^T J)^-1).
    pub m_std: f64,
    /// Standard error of c, likewise.
    pub c_std: f64,
    /// Correlation of the two estimates.
    pub correlation: f64,
    /// RMS of the residuals ln(H/P) over the fitted lines: the typical relative misfit.
    pub rms_relative_misfit: f64,
    /// Lines fitted.
    pub lines_used: usize,
    /// Gauss-Newton iterations taken.
    pub iterations: usize,
}

/// Why the rigid model cannot be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Fewer than two lines below `fit_max_hz`.
    #[error("fewer than two lines to fit (identify.frf.fit_max_hz too low?)")]
    TooFewLines,
    /// The fitted m or c is no rigid body's.
    #[error(
        "the response is not that of a rigid body: the fit gives m = {m:.4e} A s^2/m, c = {c:.4e} A s/m"
    )]
    NotRigid {
        /// The fitted J/(R K_T) [A s^2/m].
        m: f64,
        /// The fitted D/(R K_T) [A s/m].
        c: f64,
    },
}

/// The ZOH model's response at `freq_hz` for sample time `ts`.
pub fn zoh_response(m: f64, c: f64, ts: f64, freq_hz: &[f64]) -> Vec<Complex<f64>> {
    let (a, b, cv) = NominalPlant {
        j: m,
        d: c,
        k_t: 1.0,
        r: 1.0,
    }
    .state_space();
    let p = tf::zoh(&a, &b, &cv, ts);
    freq_hz
        .iter()
        .map(|f| p.freq_response(2.0 * std::f64::consts::PI * f * ts))
        .collect()
}

/// The continuous model (1), `1/(m s^2 + c s)` at s = j 2 pi f.
pub fn continuous_response(m: f64, c: f64, freq_hz: &[f64]) -> Vec<Complex<f64>> {
    freq_hz
        .iter()
        .map(|f| {
            let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
            1.0 / (s * s * m + s * c)
        })
        .collect()
}

/// ln(H/P) as [log-magnitude, phase] per line.
fn residuals(h: &[Complex<f64>], freq: &[f64], ts: f64, p: Vector2<f64>) -> DVector<f64> {
    let model = zoh_response(p[0], p[1], ts, freq);
    let mut r = DVector::zeros(2 * h.len());
    for (l, (hl, pl)) in h.iter().zip(model).enumerate() {
        let q = (hl / pl).ln();
        r[2 * l] = q.re;
        r[2 * l + 1] = q.im;
    }
    r
}

/// Starting point: the continuous model with the ZOH's half-sample delay removed,
/// `(m s^2 + c s) H e^{j w Ts/2} = 1`, solved by linear least squares in the relative sense.
fn initial(h: &[Complex<f64>], freq: &[f64], ts: f64) -> Vector2<f64> {
    let rows = 2 * h.len();
    let mut a = DMatrix::zeros(rows, 2);
    let mut b = DVector::zeros(rows);
    for (l, (hl, f)) in h.iter().zip(freq).enumerate() {
        let w = 2.0 * std::f64::consts::PI * f;
        let s = Complex::new(0.0, w);
        let hc = hl * Complex::from_polar(1.0, 0.5 * w * ts);
        let (u, v) = (s * s * hc, s * hc);
        a[(2 * l, 0)] = u.re;
        a[(2 * l, 1)] = v.re;
        a[(2 * l + 1, 0)] = u.im;
        a[(2 * l + 1, 1)] = v.im;
        b[2 * l] = 1.0;
    }
    let x = a
        .svd(true, true)
        .solve(&b, 1e-14)
        .unwrap_or_else(|_| DVector::from_vec(vec![f64::NAN, f64::NAN]));
    Vector2::new(x[0], x[1])
}

/// Fits m and c to the lines of `frf` at or below `max_hz`, sample time `ts`.
pub fn fit_rigid(frf: &Frf, ts: f64, max_hz: Option<f64>) -> Result<RigidFit, FitError> {
    let used: Vec<usize> = (0..frf.len())
        .filter(|&l| max_hz.is_none_or(|f| frf.freq_hz[l] <= f))
        .collect();
    if used.len() < 2 {
        return Err(FitError::TooFewLines);
    }
    let h: Vec<Complex<f64>> = used.iter().map(|&l| frf.value(l)).collect();
    let freq: Vec<f64> = used.iter().map(|&l| frf.freq_hz[l]).collect();
    let mut p = initial(&h, &freq, ts);
    if !(p[0].is_finite() && p[0] > 0.0 && p[1].is_finite()) {
        return Err(FitError::NotRigid { m: p[0], c: p[1] });
    }
    // Finite-difference steps: relative to m, and for c relative to the larger of |c| and the
    // damping that would put the corner at the lowest line.
    let scale = |p: &Vector2<f64>| {
        Vector2::new(
            p[0].abs(),
            p[1].abs()
                .max(p[0].abs() * 2.0 * std::f64::consts::PI * freq[0]),
        )
    };
    let jacobian = |p: &Vector2<f64>| {
        let s = scale(p);
        let mut j = DMatrix::zeros(2 * h.len(), 2);
        for k in 0..2 {
            let mut step = Vector2::zeros();
            step[k] = 1e-6 * s[k];
            let up = residuals(&h, &freq, ts, p + step);
            let down = residuals(&h, &freq, ts, p - step);
            j.set_column(k, &((up - down) / (2.0 * step[k])));
        }
        j
    };
    let mut r = residuals(&h, &freq, ts, p);
    let mut cost = r.norm_squared();
    let mut lambda = 1e-3;
    let mut iterations = 0;
    for _ in 0..100 {
        iterations += 1;
        let j = jacobian(&p);
        let jtj: Matrix2<f64> = (j.transpose() * &j).fixed_view::<2, 2>(0, 0).into_owned();
        let g: Vector2<f64> = (j.transpose() * &r).fixed_view::<2, 1>(0, 0).into_owned();
        let mut improved = false;
        let mut converged = false;
        for _ in 0..30 {
            let damped = jtj + Matrix2::from_diagonal(&jtj.diagonal()) * lambda;
            let Some(step) = damped.lu().solve(&(-g)) else {
                lambda *= 10.0;
                continue;
            };
            let trial = p + step;
            if trial[0].is_nan() || trial[0] <= 0.0 {
                lambda *= 10.0;
                continue;
            }
            let r_new = residuals(&h, &freq, ts, trial);
            let c_new = r_new.norm_squared();
            if c_new.is_finite() && c_new <= cost {
                let s = scale(&p);
                converged = (step[0] / s[0]).abs() < 1e-12 && (step[1] / s[1]).abs() < 1e-12;
                p = trial;
                r = r_new;
                cost = c_new;
                lambda = (lambda / 10.0).max(1e-12);
                improved = true;
                break;
            }
            lambda *= 10.0;
        }
        if !improved || converged {
            break;
        }
    }
    if !(p[0] > 0.0 && p[1].is_finite()) {
        return Err(FitError::NotRigid { m: p[0], c: p[1] });
    }
    let j = jacobian(&p);
    let dof = (2 * h.len()).saturating_sub(2).max(1) as f64;
    let s2 = cost / dof;
    let jtj: Matrix2<f64> = (j.transpose() * &j).fixed_view::<2, 2>(0, 0).into_owned();
    let cov = jtj.try_inverse().map(|inv| inv * s2);
    let (m_std, c_std, correlation) = match cov {
        Some(cov) => {
            let (sm, sc) = (cov[(0, 0)].sqrt(), cov[(1, 1)].sqrt());
            let rho = if sm > 0.0 && sc > 0.0 {
                cov[(0, 1)] / (sm * sc)
            } else {
                0.0
            };
            (sm, sc, rho)
        }
        None => (f64::INFINITY, f64::INFINITY, 0.0),
    };
    Ok(RigidFit {
        m: p[0],
        c: p[1],
        m_std,
        c_std,
        correlation,
        rms_relative_misfit: (cost / (2 * h.len()) as f64).sqrt(),
        lines_used: h.len(),
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines() -> Vec<f64> {
        (0..30).map(|k| 0.5 * 1.2f64.powi(k)).collect()
    }

    /// Exact ZOH data: the fit returns m and c to round-off (1e-9 relative allows for the
    /// finite-difference Jacobian's stopping point).
    #[test]
    fn recovers_exact_zoh_data() {
        let (m, c, ts) = (10.984, 73.225, 1e-3);
        let freq = lines();
        let frf = Frf::exact(&freq, &zoh_response(m, c, ts, &freq));
        let fit = fit_rigid(&frf, ts, None).unwrap();
        assert!((fit.m / m - 1.0).abs() < 1e-9, "{fit:?}");
        assert!((fit.c / c - 1.0).abs() < 1e-9, "{fit:?}");
        assert!(fit.rms_relative_misfit < 1e-9);
    }

    /// Fitting the continuous model (1) to ZOH data would be wrong: the continuous response
    /// differs from the sampled one by the half-sample delay, and a fit that ignored it would
    /// land elsewhere. This guards against fitting P(jw): the ZOH fit of continuous data must
    /// show a misfit and a biased m.
    #[test]
    fn continuous_data_is_not_a_zoh_model() {
        let (m, c, ts) = (10.984, 73.225, 1e-3);
        let freq = lines();
        let frf = Frf::exact(&freq, &continuous_response(m, c, &freq));
        let fit = fit_rigid(&frf, ts, None).unwrap();
        assert!(fit.rms_relative_misfit > 1e-3, "{fit:?}");
    }

    #[test]
    fn a_spring_is_not_a_rigid_body() {
        // x/i = 1/(k + c s): no integrator, no inertia.
        let freq = lines();
        let h: Vec<_> = freq
            .iter()
            .map(|f| 1.0 / Complex::new(1e4, 2.0 * std::f64::consts::PI * f))
            .collect();
        let frf = Frf::exact(&freq, &h);
        assert!(matches!(
            fit_rigid(&frf, 1e-3, None),
            Err(FitError::NotRigid { .. })
        ));
    }
}
