//! The learning methods a run compares (docs/protocol.md section 4), by name.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A learning method (docs/protocol.md section 4).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, JsonSchema,
)]
pub enum Method {
    /// Standard ILC, eq. (8).
    #[serde(rename = "s-ilc")]
    SIlc,
    /// P-ILC with `[bases] conv-pilc`, by default the conventional [r_ddot, r_dot], eq. (16).
    #[serde(rename = "conv-pilc")]
    ConvPilc,
    /// P-ILC with `[bases] prop-pilc`, by default the proposed [r_ddot, r_dot, b_rf], eq. (19).
    #[serde(rename = "prop-pilc")]
    PropPilc,
}

/// A method name that is none of [`Method::ALL`].
#[derive(Debug, thiserror::Error)]
#[error("unknown method `{0}` (expected s-ilc, conv-pilc or prop-pilc)")]
pub struct UnknownMethod(pub String);

impl Method {
    /// Every method, in the order runs and tables list them.
    pub const ALL: [Method; 3] = [Method::SIlc, Method::ConvPilc, Method::PropPilc];

    /// The name in configs, folders and tables: `s-ilc`, `conv-pilc`, `prop-pilc`.
    pub fn name(self) -> &'static str {
        match self {
            Method::SIlc => "s-ilc",
            Method::ConvPilc => "conv-pilc",
            Method::PropPilc => "prop-pilc",
        }
    }

    /// The method named `s` (its [`Method::name`]).
    pub fn parse(s: &str) -> Result<Self, UnknownMethod> {
        Self::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| UnknownMethod(s.to_string()))
    }
}
