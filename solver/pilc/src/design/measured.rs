//! Eq. (12) on a measured frequency response: the learning filters L and Q and the controller C
//! are designed on the nominal model, but the loop they act on is the plant's. With the measured
//! `P(e^{jw})` (X/I of `pilc identify`, the sampled plant behind its zero-order hold) the
//! process sensitivity is `S P = P / (1 + C P)` and the figure `|Q (1 - S P L)|` at each line.
//! It covers the measured lines only: above the highest, nothing is known.

use std::f64::consts::PI;

use nalgebra::Complex;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::Design;

/// Eq. (12) evaluated on measured lines.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct MeasuredConvergence {
    /// max over the lines of |Q (1 - S P L)|.
    pub max_gain: f64,
    /// The line where it is attained \[Hz\].
    pub max_gain_freq_hz: f64,
    /// Lines evaluated.
    pub lines: usize,
    /// The highest of them \[Hz\].
    pub highest_line_hz: f64,
}

impl Design {
    /// `|Q (1 - S P L)|` at each of `freq_hz` for the measured `p` (X/I [m/A]) there.
    pub fn measured_gains(&self, freq_hz: &[f64], p: &[Complex<f64>]) -> Vec<f64> {
        assert_eq!(freq_hz.len(), p.len(), "one response per line");
        let ts = self.settings.ts;
        freq_hz
            .iter()
            .zip(p)
            .map(|(f, &p)| {
                let w = 2.0 * PI * f * ts;
                let c = self.controller.discrete.freq_response(w);
                let sp = p / (Complex::new(1.0, 0.0) + c * p);
                let e = (Complex::new(1.0, 0.0) - sp * self.l_freq_response(w)).norm();
                self.q_freq_response(w).abs() * e
            })
            .collect()
    }

    /// Eq. (12) on the measured lines; `None` without lines.
    pub fn measured_convergence(
        &self,
        freq_hz: &[f64],
        p: &[Complex<f64>],
    ) -> Option<MeasuredConvergence> {
        let gains = self.measured_gains(freq_hz, p);
        let (k, &g) = gains.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1))?;
        Some(MeasuredConvergence {
            max_gain: g,
            max_gain_freq_hz: freq_hz[k],
            lines: freq_hz.len(),
            highest_line_hz: freq_hz.iter().copied().fold(0.0, f64::max),
        })
    }
}

/// The warning when eq. (12) on the measured response reaches 1 (`source` names where the
/// response comes from).
pub fn measured_warning(m: &MeasuredConvergence, source: &str) -> Option<String> {
    (m.max_gain >= 1.0).then(|| {
        format!(
            "eq. (12) on the frequency response measured in {source} reaches \
             max|Q(1 - S P L)| = {:.4} at {:.1} Hz (>= 1; {} lines up to {:.1} Hz): on this plant \
             S-ILC and the S-ILC step of P-ILC may diverge (raise design.n_q or lower \
             design.bandwidth_hz)",
            m.max_gain, m.max_gain_freq_hz, m.lines, m.highest_line_hz
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::{DesignSettings, NominalPlant};

    /// Fed the nominal model's own sampled response, eq. (12) "measured" equals the design's
    /// grid figure at the same frequencies. Tolerance 1e-9 relative: S P is formed here from P
    /// and C, there from the closed-loop polynomial, so the two differ by round-off only.
    #[test]
    fn the_nominal_response_gives_the_design_figure() {
        let settings = DesignSettings {
            grid_points: 50,
            ..DesignSettings::default()
        };
        let d = Design::new(&NominalPlant::default(), &settings).unwrap();
        let curves = d.gain_curves();
        let freq: Vec<f64> = curves[..49].iter().map(|c| c.0).collect();
        let p: Vec<Complex<f64>> = freq
            .iter()
            .map(|f| d.pn.freq_response(2.0 * PI * f * settings.ts))
            .collect();
        let got = d.measured_gains(&freq, &p);
        for ((f, _, want), got) in curves.iter().zip(&got) {
            assert!(
                (got - want).abs() <= 1e-9 * want.max(1e-12),
                "{f} Hz: {got} vs {want}"
            );
        }
        let m = d.measured_convergence(&freq, &p).unwrap();
        assert!(m.max_gain < 1.0 && measured_warning(&m, "x").is_none());
    }
}
