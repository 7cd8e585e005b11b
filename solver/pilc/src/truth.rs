//! What P-ILC's theta means physically for a ball-screw stage (eq. 19): the feedforward
//! `f = J/(R K_T) r_ddot + D/(R K_T) r_dot + T_c/K_T b_rf`. The one place where plant
//! parameters become the true theta.

//!
//! The truth exists only where it is known: the plant reports J, D, K_T, R and T_c (as
//! BallScrewStage does), or the config gives `[truth]`. Otherwise every function here says
//! None, and nothing downstream invents it.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::plant::Parameters;

/// The plant parameters the true theta is made of, by their FMU names.
pub const PARAMETERS: [&str; 5] = ["J", "D", "K_T", "R", "T_c"];

/// `[truth]`: the plant's physical parameters when it does not report them under
/// BallScrewStage's names (any other FMU), spelled as in `[nominal]`. When given, it is the
/// truth of the run (`theta_true`, the true-value lines of the figures).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TruthSettings {
    /// Inertia [kg m^2].
    #[serde(rename = "J")]
    pub j: f64,
    /// Viscous friction [N m s/rad].
    #[serde(rename = "D")]
    pub d: f64,
    /// Torque constant [N m/A].
    #[serde(rename = "K_T")]
    pub k_t: f64,
    /// Lead [m/rad].
    #[serde(rename = "R")]
    pub r: f64,
    /// Coulomb friction [N m].
    #[serde(rename = "T_c")]
    pub t_c: f64,
}

/// A `[truth]` value that is no physical parameter.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TruthError {
    /// J, K_T or R is not a positive number.
    #[error("truth.{key} must be a positive number, got {value}")]
    NotPositive {
        /// The key: `J`, `K_T` or `R`.
        key: &'static str,
        /// Its value.
        value: f64,
    },
    /// D or T_c is negative or not a number.
    #[error("truth.{key} must be a number >= 0, got {value}")]
    Negative {
        /// The key: `D` or `T_c`.
        key: &'static str,
        /// Its value.
        value: f64,
    },
}

impl TruthSettings {
    /// J, K_T and R must be positive, D and T_c at least 0.
    pub fn validate(&self) -> Result<(), TruthError> {
        for (key, value) in [("J", self.j), ("K_T", self.k_t), ("R", self.r)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(TruthError::NotPositive { key, value });
            }
        }
        for (key, value) in [("D", self.d), ("T_c", self.t_c)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(TruthError::Negative { key, value });
            }
        }
        Ok(())
    }
}

/// The truth of a run: `[truth]` when given, else the plant's own parameters when it reports
/// all five, else None.
pub fn truth_of(parameters: &Parameters, given: Option<&TruthSettings>) -> Option<TruthSettings> {
    if let Some(t) = given {
        return Some(*t);
    }
    let [j, d, k_t, r, t_c] = PARAMETERS.map(|name| parameters.get(name).copied());
    Some(TruthSettings {
        j: j?,
        d: d?,
        k_t: k_t?,
        r: r?,
        t_c: t_c?,
    })
}

/// The true theta of a run (see [`truth_of`]).
pub fn theta_true_of(parameters: &Parameters, given: Option<&TruthSettings>) -> Option<[f64; 3]> {
    truth_of(parameters, given).map(|t| theta(t.j, t.d, t.k_t, t.r, t.t_c))
}

/// `[J/(R K_T), D/(R K_T), T_c/K_T]` [A s^2/m, A s/m, A].
pub fn theta(j: f64, d: f64, k_t: f64, r: f64, t_c: f64) -> [f64; 3] {
    [j / (r * k_t), d / (r * k_t), t_c / k_t]
}

/// The true theta of a plant that reports J, D, K_T, R and T_c; None when any is missing.
pub fn theta_true(parameters: &Parameters) -> Option<[f64; 3]> {
    let [j, d, k_t, r, t_c] = PARAMETERS.map(|name| parameters.get(name).copied());
    Some(theta(j?, d?, k_t?, r?, t_c?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_config_truth_is_the_truth_of_a_plant_without_its_names() {
        let given = TruthSettings {
            j: 0.012,
            d: 0.15,
            k_t: 0.9,
            r: 1e-2 / (2.0 * std::f64::consts::PI),
            t_c: 2.5,
        };
        let other: Parameters = [("inertia".to_string(), 0.012)].into_iter().collect();
        assert_eq!(theta_true_of(&other, None), None, "never invented");
        let th = theta_true_of(&other, Some(&given)).unwrap();
        assert_eq!(th, theta(0.012, 0.15, 0.9, given.r, 2.5));
        assert!(given.validate().is_ok());
        assert!(TruthSettings { k_t: 0.0, ..given }.validate().is_err());
    }

    #[test]
    fn protocol_defaults_and_missing_parameters() {
        let mut p: Parameters = [("J", 0.015), ("D", 0.1), ("K_T", 0.715), ("R", 1.91e-3)]
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect();
        assert_eq!(theta_true(&p), None, "T_c missing");
        p.insert("T_c".into(), 3.2);
        let th = theta_true(&p).unwrap();
        // docs/protocol.md: [10.984, 73.225, 4.4755] to the digits quoted.
        for (got, want, tol) in [
            (th[0], 10.984, 1e-3),
            (th[1], 73.225, 1e-3),
            (th[2], 4.4755, 1e-4),
        ] {
            assert!((got - want).abs() < tol, "{got} vs {want}");
        }
    }
}
