//! `[no-ilc]`, `[gradient-ilc]` and `[constrained-ilc]`: the settings of the time-domain methods
//! of the field (docs/protocol.md section 4).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::ilc::Limits;

/// Default `rho_df` \[m^2/A^2\]: enough to make the minimiser unique (G's last column is zero,
/// S_n P_n being strictly proper), far below G's scale (sigma_max(G)^2 ~ 1e-11 m^2/A^2).
pub const DEFAULT_RHO_DF: f64 = 1e-14;

/// Why a setting of a time-domain method is not allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} must be {range}, got {value}")]
pub struct IlcSettingError {
    /// The setting, as the config names it (`[no-ilc] rho_f`).
    pub field: &'static str,
    /// What it must be.
    pub range: &'static str,
    /// The value given.
    pub value: f64,
}

fn check(
    ok: bool,
    field: &'static str,
    range: &'static str,
    value: f64,
) -> Result<(), IlcSettingError> {
    if ok {
        Ok(())
    } else {
        Err(IlcSettingError {
            field,
            range,
            value,
        })
    }
}

fn check_weights(table: [&'static str; 2], rho_f: f64, rho_df: f64) -> Result<(), IlcSettingError> {
    let nonneg = |v: f64| v.is_finite() && v >= 0.0;
    check(nonneg(rho_f), table[0], "finite and >= 0", rho_f)?;
    check(nonneg(rho_df), table[1], "finite and >= 0", rho_df)?;
    check(
        rho_f + rho_df > 0.0,
        table[1],
        "> 0 when rho_f is 0",
        rho_df,
    )
}

/// `[no-ilc]`: the weights of `min ||e - G df||^2 + rho_f ||f + df||^2 + rho_df ||df||^2`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct NoIlcSettings {
    /// Weight on the size of the next feedforward \[m^2/A^2\]: above 0 it trades tracking for a
    /// smaller feedforward (and a learning that no longer converges to e = 0).
    pub rho_f: f64,
    /// Weight on the change of the feedforward from trial to trial \[m^2/A^2\]: larger values
    /// learn more slowly and more robustly against model error.
    pub rho_df: f64,
}

impl Default for NoIlcSettings {
    fn default() -> Self {
        Self {
            rho_f: 0.0,
            rho_df: DEFAULT_RHO_DF,
        }
    }
}

impl NoIlcSettings {
    /// Both weights >= 0, and not both 0.
    pub fn validate(&self) -> Result<(), IlcSettingError> {
        check_weights(
            ["[no-ilc] rho_f", "[no-ilc] rho_df"],
            self.rho_f,
            self.rho_df,
        )
    }
}

/// The word `auto`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub enum Auto {
    /// `auto`.
    #[serde(rename = "auto")]
    Auto,
}

/// `[gradient-ilc] beta`: `"auto"` or a step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum Beta {
    /// 1 / sigma_max(G)^2, sigma_max by power iteration.
    Auto(Auto),
    /// A step \[A^2/m^2\].
    Value(f64),
}

/// `[gradient-ilc]`: `f_next = f + beta G^T e`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct GradientSettings {
    /// The step: `"auto"` (1 / sigma_max(G)^2, the largest step that reduces ||e|| monotonically
    /// on the nominal model) or a number in A^2/m^2 (m^-2 A^2).
    pub beta: Beta,
}

impl Default for GradientSettings {
    fn default() -> Self {
        Self {
            beta: Beta::Auto(Auto::Auto),
        }
    }
}

impl GradientSettings {
    /// A numeric beta is finite and > 0.
    pub fn validate(&self) -> Result<(), IlcSettingError> {
        match self.beta {
            Beta::Auto(_) => Ok(()),
            Beta::Value(b) => check(
                b.is_finite() && b > 0.0,
                "[gradient-ilc] beta",
                "\"auto\" or a finite number > 0",
                b,
            ),
        }
    }
}

/// `[constrained-ilc]`: the `[no-ilc]` cost under the bounds of a drive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ConstrainedSettings {
    /// As `[no-ilc] rho_f` \[m^2/A^2\].
    pub rho_f: f64,
    /// As `[no-ilc] rho_df` \[m^2/A^2\].
    pub rho_df: f64,
    /// Bound on the total current of the next trial as the nominal model predicts it,
    /// |i + T_i (f_next - f)| \[A\] (i: this trial's current, T_i: the nominal input sensitivity).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub i_max: Option<f64>,
    /// Bound on the feedforward |f_next| \[A\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub f_max: Option<f64>,
    /// Bound on the change of the feedforward per sample |f_next - f| \[A\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub df_max: Option<f64>,
}

impl Default for ConstrainedSettings {
    fn default() -> Self {
        Self {
            rho_f: 0.0,
            rho_df: DEFAULT_RHO_DF,
            i_max: None,
            f_max: None,
            df_max: None,
        }
    }
}

impl ConstrainedSettings {
    /// The weights as `[no-ilc]`'s, each bound finite and > 0.
    pub fn validate(&self) -> Result<(), IlcSettingError> {
        check_weights(
            ["[constrained-ilc] rho_f", "[constrained-ilc] rho_df"],
            self.rho_f,
            self.rho_df,
        )?;
        for (field, v) in [
            ("[constrained-ilc] i_max", self.i_max),
            ("[constrained-ilc] f_max", self.f_max),
            ("[constrained-ilc] df_max", self.df_max),
        ] {
            if let Some(v) = v {
                check(v.is_finite() && v > 0.0, field, "finite and > 0", v)?;
            }
        }
        Ok(())
    }

    /// The bounds.
    pub fn limits(&self) -> Limits {
        Limits {
            i_max: self.i_max,
            f_max: self.f_max,
            df_max: self.df_max,
        }
    }
}
