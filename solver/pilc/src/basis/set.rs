//! A list of basis functions (Psi's columns, in order), and the `[bases]` table that gives one
//! per P-ILC method. Conventional and proposed P-ILC are two presets of it (eqs. 16, 19).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::functions::{BasisError, BasisFn};
use crate::method::Method;
use crate::reference::RefSignal;

/// The basis functions of one P-ILC method: never empty.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(try_from = "Vec<BasisFn>", into = "Vec<BasisFn>")]
pub struct BasisSet(Vec<BasisFn>);

/// A bases list without functions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("a bases list is empty: give at least one basis function")]
pub struct EmptyBasisList;

impl TryFrom<Vec<BasisFn>> for BasisSet {
    type Error = EmptyBasisList;

    fn try_from(v: Vec<BasisFn>) -> Result<Self, EmptyBasisList> {
        Self::new(v)
    }
}

impl From<BasisSet> for Vec<BasisFn> {
    fn from(s: BasisSet) -> Self {
        s.0
    }
}

impl BasisSet {
    /// The list of `functions`, in order; an empty one is an error.
    pub fn new(functions: Vec<BasisFn>) -> Result<Self, EmptyBasisList> {
        if functions.is_empty() {
            return Err(EmptyBasisList);
        }
        Ok(Self(functions))
    }

    /// [r_ddot, r_dot]: conventional P-ILC, eq. (16).
    pub fn conventional() -> Self {
        Self(vec![BasisFn::RDdot, BasisFn::RDot])
    }

    /// [r_ddot, r_dot, b_rf] with the global x_mu: proposed P-ILC, eq. (19).
    pub fn proposed() -> Self {
        Self(vec![
            BasisFn::RDdot,
            BasisFn::RDot,
            BasisFn::BRf { x_mu: None },
        ])
    }

    /// The functions, in column order.
    pub fn functions(&self) -> &[BasisFn] {
        &self.0
    }

    /// Number of components of theta (columns of Psi).
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Always false: a set has at least one function.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Names of theta's components, unique: a name that comes again gets " (2)", " (3)", ...
    pub fn parameter_names(&self) -> Vec<String> {
        let base: Vec<String> = self.0.iter().map(BasisFn::parameter_name).collect();
        base.iter()
            .enumerate()
            .map(|(k, name)| {
                let before = base[..k].iter().filter(|n| *n == name).count();
                if before == 0 {
                    name.clone()
                } else {
                    format!("{name} ({})", before + 1)
                }
            })
            .collect()
    }

    /// Units of theta's components, in order.
    pub fn parameter_units(&self) -> Vec<String> {
        self.0.iter().map(BasisFn::parameter_unit).collect()
    }

    /// For each component, the index into the physical theta [J/(R K_T), D/(R K_T), T_c/K_T]
    /// it estimates: the first r_ddot, r_dot and b_rf of the list (a second one, or a b_rf with
    /// another x_mu than the first, has no true value of its own).
    pub fn physical_indices(&self) -> Vec<Option<usize>> {
        let mut seen = [false; 3];
        self.0
            .iter()
            .map(|f| {
                let i = f.physical_index()?;
                (!std::mem::replace(&mut seen[i], true)).then_some(i)
            })
            .collect()
    }

    /// The columns of Psi(r) on `sig`; `x_mu` is the global slope width.
    pub fn columns(&self, sig: &RefSignal, x_mu: f64) -> Result<Vec<Vec<f64>>, BasisError> {
        self.0.iter().map(|f| f.column(sig, x_mu)).collect()
    }

    /// The user columns the list reads from a CSV reference.
    pub fn user_columns(&self) -> Vec<&str> {
        self.0
            .iter()
            .filter_map(|f| match f {
                BasisFn::Column { name } => Some(name.as_str()),
                _ => None,
            })
            .collect()
    }

    /// The friction compensation of a trial: sum of theta_k Psi_k over the friction terms
    /// (theta_3 b_rf for proposed P-ILC); None without a friction term.
    pub fn compensation(&self, cols: &[Vec<f64>], theta: &[f64]) -> Option<Vec<f64>> {
        let mut terms = self
            .0
            .iter()
            .zip(cols.iter().zip(theta))
            .filter(|(f, _)| f.is_friction())
            .map(|(_, ct)| ct);
        let (c, th) = terms.next()?;
        let mut out: Vec<f64> = c.iter().map(|b| th * b).collect();
        for (c, th) in terms {
            for (o, b) in out.iter_mut().zip(c) {
                *o += th * b;
            }
        }
        Some(out)
    }

    /// The list in words: `r_ddot, r_dot, b_rf_sin (lambda = 2e-3)`.
    pub fn describe(&self) -> String {
        self.0
            .iter()
            .map(|f| f.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// `[bases]`: the basis functions of each P-ILC method, e.g.
/// `prop-pilc = ["r_ddot", "r_dot", "b_rf", { fn = "b_rf_sin", lambda = 2e-3 }]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct Bases {
    /// Conventional P-ILC (default [r_ddot, r_dot], eq. 16).
    #[serde(rename = "conv-pilc")]
    pub conv_pilc: BasisSet,
    /// Proposed P-ILC (default [r_ddot, r_dot, b_rf], eq. 19).
    #[serde(rename = "prop-pilc")]
    pub prop_pilc: BasisSet,
    /// The parametric part of hybrid P-ILC (default: the proposed [r_ddot, r_dot, b_rf]).
    #[serde(rename = "hybrid-pilc", skip_serializing_if = "is_proposed")]
    pub hybrid_pilc: BasisSet,
}

fn is_proposed(set: &BasisSet) -> bool {
    *set == BasisSet::proposed()
}

impl Default for Bases {
    fn default() -> Self {
        Self {
            conv_pilc: BasisSet::conventional(),
            prop_pilc: BasisSet::proposed(),
            hybrid_pilc: BasisSet::proposed(),
        }
    }
}

impl Bases {
    /// The list of a method with parameters (P-ILC, and hybrid P-ILC's parametric part);
    /// None for the methods that learn a time signal alone.
    pub fn of(&self, method: Method) -> Option<&BasisSet> {
        match method {
            Method::SIlc | Method::NoIlc | Method::GradientIlc | Method::ConstrainedIlc => None,
            Method::ConvPilc => Some(&self.conv_pilc),
            Method::PropPilc => Some(&self.prop_pilc),
            Method::HybridPilc => Some(&self.hybrid_pilc),
        }
    }
}

impl std::fmt::Display for BasisSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.describe())
    }
}
