//! `[identify]` of a config: the two experiments of `pilc identify` (the paper's Section 2).
//! Every default is here and in docs/protocol.md section 9.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// How to identify the axis. Any field left out keeps its default.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct IdentifySettings {
    /// Torque constant K_T [N m/A] written to `nominal.toml` (1 when not given: only
    /// J/(R K_T) and D/(R K_T) are identifiable from current and position).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k_t: Option<f64>,
    /// Lead R [m/rad] written to `nominal.toml` (1 when not given).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub r: Option<f64>,
    /// The frequency-response experiment.
    pub frf: FrfSettings,
    /// The rolling-friction test.
    pub friction: FrictionSettings,
}

/// The frequency-response experiment (Fig. 4): a closed loop with a low-bandwidth controller
/// designed on `[nominal]`, a constant-velocity ramp as the reference, and a multisine added to
/// the current.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct FrfSettings {
    /// Closed-loop pole frequency of the identification controller \[Hz\].
    pub bandwidth_hz: f64,
    /// Speed of the ramp the axis follows [m/s], so that it never reverses and its friction
    /// stays at the Coulomb level.
    pub bias_velocity: f64,
    /// Period of the multisine \[s\]; its lowest line is 1/period.
    pub period: f64,
    /// Highest line \[Hz\] (below the Nyquist frequency 1/(2 Ts)).
    pub f_max_hz: f64,
    /// Number of lines, spaced logarithmically from 1/period to f_max_hz.
    pub lines: usize,
    /// Periods run before the measurement (the first fades the excitation and the ramp in).
    pub settle_periods: usize,
    /// Periods measured and averaged.
    pub periods: usize,
    /// The excitation's speed, predicted with `[nominal]`, as a share of `bias_velocity`.
    pub velocity_share: f64,
    /// Fit the rigid model to the lines up to this frequency \[Hz\] (default: all of them).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fit_max_hz: Option<f64>,
}

/// The ultra-low-speed back-and-forth test (Fig. 5).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct FrictionSettings {
    /// Constant speed of each stroke [m/s].
    pub speed: f64,
    /// Travel between reversals \[m\]; the Coulomb level is taken over the second half of each
    /// stroke, so region 1 must end within the first half.
    pub stroke: f64,
    /// Number of strokes (the first starts from rest; each later one follows a reversal).
    pub strokes: usize,
    /// Duration of each turnaround \[s\] (a cosine of the velocity from +speed to -speed).
    pub turn_time: f64,
    /// Closed-loop pole frequency \[Hz\] of its controller, designed on the identified model.
    pub bandwidth_hz: f64,
}

impl Default for FrfSettings {
    fn default() -> Self {
        Self {
            bandwidth_hz: 5.0,
            bias_velocity: 5e-3,
            period: 2.0,
            f_max_hz: 250.0,
            lines: 40,
            settle_periods: 2,
            periods: 3,
            velocity_share: 0.5,
            fit_max_hz: None,
        }
    }
}

impl Default for FrictionSettings {
    fn default() -> Self {
        Self {
            speed: 10e-6,
            stroke: 100e-6,
            strokes: 4,
            turn_time: 0.2,
            bandwidth_hz: 30.0,
        }
    }
}

/// A value of `[identify]` that the experiments cannot run with; each variant names its key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IdentifySettingsError {
    /// A setting that must be a positive number is not.
    #[error("identify.{key} must be a positive number, got {value}")]
    NotPositive {
        /// The key under `[identify]`, e.g. `frf.period`.
        key: &'static str,
        /// Its value.
        value: f64,
    },
    /// `frf.period` is no whole number (at least 8) of samples.
    #[error(
        "identify.frf.period = {period} s must be a whole number (at least 8) of samples of {ts} s"
    )]
    PeriodNotWholeSamples {
        /// `frf.period` \[s\].
        period: f64,
        /// The sample time \[s\].
        ts: f64,
    },
    /// `frf.f_max_hz` is at or above the Nyquist frequency.
    #[error(
        "identify.frf.f_max_hz = {f_max_hz} Hz must be below the Nyquist frequency {nyquist} Hz"
    )]
    AboveNyquist {
        /// `frf.f_max_hz` \[Hz\].
        f_max_hz: f64,
        /// 1/(2 Ts) \[Hz\].
        nyquist: f64,
    },
    /// `frf.lines` is outside 2 ..= the harmonics of 1/period up to f_max_hz.
    #[error(
        "identify.frf.lines = {lines} must be between 2 and {most} (the harmonics of 1/period up \
         to f_max_hz)"
    )]
    Lines {
        /// `frf.lines`.
        lines: usize,
        /// The most lines there are.
        most: usize,
    },
    /// `frf.settle_periods` or `frf.periods` is 0.
    #[error("identify.frf.settle_periods and periods must be at least 1")]
    NoPeriods,
    /// `friction.strokes` is below 2.
    #[error("identify.friction.strokes = {0} must be at least 2 (one reversal)")]
    TooFewStrokes(usize),
    /// `friction.turn_time` is not shorter than half a stroke.
    #[error(
        "identify.friction.turn_time = {turn_time} s must be shorter than half a stroke \
         ({half_stroke} s)"
    )]
    TurnTooLong {
        /// `friction.turn_time` \[s\].
        turn_time: f64,
        /// Half a stroke's duration \[s\].
        half_stroke: f64,
    },
}

impl IdentifySettings {
    /// Checks every value against the sample time `ts` \[s\]; the error names the key.
    pub fn validate(&self, ts: f64) -> Result<(), IdentifySettingsError> {
        let positive = |key: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(IdentifySettingsError::NotPositive { key, value })
            }
        };
        for (key, v) in [("k_t", self.k_t), ("r", self.r)] {
            if let Some(v) = v {
                positive(key, v)?;
            }
        }
        let f = &self.frf;
        positive("frf.bandwidth_hz", f.bandwidth_hz)?;
        positive("frf.bias_velocity", f.bias_velocity)?;
        positive("frf.period", f.period)?;
        positive("frf.f_max_hz", f.f_max_hz)?;
        positive("frf.velocity_share", f.velocity_share)?;
        if let Some(v) = f.fit_max_hz {
            positive("frf.fit_max_hz", v)?;
        }
        let samples = f.period / ts;
        if (samples - samples.round()).abs() > 1e-6 * samples || samples.round() < 8.0 {
            return Err(IdentifySettingsError::PeriodNotWholeSamples {
                period: f.period,
                ts,
            });
        }
        let nyquist = 0.5 / ts;
        if f.f_max_hz >= nyquist {
            return Err(IdentifySettingsError::AboveNyquist {
                f_max_hz: f.f_max_hz,
                nyquist,
            });
        }
        let most = (f.f_max_hz * f.period).floor() as usize;
        if f.lines < 2 || f.lines > most {
            return Err(IdentifySettingsError::Lines {
                lines: f.lines,
                most,
            });
        }
        if f.settle_periods < 1 || f.periods < 1 {
            return Err(IdentifySettingsError::NoPeriods);
        }
        let r = &self.friction;
        positive("friction.speed", r.speed)?;
        positive("friction.stroke", r.stroke)?;
        positive("friction.turn_time", r.turn_time)?;
        positive("friction.bandwidth_hz", r.bandwidth_hz)?;
        if r.strokes < 2 {
            return Err(IdentifySettingsError::TooFewStrokes(r.strokes));
        }
        if r.turn_time >= 0.5 * r.stroke / r.speed {
            return Err(IdentifySettingsError::TurnTooLong {
                turn_time: r.turn_time,
                half_stroke: 0.5 * r.stroke / r.speed,
            });
        }
        Ok(())
    }
}
