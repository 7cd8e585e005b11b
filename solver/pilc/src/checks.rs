//! What a user should hear about a run before it learns, and while it does: a convergence
//! figure too close to 1, a reference that asks for more current than the drive may give, and
//! S-ILC's error growing trial after trial.

use std::path::PathBuf;

use crate::config::Config;
use crate::design::{measured_warning, Design, MeasuredConvergence, NominalPlant};
use crate::identify::Identification;
use crate::reference::RefSignal;

/// A convergence figure of eq. (12) closer to 1 than this gets a warning.
pub const NEAR_ONE: f64 = 1e-3;

/// The figure with as many digits as it takes not to look like 1 (0.0223, 0.9999988).
pub fn format_gain(g: f64) -> String {
    let gap = (1.0 - g).abs();
    let digits = if gap > 0.0 && gap < 1e-4 {
        (-gap.log10()).ceil() as usize + 1
    } else {
        4
    };
    format!("{g:.digits$}")
}

/// A warning when eq. (12)'s figure is below 1 but within [`NEAR_ONE`] of it.
pub fn convergence_warning(max_gain: f64) -> Option<String> {
    (max_gain < 1.0 && 1.0 - max_gain < NEAR_ONE).then(|| {
        format!(
            "the convergence figure max|Q(1 - S_n P_n L)| = {} is within {NEAR_ONE:e} of 1: the \
             error may shrink very slowly, and on a plant unlike the nominal one not at all \
             (check n_q and the controller)",
            format_gain(max_gain)
        )
    })
}

/// Why `measured_frf` gives no frequency response for eq. (12).
#[derive(Debug, thiserror::Error)]
pub enum MeasuredFrfError {
    /// The file cannot be read.
    #[error("measured_frf {}", path.display())]
    Read {
        /// The `measured_frf` file.
        path: PathBuf,
        /// Why reading failed.
        #[source]
        source: std::io::Error,
    },
    /// The file is no `identified.json`.
    #[error("measured_frf {}: not an identified.json of pilc identify", path.display())]
    NotIdentification {
        /// The `measured_frf` file.
        path: PathBuf,
        /// Why it does not parse.
        #[source]
        source: serde_json::Error,
    },
    /// The identification stopped before its frequency response.
    #[error("measured_frf {}: the identification has no frequency response", path.display())]
    NoResponse {
        /// The `measured_frf` file.
        path: PathBuf,
    },
    /// Measured at another sample time than the run's.
    #[error("measured_frf {}: measured at ts = {measured} s, the run samples at {run} s", path.display())]
    SampleTime {
        /// The `measured_frf` file.
        path: PathBuf,
        /// Its sample time \[s\].
        measured: f64,
        /// The run's \[s\].
        run: f64,
    },
    /// The response has no lines.
    #[error("measured_frf {}: the frequency response has no lines", path.display())]
    NoLines {
        /// The `measured_frf` file.
        path: PathBuf,
    },
}

/// Eq. (12) of `design` on the frequency response in `config.measured_frf` (an
/// `identified.json`), with its warning when it reaches 1; `None` without that setting.
pub fn measured_frf(
    config: &Config,
    design: &Design,
) -> Result<Option<(MeasuredConvergence, Option<String>)>, MeasuredFrfError> {
    let Some(path) = &config.measured_frf else {
        return Ok(None);
    };
    let text = std::fs::read_to_string(path).map_err(|source| MeasuredFrfError::Read {
        path: path.clone(),
        source,
    })?;
    let id: Identification =
        serde_json::from_str(&text).map_err(|source| MeasuredFrfError::NotIdentification {
            path: path.clone(),
            source,
        })?;
    let frf = id
        .frf
        .ok_or_else(|| MeasuredFrfError::NoResponse { path: path.clone() })?;
    let h = &frf.response;
    if (id.ts - design.settings.ts).abs() > 1e-12 * id.ts {
        return Err(MeasuredFrfError::SampleTime {
            path: path.clone(),
            measured: id.ts,
            run: design.settings.ts,
        });
    }
    let p: Vec<_> = (0..h.len()).map(|l| h.value(l)).collect();
    let m = design
        .measured_convergence(&h.freq_hz, &p)
        .ok_or_else(|| MeasuredFrfError::NoLines { path: path.clone() })?;
    let warning = measured_warning(&m, &path.display().to_string());
    Ok(Some((m, warning)))
}

/// The largest rigid-body current the nominal model needs to follow `sig` \[A\]:
/// max |J/(R K_T) r_ddot + D/(R K_T) r_dot| (friction comes on top).
pub fn planned_current(nominal: &NominalPlant, sig: &RefSignal) -> f64 {
    let [m, c] = nominal.theta();
    sig.r_ddot
        .iter()
        .zip(&sig.r_dot)
        .fold(0.0, |peak: f64, (a, v)| peak.max((m * a + c * v).abs()))
}

/// How the growth warning starts.
pub const GROWTH_WARNING: &str = "the RMS error grew three trials in a row";

/// Growth over the three trials that counts as "growing", not creeping at the noise floor.
pub const GROWTH: f64 = 1.05;

/// A warning when the last four RMS values (oldest first) grew three trials in a row, by
/// [`GROWTH`] or more in all.
pub fn growth_warning(rms: &[f64]) -> Option<String> {
    let last = rms.get(rms.len().checked_sub(4)?..)?;
    let grew = last.windows(2).all(|w| w[1] > w[0]) && last[3] >= GROWTH * last[0];
    grew.then(|| {
        let um: Vec<String> = last.iter().map(|v| format!("{:.4}", v * 1e6)).collect();
        format!(
            "{GROWTH_WARNING} ({} um): the learning may be diverging on \
             this plant (eq. (12) holds for the nominal model only; raise n_q or lower the \
             controller bandwidth)",
            um.join(" -> ")
        )
    })
}

/// `value` as a percentage with enough decimals to show it is below `limit` (both fractions):
/// 0.009996 against 0.01 is "0.9996 %", never "1.00 %".
pub fn percent_below(value: f64, limit: f64) -> String {
    for decimals in 2..=8 {
        let text = format!("{:.decimals$}", 100.0 * value);
        if text.parse::<f64>().is_ok_and(|v| v < 100.0 * limit) {
            return format!("{text} %");
        }
    }
    format!("{:e} %", 100.0 * value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gain_digits() {
        assert_eq!(format_gain(0.0223), "0.0223");
        assert_eq!(format_gain(0.9999988), "0.9999988");
        assert!(convergence_warning(0.9999988)
            .unwrap()
            .contains("0.9999988"));
        assert!(convergence_warning(0.0223).is_none());
        assert!(convergence_warning(1.2).is_none(), "refused elsewhere");
    }

    #[test]
    fn growth_needs_three_increases() {
        assert!(growth_warning(&[1.0, 2.0, 3.0]).is_none());
        assert!(growth_warning(&[1.0, 2.0, 2.0, 3.0]).is_none());
        assert!(
            growth_warning(&[1.0, 1.01, 1.02, 1.03]).is_none(),
            "creeping"
        );
        let w = growth_warning(&[5.0, 1e-6, 2e-6, 3e-6, 4e-6]).unwrap();
        assert!(w.contains("1.0000 -> 2.0000 -> 3.0000 -> 4.0000 um"), "{w}");
    }

    #[test]
    fn shares_never_round_up_to_the_limit() {
        assert_eq!(percent_below(0.009996, 0.01), "0.9996 %");
        assert_eq!(percent_below(0.005, 0.01), "0.50 %");
    }

    #[test]
    fn planned_current_of_a_sine() {
        let nominal = NominalPlant::default();
        let sig = RefSignal {
            r_dot: vec![0.0, 1e-3],
            r_ddot: vec![2.0, 0.0],
            ..RefSignal::zeros(2)
        };
        let [m, c] = nominal.theta();
        assert_eq!(planned_current(&nominal, &sig), (2.0 * m).max(1e-3 * c));
    }
}
