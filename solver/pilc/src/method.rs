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
    /// Norm-optimal ILC on the lifted nominal S_n P_n (`[no-ilc]`).
    #[serde(rename = "no-ilc")]
    NoIlc,
    /// Gradient ILC, f + beta G^T e (`[gradient-ilc]`).
    #[serde(rename = "gradient-ilc")]
    GradientIlc,
    /// Norm-optimal ILC with bounds on current, feedforward and its change (`[constrained-ilc]`).
    #[serde(rename = "constrained-ilc")]
    ConstrainedIlc,
    /// Psi(r) theta with `[bases] hybrid-pilc` plus a residual learned as S-ILC learns, dropped
    /// at a change of reference.
    #[serde(rename = "hybrid-pilc")]
    HybridPilc,
}

/// A method name that is none of [`Method::ALL`].
#[derive(Debug, thiserror::Error)]
#[error(
    "unknown method `{0}` (expected s-ilc, conv-pilc, prop-pilc, no-ilc, gradient-ilc, \
     constrained-ilc or hybrid-pilc)"
)]
pub struct UnknownMethod(pub String);

impl Method {
    /// Every method, in the order runs and tables list them.
    pub const ALL: [Method; 7] = [
        Method::SIlc,
        Method::ConvPilc,
        Method::PropPilc,
        Method::NoIlc,
        Method::GradientIlc,
        Method::ConstrainedIlc,
        Method::HybridPilc,
    ];

    /// The paper's three methods, which a run compares unless `methods` says otherwise.
    pub const PAPER: [Method; 3] = [Method::SIlc, Method::ConvPilc, Method::PropPilc];

    /// The name in configs, folders and tables: `s-ilc`, `conv-pilc`, `prop-pilc`.
    pub fn name(self) -> &'static str {
        match self {
            Method::SIlc => "s-ilc",
            Method::ConvPilc => "conv-pilc",
            Method::PropPilc => "prop-pilc",
            Method::NoIlc => "no-ilc",
            Method::GradientIlc => "gradient-ilc",
            Method::ConstrainedIlc => "constrained-ilc",
            Method::HybridPilc => "hybrid-pilc",
        }
    }

    /// Whether its feedforward is a learned time signal of the trial (S-ILC and the
    /// norm-optimal, gradient and constrained methods), not Psi(r) theta alone.
    pub fn learns_a_signal(self) -> bool {
        matches!(
            self,
            Method::SIlc | Method::NoIlc | Method::GradientIlc | Method::ConstrainedIlc
        )
    }

    /// The method named `s` (its [`Method::name`]).
    pub fn parse(s: &str) -> Result<Self, UnknownMethod> {
        Self::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| UnknownMethod(s.to_string()))
    }
}
