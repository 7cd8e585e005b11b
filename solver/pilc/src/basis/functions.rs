//! One basis function of P-ILC's Psi(r) (docs/bases.md): what it computes from the sampled
//! reference, the name and unit of its theta component, and its config form (a bare string for
//! a function without settings, `{ fn = "...", setting = ... }` otherwise).

use std::f64::consts::TAU;
use std::fmt;

use schemars::JsonSchema;
use serde::de::{self, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::{b_dahl, b_rf, motion_sign};
use crate::reference::RefSignal;

/// A basis function: one column of Psi(r).
#[derive(Clone, Debug, PartialEq)]
pub enum BasisFn {
    /// r_ddot [m/s^2]; theta: J/(R K_T) [A s^2/m].
    RDdot,
    /// r_dot [m/s]; theta: D/(R K_T) [A s/m].
    RDot,
    /// b_rf (eq. 18) with its slope width \[m\] (None: the config's global `x_mu`); theta: T_c/K_T \[A\].
    BRf {
        /// Its slope width \[m\] (None: the global `x_mu`).
        x_mu: Option<f64>,
    },
    /// The Dahl-shaped friction function with the width of region 1 \[m\] (None: twice the
    /// global `x_mu`, the paper's ratio); theta: T_c/K_T \[A\].
    BDahl {
        /// The width of region 1 \[m\] (None: twice the global `x_mu`).
        x_region: Option<f64>,
    },
    /// Jerk r_dddot [m/s^3]; theta [A s^3/m].
    RDddot,
    /// Snap r_ddddot [m/s^4]; theta [A s^4/m].
    RDdddot,
    /// sign(r_dot), 0 at rest (`motion_sign`); theta \[A\].
    SignRDot,
    /// b_rf sin(2 pi r / lambda), lambda \[m\] > 0; theta \[A\].
    BRfSin {
        /// Period of the ripple in r \[m\].
        lambda: f64,
        /// Slope width of its b_rf \[m\] (None: the global `x_mu`).
        x_mu: Option<f64>,
    },
    /// b_rf cos(2 pi r / lambda), lambda \[m\] > 0; theta \[A\].
    BRfCos {
        /// Period of the ripple in r \[m\].
        lambda: f64,
        /// Slope width of its b_rf \[m\] (None: the global `x_mu`).
        x_mu: Option<f64>,
    },
    /// A user column `name` of a CSV reference, sampled as r; theta [A per column unit].
    Column {
        /// The column's name in the CSV header.
        name: String,
    },
}

/// The `fn` names, in the order of the documentation.
pub const FN_NAMES: [&str; 10] = [
    "r_ddot",
    "r_dot",
    "b_rf",
    "b_dahl",
    "r_dddot",
    "r_ddddot",
    "sign_r_dot",
    "b_rf_sin",
    "b_rf_cos",
    "column",
];

/// Why a basis function cannot give its column.
#[derive(Debug, thiserror::Error)]
pub enum BasisError {
    /// A `column` function on a reference without that column.
    #[error(
        "basis function `column` (name = {name:?}) needs the column `{name}` of a CSV reference; \
         the reference has {}",
        if available.is_empty() { "no user column".to_string() } else { format!("only {}", available.join(", ")) }
    )]
    MissingColumn {
        /// The column the function reads.
        name: String,
        /// The user columns the reference has.
        available: Vec<String>,
    },
}

/// Why a `[bases]` entry is no basis function.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BasisSpecError {
    /// A `fn` name that does not exist.
    #[error("unknown basis function `{0}` (expected {list})", list = FN_NAMES.join(", "))]
    UnknownFunction(String),
    /// A setting the function does not have.
    #[error(
        "basis function `{function}` has no setting `{setting}`{}",
        if allowed.is_empty() {
            format!(" (it has none: write it as the string \"{function}\")")
        } else {
            format!(" (its settings: {})", allowed.join(", "))
        }
    )]
    NoSuchSetting {
        /// The function's `fn` name.
        function: String,
        /// The setting given.
        setting: &'static str,
        /// The settings it has.
        allowed: &'static [&'static str],
    },
    /// `b_rf_sin` or `b_rf_cos` without `lambda`.
    #[error("basis function `{0}` needs `lambda`, the period of the ripple in r [m]")]
    NeedsLambda(String),
    /// `column` without `name`.
    #[error("basis function `column` needs `name`, the column of the reference CSV")]
    NeedsColumnName,
    /// A length setting that is not a positive number.
    #[error("basis function `{function}`: {setting} must be a positive number [m], got {value}")]
    NotPositive {
        /// The function's `fn` name.
        function: &'static str,
        /// The setting: `x_mu`, `x_region` or `lambda`.
        setting: &'static str,
        /// Its value.
        value: f64,
    },
    /// `column` with an empty name.
    #[error("basis function `column`: name must not be empty")]
    EmptyColumnName,
}

impl BasisFn {
    /// Its `fn` name in the config.
    pub fn fn_name(&self) -> &'static str {
        match self {
            BasisFn::RDdot => "r_ddot",
            BasisFn::RDot => "r_dot",
            BasisFn::BRf { .. } => "b_rf",
            BasisFn::BDahl { .. } => "b_dahl",
            BasisFn::RDddot => "r_dddot",
            BasisFn::RDdddot => "r_ddddot",
            BasisFn::SignRDot => "sign_r_dot",
            BasisFn::BRfSin { .. } => "b_rf_sin",
            BasisFn::BRfCos { .. } => "b_rf_cos",
            BasisFn::Column { .. } => "column",
        }
    }

    /// The name of its theta component (before a list makes it unique).
    pub fn parameter_name(&self) -> String {
        match self {
            BasisFn::RDdot => "J/(R K_T)".into(),
            BasisFn::RDot => "D/(R K_T)".into(),
            BasisFn::BRf { .. } | BasisFn::BDahl { .. } => "T_c/K_T".into(),
            BasisFn::RDddot => "k_jerk".into(),
            BasisFn::RDdddot => "k_snap".into(),
            BasisFn::SignRDot => "k_sign".into(),
            BasisFn::BRfSin { .. } => "k_rf_sin".into(),
            BasisFn::BRfCos { .. } => "k_rf_cos".into(),
            BasisFn::Column { name } => format!("k_{name}"),
        }
    }

    /// The unit of its theta component (current per unit of the column).
    pub fn parameter_unit(&self) -> String {
        match self {
            BasisFn::RDdot => "A s^2/m".into(),
            BasisFn::RDot => "A s/m".into(),
            BasisFn::RDddot => "A s^3/m".into(),
            BasisFn::RDdddot => "A s^4/m".into(),
            BasisFn::BRf { .. }
            | BasisFn::BDahl { .. }
            | BasisFn::SignRDot
            | BasisFn::BRfSin { .. }
            | BasisFn::BRfCos { .. } => "A".into(),
            BasisFn::Column { name } => format!("A per unit of {name}"),
        }
    }

    /// Which component of the physical theta [J/(R K_T), D/(R K_T), T_c/K_T] it estimates.
    pub fn physical_index(&self) -> Option<usize> {
        match self {
            BasisFn::RDdot => Some(0),
            BasisFn::RDot => Some(1),
            BasisFn::BRf { .. } | BasisFn::BDahl { .. } => Some(2),
            _ => None,
        }
    }

    /// True for the friction terms (b_rf and its periodic forms, the sign): what the trial
    /// files keep as the friction compensation.
    pub fn is_friction(&self) -> bool {
        matches!(
            self,
            BasisFn::BRf { .. }
                | BasisFn::BDahl { .. }
                | BasisFn::SignRDot
                | BasisFn::BRfSin { .. }
                | BasisFn::BRfCos { .. }
        )
    }

    /// Its slope width: its own x_mu, else `global`.
    pub fn x_mu_or(&self, global: f64) -> f64 {
        match self {
            BasisFn::BRf { x_mu } | BasisFn::BRfSin { x_mu, .. } | BasisFn::BRfCos { x_mu, .. } => {
                x_mu.unwrap_or(global)
            }
            _ => global,
        }
    }

    /// Its region-1 width (b_dahl): its own x_region, else twice `global_x_mu`.
    pub fn x_region_or(&self, global_x_mu: f64) -> f64 {
        match self {
            BasisFn::BDahl { x_region: Some(v) } => *v,
            _ => 2.0 * global_x_mu,
        }
    }

    /// Its column on the sampled reference `sig`; `x_mu` is the config's global slope width.
    pub fn column(&self, sig: &RefSignal, x_mu: f64) -> Result<Vec<f64>, BasisError> {
        let x_region = self.x_region_or(x_mu);
        let x_mu = self.x_mu_or(x_mu);
        Ok(match self {
            BasisFn::RDdot => sig.r_ddot.clone(),
            BasisFn::RDot => sig.r_dot.clone(),
            BasisFn::BRf { .. } => b_rf(&sig.r, &sig.r_dot, x_mu),
            BasisFn::BDahl { .. } => b_dahl(&sig.r, &sig.r_dot, x_region),
            BasisFn::RDddot => sig.r_dddot.clone(),
            BasisFn::RDdddot => sig.r_ddddot.clone(),
            BasisFn::SignRDot => motion_sign(&sig.r_dot),
            BasisFn::BRfSin { lambda, .. } => periodic(sig, x_mu, *lambda, f64::sin),
            BasisFn::BRfCos { lambda, .. } => periodic(sig, x_mu, *lambda, f64::cos),
            BasisFn::Column { name } => {
                sig.columns
                    .get(name)
                    .cloned()
                    .ok_or_else(|| BasisError::MissingColumn {
                        name: name.clone(),
                        available: sig.columns.keys().cloned().collect(),
                    })?
            }
        })
    }

    /// Checks its settings (the config reader calls it on every entry).
    fn check(self) -> Result<Self, BasisSpecError> {
        let pos = |setting: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(BasisSpecError::NotPositive {
                    function: self.fn_name(),
                    setting,
                    value,
                })
            }
        };
        match &self {
            BasisFn::BRf { x_mu } => x_mu.map_or(Ok(()), |v| pos("x_mu", v))?,
            BasisFn::BDahl { x_region } => x_region.map_or(Ok(()), |v| pos("x_region", v))?,
            BasisFn::BRfSin { lambda, x_mu } | BasisFn::BRfCos { lambda, x_mu } => {
                pos("lambda", *lambda)?;
                x_mu.map_or(Ok(()), |v| pos("x_mu", v))?;
            }
            BasisFn::Column { name } if name.trim().is_empty() => {
                return Err(BasisSpecError::EmptyColumnName)
            }
            _ => {}
        }
        Ok(self)
    }
}

/// b_rf(x_mu) times wave(2 pi r / lambda), sample by sample (the C export does the same
/// operations: `b * sin(TAU * r / lambda)`).
fn periodic(sig: &RefSignal, x_mu: f64, lambda: f64, wave: fn(f64) -> f64) -> Vec<f64> {
    b_rf(&sig.r, &sig.r_dot, x_mu)
        .iter()
        .zip(&sig.r)
        .map(|(b, r)| b * wave(TAU * r / lambda))
        .collect()
}

impl fmt::Display for BasisFn {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.fn_name())?;
        let mut settings = Vec::new();
        match self {
            BasisFn::BRf { x_mu } => settings.extend(x_mu.map(|v| format!("x_mu = {v:e}"))),
            BasisFn::BDahl { x_region } => {
                settings.extend(x_region.map(|v| format!("x_region = {v:e}")))
            }
            BasisFn::BRfSin { lambda, x_mu } | BasisFn::BRfCos { lambda, x_mu } => {
                settings.push(format!("lambda = {lambda:e}"));
                settings.extend(x_mu.map(|v| format!("x_mu = {v:e}")));
            }
            BasisFn::Column { name } => settings.push(format!("name = {name:?}")),
            _ => {}
        }
        if !settings.is_empty() {
            write!(f, " ({})", settings.join(", "))?;
        }
        Ok(())
    }
}

impl Serialize for BasisFn {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let settings: Vec<(&str, Setting)> = match self {
            BasisFn::BRf { x_mu: Some(v) } => vec![("x_mu", Setting::Num(*v))],
            BasisFn::BDahl { x_region: Some(v) } => vec![("x_region", Setting::Num(*v))],
            BasisFn::BRfSin { lambda, x_mu } | BasisFn::BRfCos { lambda, x_mu } => {
                let mut v = vec![("lambda", Setting::Num(*lambda))];
                v.extend(x_mu.map(|x| ("x_mu", Setting::Num(x))));
                v
            }
            BasisFn::Column { name } => vec![("name", Setting::Text(name))],
            _ => return s.serialize_str(self.fn_name()),
        };
        let mut map = s.serialize_map(Some(settings.len() + 1))?;
        map.serialize_entry("fn", self.fn_name())?;
        for (k, v) in settings {
            match v {
                Setting::Num(x) => map.serialize_entry(k, &x)?,
                Setting::Text(t) => map.serialize_entry(k, t)?,
            }
        }
        map.end()
    }
}

enum Setting<'a> {
    Num(f64),
    Text(&'a str),
}

impl<'de> Deserialize<'de> for BasisFn {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(EntryVisitor)
    }
}

/// The entry's function, with its settings checked.
fn build(
    name: &str,
    lambda: Option<f64>,
    x_mu: Option<f64>,
    x_region: Option<f64>,
    column: Option<String>,
) -> Result<BasisFn, BasisSpecError> {
    let allowed: &'static [&'static str] = match name {
        "b_rf" => &["x_mu"],
        "b_dahl" => &["x_region"],
        "b_rf_sin" | "b_rf_cos" => &["lambda", "x_mu"],
        "column" => &["name"],
        n if FN_NAMES.contains(&n) => &[],
        n => return Err(BasisSpecError::UnknownFunction(n.to_string())),
    };
    for (key, given) in [
        ("lambda", lambda.is_some()),
        ("x_mu", x_mu.is_some()),
        ("x_region", x_region.is_some()),
        ("name", column.is_some()),
    ] {
        if given && !allowed.contains(&key) {
            return Err(BasisSpecError::NoSuchSetting {
                function: name.to_string(),
                setting: key,
                allowed,
            });
        }
    }
    let need_lambda = || lambda.ok_or_else(|| BasisSpecError::NeedsLambda(name.to_string()));
    let f = match name {
        "r_ddot" => BasisFn::RDdot,
        "r_dot" => BasisFn::RDot,
        "b_rf" => BasisFn::BRf { x_mu },
        "b_dahl" => BasisFn::BDahl { x_region },
        "r_dddot" => BasisFn::RDddot,
        "r_ddddot" => BasisFn::RDdddot,
        "sign_r_dot" => BasisFn::SignRDot,
        "b_rf_sin" => BasisFn::BRfSin {
            lambda: need_lambda()?,
            x_mu,
        },
        "b_rf_cos" => BasisFn::BRfCos {
            lambda: need_lambda()?,
            x_mu,
        },
        _ => BasisFn::Column {
            name: column.ok_or(BasisSpecError::NeedsColumnName)?,
        },
    };
    f.check()
}

struct EntryVisitor;

impl<'de> Visitor<'de> for EntryVisitor {
    type Value = BasisFn;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a basis function: a name such as \"r_dot\", or a table { fn = \"...\", ... }")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<BasisFn, E> {
        build(v, None, None, None, None).map_err(E::custom)
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<BasisFn, A::Error> {
        let (mut name, mut lambda, mut x_mu, mut x_region, mut column) =
            (None, None, None, None, None);
        while let Some(key) = map.next_key::<String>()? {
            match key.as_str() {
                "fn" => name = Some(map.next_value::<String>()?),
                "lambda" => lambda = Some(map.next_value::<f64>()?),
                "x_mu" => x_mu = Some(map.next_value::<f64>()?),
                "x_region" => x_region = Some(map.next_value::<f64>()?),
                "name" => column = Some(map.next_value::<String>()?),
                other => {
                    return Err(de::Error::custom(format!(
                    "unknown key `{other}` in a basis function (expected fn, lambda, x_mu, x_region, name)"
                )))
                }
            }
        }
        let name = name.ok_or_else(|| de::Error::custom("a basis function table needs `fn`"))?;
        build(&name, lambda, x_mu, x_region, column).map_err(de::Error::custom)
    }
}

/// The config form of a basis function, for the JSON schema only.
#[derive(JsonSchema)]
#[serde(untagged)]
#[allow(dead_code)]
pub(super) enum EntrySchema {
    /// A function without settings: r_ddot, r_dot, b_rf, b_dahl, r_dddot, r_ddddot, sign_r_dot.
    Name(String),
    /// A function with settings.
    Table {
        /// One of r_ddot, r_dot, b_rf, b_dahl, r_dddot, r_ddddot, sign_r_dot, b_rf_sin, b_rf_cos,
        /// column.
        #[serde(rename = "fn")]
        function: String,
        /// b_rf_sin, b_rf_cos: the period of the ripple in r [m] (> 0).
        lambda: Option<f64>,
        /// b_rf, b_rf_sin, b_rf_cos: the slope width [m] (default: the global `x_mu`).
        x_mu: Option<f64>,
        /// b_dahl: the width of region 1 [m] (default: twice the global `x_mu`).
        x_region: Option<f64>,
        /// column: the CSV column's name.
        name: Option<String>,
    },
}

impl JsonSchema for BasisFn {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "BasisFn".into()
    }

    fn json_schema(g: &mut schemars::SchemaGenerator) -> schemars::Schema {
        EntrySchema::json_schema(g)
    }
}
