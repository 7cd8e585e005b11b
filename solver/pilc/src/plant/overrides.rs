//! `[plant]` of a config: which variables a trial uses (`[plant.variables]`), the parameters
//! written to the plant before it is initialised, and how often it is stepped per sample.
//!
//! Parameters have one mechanism: every one, whether spelled as BallScrewStage's own key
//! (`[plant] J = ...`, `friction_model = "approx"`), under `[plant.parameters]` or under the
//! older `[plant.fmu_parameters]`, becomes an entry of [`PlantOverrides::settings`] under the
//! plant's variable name, and is typed and checked against the plant's model description
//! before it is instantiated (`parameters::resolve`).

use std::collections::BTreeMap;

use ballscrew_model::FrictionModel;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::parameters::ParamValue;
use super::variables::VariableMap;

/// Plant settings; a parameter left out keeps the plant's own start value. Names are the
/// plant's variable names.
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
    /// Which variables are the current [A], the position [m] and the friction torque [N m]
    /// (BallScrewStage's `i`, `x`, `T_f` by default), with their unit conversion.
    #[serde(skip_serializing_if = "is_default")]
    pub variables: VariableMap,
    /// Any Real, Integer, Boolean or Enumeration parameter (or input, held constant) by name:
    /// a number, true/false, or an enumeration item's name.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub parameters: BTreeMap<String, ParamValue>,
    /// The older spelling of `parameters`, numbers only (an Integer or Enumeration by its
    /// value).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub fmu_parameters: BTreeMap<String, f64>,
    /// Plant steps per sample: each sample's current is held over `substeps` equal steps
    /// (for an FMU whose steps must be shorter than Ts). Default 1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub substeps: Option<usize>,
}

fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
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

/// One parameter the config sets: the table it is under, the variable name and the value.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    pub table: &'static str,
    pub name: String,
    pub value: ParamValue,
}

impl PlantOverrides {
    /// Plant steps per sample.
    pub fn substeps(&self) -> usize {
        self.substeps.unwrap_or(1)
    }

    /// Every parameter the config sets, by variable name, from all three spellings; a name set
    /// twice is an error.
    pub fn settings(&self) -> Result<Vec<Entry>, String> {
        let own = [
            ("J", self.j),
            ("D", self.d),
            ("K_T", self.k_t),
            ("R", self.r),
            ("T_c", self.t_c),
            ("x_region", self.x_region),
            ("x_mu", self.x_mu),
        ];
        let mut out: Vec<Entry> = own
            .into_iter()
            .filter_map(|(n, v)| {
                v.map(|v| Entry {
                    table: "[plant]",
                    name: n.to_string(),
                    value: ParamValue::Real(v),
                })
            })
            .collect();
        if let Some(f) = self.friction_model {
            out.push(Entry {
                table: "[plant]",
                name: "friction_model".into(),
                value: ParamValue::Name(FrictionModel::from(f).name().into()),
            });
        }
        out.extend(self.parameters.iter().map(|(n, v)| Entry {
            table: "[plant.parameters]",
            name: n.clone(),
            value: v.clone(),
        }));
        out.extend(self.fmu_parameters.iter().map(|(n, v)| Entry {
            table: "[plant.fmu_parameters]",
            name: n.clone(),
            value: ParamValue::Real(*v),
        }));
        for (k, e) in out.iter().enumerate() {
            if let Some(first) = out[..k].iter().find(|f| f.name == e.name) {
                return Err(format!(
                    "{} {}: also set under {}",
                    e.table, e.name, first.table
                ));
            }
        }
        Ok(out)
    }

    /// Where a plant parameter `name` goes in a config's TOML (for a sweep): `plant.<name>`
    /// for the stage's own Real keys, `plant.parameters.<name>` for any other variable
    /// (`friction_model` too, so that a number selects its item by value).
    pub fn parameter_path(name: &str) -> Vec<String> {
        const OWN: [&str; 7] = ["J", "D", "K_T", "R", "T_c", "x_region", "x_mu"];
        if OWN.contains(&name) {
            vec!["plant".into(), name.into()]
        } else {
            vec!["plant".into(), "parameters".into(), name.into()]
        }
    }

    /// What can be checked without the plant.
    pub fn validate(&self) -> Result<(), String> {
        if self.substeps == Some(0) {
            return Err("[plant] substeps must be at least 1".into());
        }
        self.settings().map(|_| ())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_map_from_every_spelling() {
        let p: PlantOverrides = toml::from_str(
            "J = 0.02\nfriction_model = \"approx\"\n[parameters]\nsteps = 3\non = true\n\
             [fmu_parameters]\nfault_kind = 1\n",
        )
        .unwrap();
        let s = p.settings().unwrap();
        let names: Vec<&str> = s.iter().map(|e| e.name.as_str()).collect();
        assert_eq!(names, ["J", "friction_model", "on", "steps", "fault_kind"]);
        assert_eq!(s[1].value, ParamValue::Name("approx".into()));
        assert_eq!(s[2].value, ParamValue::Boolean(true));
        assert_eq!(s[3].value, ParamValue::Integer(3));
    }

    #[test]
    fn a_name_set_twice_is_an_error() {
        let p: PlantOverrides = toml::from_str("J = 0.02\n[parameters]\nJ = 0.03\n").unwrap();
        assert_eq!(
            p.settings().unwrap_err(),
            "[plant.parameters] J: also set under [plant]"
        );
        let p: PlantOverrides = toml::from_str("substeps = 0").unwrap();
        assert!(p.validate().unwrap_err().contains("substeps"));
    }

    #[test]
    fn variables_as_names_or_tables() {
        let p: PlantOverrides = toml::from_str(
            "[variables]\ncurrent = \"drive.iq\"\nposition = { name = \"table.position\", scale = 1e-3 }\n",
        )
        .unwrap();
        assert_eq!(p.variables.current.unwrap().name(), "drive.iq");
        assert_eq!(p.variables.position.unwrap().name(), "table.position");
        let e = toml::from_str::<PlantOverrides>("[variables]\nspeed = \"v\"\n").unwrap_err();
        assert!(e.to_string().contains("unknown field `speed`"), "{e}");
    }
}
