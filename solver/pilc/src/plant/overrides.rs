//! `[plant]` of a config: which variables a trial uses (`[plant.variables]`), the parameters
//! written to the plant before it is initialised, and how often it is stepped per sample.
//!
//! Parameters have one mechanism: every one, whether spelled as BallScrewStage's own key
//! (`[plant] J = ...`, `friction_model = "approx"`), under `[plant.parameters]` or under the
//! older `[plant.fmu_parameters]`, becomes an entry of [`PlantOverrides::settings`] under the
//! plant's variable name, and is typed and checked against the plant's model description
//! before it is instantiated (`parameters::resolve`).

use std::collections::BTreeMap;

use ballscrew_model::{FrictionModel, Params};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::parameters::{Entry, ParamValue};
use super::variables::VariableMap;

/// A `[plant]` setting that no plant can take (checked without the plant).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OverridesError {
    /// `substeps = 0`.
    #[error("[plant] substeps must be at least 1")]
    ZeroSubsteps,
    /// One variable set under two spellings.
    #[error("{table} {name}: also set under {first}")]
    SetTwice {
        /// The table of the second setting.
        table: &'static str,
        /// The variable.
        name: String,
        /// The table of the first.
        first: &'static str,
    },
}

/// Plant settings; a parameter left out keeps the plant's own start value. Names are the
/// plant's variable names.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PlantOverrides {
    /// Inertia [kg m^2].
    #[serde(rename = "J", skip_serializing_if = "Option::is_none")]
    pub j: Option<f64>,
    /// Viscous friction [N m s/rad].
    #[serde(rename = "D", skip_serializing_if = "Option::is_none")]
    pub d: Option<f64>,
    /// Torque constant [N m/A].
    #[serde(rename = "K_T", skip_serializing_if = "Option::is_none")]
    pub k_t: Option<f64>,
    /// Lead [m/rad].
    #[serde(rename = "R", skip_serializing_if = "Option::is_none")]
    pub r: Option<f64>,
    /// Coulomb friction [N m].
    #[serde(rename = "T_c", skip_serializing_if = "Option::is_none")]
    pub t_c: Option<f64>,
    /// Width of the rolling-friction region 1 \[m\] (the Dahl model's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub x_region: Option<f64>,
    /// Slope width of the approximate friction model \[m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub x_mu: Option<f64>,
    /// `none`, `dahl` or `approx`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction_model: Option<FrictionName>,
    /// Motor-side inertia of the two-inertia drive train [kg m^2] (used when f_res > 0).
    #[serde(rename = "J_m", skip_serializing_if = "Option::is_none")]
    pub j_m: Option<f64>,
    /// Drive-train resonance \[Hz\]; 0 = rigid.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub f_res: Option<f64>,
    /// Damping ratio of the drive-train resonance.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zeta_res: Option<f64>,
    /// Encoder quantum of x \[m\]; 0 = none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub q_enc: Option<f64>,
    /// Standard deviation of the white current noise \[A\]; 0 = none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise_std: Option<f64>,
    /// Seed of the current noise (a whole number in [0, 2^31 - 1]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise_seed: Option<i64>,
    /// Relative amplitude of the Coulomb ripple; 0 = none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ripple_amplitude: Option<f64>,
    /// Wavelength of the Coulomb ripple \[m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ripple_wavelength: Option<f64>,
    /// A named set of parameters written before every other `[plant]` key (which win):
    /// `experiment`, the experiment-like stage of docs/protocol.md.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub preset: Option<PlantPreset>,
    /// Which variables are the current \[A\], the position \[m\] and the friction torque [N m]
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

/// `[plant] friction_model`: the stage's friction law.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum FrictionName {
    /// No friction.
    None,
    /// The Dahl model, exponent 1 (the default truth).
    Dahl,
    /// An elasto-plastic element equal to the paper's approximation (17) after saturated
    /// reversals.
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

/// `[plant] preset`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum PlantPreset {
    /// `Params::experiment()` of the model crate: the parameters where it differs from the
    /// defaults (drive train, encoder, noise, ripple, max_substep).
    Experiment,
}

impl PlantPreset {
    /// The preset's parameters by BallScrewStage's variable names.
    pub fn entries(self) -> Vec<(&'static str, ParamValue)> {
        let (preset, default) = match self {
            PlantPreset::Experiment => (Params::experiment(), Params::default()),
        };
        let mut out: Vec<(&'static str, ParamValue)> = preset
            .reals()
            .into_iter()
            .zip(default.reals())
            .filter(|(p, d)| p.1.to_bits() != d.1.to_bits())
            .map(|(p, _)| (p.0, ParamValue::Real(p.1)))
            .collect();
        if preset.noise_seed != default.noise_seed {
            out.push(("noise_seed", ParamValue::Integer(preset.noise_seed.into())));
        }
        out
    }
}

impl PlantOverrides {
    /// Plant steps per sample.
    pub fn substeps(&self) -> usize {
        self.substeps.unwrap_or(1)
    }

    /// Every parameter the config sets, by variable name, from all three spellings; a name set
    /// twice is an error. The preset's parameters come first, each left out where a key sets
    /// the same name.
    pub fn settings(&self) -> Result<Vec<Entry>, OverridesError> {
        let own = [
            ("J", self.j),
            ("D", self.d),
            ("K_T", self.k_t),
            ("R", self.r),
            ("T_c", self.t_c),
            ("x_region", self.x_region),
            ("x_mu", self.x_mu),
            ("J_m", self.j_m),
            ("f_res", self.f_res),
            ("zeta_res", self.zeta_res),
            ("q_enc", self.q_enc),
            ("noise_std", self.noise_std),
            ("ripple_amplitude", self.ripple_amplitude),
            ("ripple_wavelength", self.ripple_wavelength),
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
        if let Some(seed) = self.noise_seed {
            out.push(Entry {
                table: "[plant]",
                name: "noise_seed".into(),
                value: ParamValue::Integer(seed),
            });
        }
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
                return Err(OverridesError::SetTwice {
                    table: e.table,
                    name: e.name.clone(),
                    first: first.table,
                });
            }
        }
        if let Some(preset) = self.preset {
            let explicit: Vec<Entry> = std::mem::take(&mut out);
            out = preset
                .entries()
                .into_iter()
                .filter(|(name, _)| explicit.iter().all(|e| e.name != *name))
                .map(|(name, value)| Entry {
                    table: "[plant] preset",
                    name: name.to_string(),
                    value,
                })
                .collect();
            out.extend(explicit);
        }
        Ok(out)
    }

    /// Where a plant parameter `name` goes in a config's TOML (for a sweep): `plant.<name>`
    /// for the stage's own Real keys, `plant.parameters.<name>` for any other variable
    /// (`friction_model` too, so that a number selects its item by value).
    pub fn parameter_path(name: &str) -> Vec<String> {
        const OWN: [&str; 15] = [
            "J",
            "D",
            "K_T",
            "R",
            "T_c",
            "x_region",
            "x_mu",
            "J_m",
            "f_res",
            "zeta_res",
            "q_enc",
            "noise_std",
            "noise_seed",
            "ripple_amplitude",
            "ripple_wavelength",
        ];
        if OWN.contains(&name) {
            vec!["plant".into(), name.into()]
        } else {
            vec!["plant".into(), "parameters".into(), name.into()]
        }
    }

    /// What can be checked without the plant.
    pub fn validate(&self) -> Result<(), OverridesError> {
        if self.substeps == Some(0) {
            return Err(OverridesError::ZeroSubsteps);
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
            p.settings().unwrap_err().to_string(),
            "[plant.parameters] J: also set under [plant]"
        );
        let p: PlantOverrides = toml::from_str("substeps = 0").unwrap();
        assert_eq!(p.validate(), Err(OverridesError::ZeroSubsteps));
    }

    #[test]
    fn preset_first_and_explicit_keys_win() {
        let p: PlantOverrides = toml::from_str(
            "preset = \"experiment\"\nf_res = 120.0\n[parameters]\nnoise_seed = 5\n",
        )
        .unwrap();
        let s = p.settings().unwrap();
        let find = |n: &str| {
            s.iter()
                .find(|e| e.name == n)
                .map(|e| (e.table, e.value.clone()))
        };
        assert_eq!(find("f_res"), Some(("[plant]", ParamValue::Real(120.0))));
        assert_eq!(
            find("noise_seed"),
            Some(("[plant.parameters]", ParamValue::Integer(5)))
        );
        let e = Params::experiment();
        assert_eq!(
            find("J_m"),
            Some(("[plant] preset", ParamValue::Real(e.j_m)))
        );
        assert_eq!(
            find("max_substep"),
            Some(("[plant] preset", ParamValue::Real(e.max_substep)))
        );
        // Each name once; the preset's own entries come before the keys.
        assert_eq!(s.iter().filter(|e| e.name == "f_res").count(), 1);
        let first_key = s.iter().position(|e| e.table != "[plant] preset").unwrap();
        assert!(s[first_key..].iter().all(|e| e.table != "[plant] preset"));
        // Only what differs from the defaults: J, D, K_T, R, T_c stay the plant's.
        assert!(find("J").is_none() && find("T_c").is_none());
        let e = toml::from_str::<PlantOverrides>("preset = \"lab\"").unwrap_err();
        assert!(e.to_string().contains("experiment"), "{e}");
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
