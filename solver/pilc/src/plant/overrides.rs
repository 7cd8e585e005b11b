//! `[plant]` of a config: parameters written to the plant before it is initialised.

use std::collections::BTreeMap;

use ballscrew_model::{FrictionModel, Params};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Plant parameters to write before initialisation; `None` keeps the plant's own start value.
/// Names are the FMU's variable names.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PlantOverrides {
    #[serde(rename = "J", skip_serializing_if = "Option::is_none")]
    pub j: Option<f64>,
    #[serde(rename = "D", skip_serializing_if = "Option::is_none")]
    pub d: Option<f64>,
    #[serde(rename = "K_T", skip_serializing_if = "Option::is_none")]
    pub k_t: Option<f64>,
    #[serde(rename = "R", skip_serializing_if = "Option::is_none")]
    pub r: Option<f64>,
    #[serde(rename = "T_c", skip_serializing_if = "Option::is_none")]
    pub t_c: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub x_region: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub x_mu: Option<f64>,
    /// `none`, `dahl` or `approx`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction_model: Option<FrictionName>,
    /// Any other FMU variables by name (Real, Integer or Enumeration), e.g. a test fixture's
    /// fault parameters. FMU plants only.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub fmu_parameters: BTreeMap<String, f64>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum FrictionName {
    None,
    Dahl,
    Approx,
}

impl From<FrictionName> for FrictionModel {
    fn from(f: FrictionName) -> Self {
        match f {
            FrictionName::None => FrictionModel::None,
            FrictionName::Dahl => FrictionModel::Dahl,
            FrictionName::Approx => FrictionModel::Approx,
        }
    }
}

impl PlantOverrides {
    /// The Real overrides as (FMU variable name, value).
    pub(crate) fn reals(&self) -> Vec<(&'static str, f64)> {
        let all = [
            ("J", self.j),
            ("D", self.d),
            ("K_T", self.k_t),
            ("R", self.r),
            ("T_c", self.t_c),
            ("x_region", self.x_region),
            ("x_mu", self.x_mu),
        ];
        all.into_iter()
            .filter_map(|(n, v)| v.map(|v| (n, v)))
            .collect()
    }

    /// Where a plant parameter `name` goes in a config's TOML: `plant.<name>` for the stage's
    /// own keys, `plant.fmu_parameters.<name>` for any other FMU variable.
    pub fn parameter_path(name: &str) -> Vec<String> {
        const OWN: [&str; 8] = [
            "J",
            "D",
            "K_T",
            "R",
            "T_c",
            "x_region",
            "x_mu",
            "friction_model",
        ];
        if OWN.contains(&name) {
            vec!["plant".into(), name.into()]
        } else {
            vec!["plant".into(), "fmu_parameters".into(), name.into()]
        }
    }

    /// The model crate's parameters: defaults with these overrides applied.
    pub fn apply_to(&self, mut p: Params) -> Params {
        let set = |dst: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *dst = v;
            }
        };
        set(&mut p.j, self.j);
        set(&mut p.d, self.d);
        set(&mut p.k_t, self.k_t);
        set(&mut p.r, self.r);
        set(&mut p.t_c, self.t_c);
        set(&mut p.x_region, self.x_region);
        set(&mut p.x_mu, self.x_mu);
        if let Some(f) = self.friction_model {
            p.friction = f.into();
        }
        p
    }
}
