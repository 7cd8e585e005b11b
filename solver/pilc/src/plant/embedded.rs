//! The `ballscrew-model` crate in-process, without FMI. Its variables are BallScrewStage.fmu's,
//! so `[plant]` settings are checked against the same names and types as for the FMU.

use std::collections::BTreeMap;

use ballscrew_model::{FrictionModel, Params, Plant as ModelPlant};

use super::model_description::{BaseUnit, Causality, Kind, ModelDescription, Variable};
use super::parameters::{self, ParameterProblem, Typed};
use super::variables;
use super::{Outputs, Parameters, Plant, PlantError, PlantInfo, PlantOverrides};

/// The embedded model's Real parameters (BallScrewStage's names, the model crate's list),
/// and `noise_seed`, a Real holding a whole number as in the FMU.
fn reals() -> Vec<&'static str> {
    let mut names: Vec<&'static str> = Params::default().reals().map(|(n, _)| n).to_vec();
    names.push("noise_seed");
    names
}

/// The embedded model's variables as a model description: BallScrewStage's names, types and
/// (SI) units.
fn model_description() -> ModelDescription {
    let real = |name: &str, vr: u32, causality: Causality, unit: &str| Variable {
        name: name.into(),
        value_reference: vr,
        causality,
        variability: "continuous".into(),
        kind: Kind::Real {
            unit: Some(unit.into()),
        },
    };
    let mut variables = vec![
        real("i", 0, Causality::Input, "A"),
        real("T_ext", 1, Causality::Input, "N.m"),
        real("x", 2, Causality::Output, "m"),
        real("T_f", 4, Causality::Output, "N.m"),
    ];
    for (k, name) in reals().into_iter().enumerate() {
        let unit = ballscrew_model::real_unit(name).unwrap_or("1");
        variables.push(Variable {
            variability: "fixed".into(),
            ..real(name, 5 + k as u32, Causality::Parameter, unit)
        });
    }
    variables.push(Variable {
        name: "friction_model".into(),
        value_reference: 0,
        causality: Causality::Parameter,
        variability: "fixed".into(),
        kind: Kind::Enumeration {
            items: [
                FrictionModel::None,
                FrictionModel::Dahl,
                FrictionModel::Approx,
            ]
            .map(|f| (f.name().to_string(), f as i32))
            .to_vec(),
        },
    });
    let si = |exponents: [i32; 8]| BaseUnit {
        exponents,
        factor: 1.0,
        offset: 0.0,
    };
    ModelDescription {
        owner: "the embedded model",
        variables,
        units: BTreeMap::from([
            ("A".into(), si([0, 0, 0, 1, 0, 0, 0, 0])),
            ("m".into(), si([0, 1, 0, 0, 0, 0, 0, 0])),
            ("N.m".into(), si([1, 2, -2, 0, 0, 0, 0, 0])),
            ("1".into(), si([0; 8])),
        ]),
        can_get_and_set_fmu_state: true,
        default_step: None,
    }
}

/// The unit of each parameter of the embedded model that has one (BallScrewStage's).
pub fn embedded_parameter_units() -> BTreeMap<String, String> {
    model_description().parameter_units()
}

/// The ball-screw stage of the model crate, parameterised as the FMU would be.
pub struct EmbeddedPlant {
    plant: ModelPlant,
    /// `T_ext` [N m] when `[plant]` sets it, held over the whole trial.
    t_ext: f64,
    substeps: usize,
}

impl EmbeddedPlant {
    /// The model with the `[plant]` settings, checked as an FMU's would be.
    pub fn new(overrides: &PlantOverrides) -> Result<Self, PlantError> {
        let md = model_description();
        // Only BallScrewStage's own variables: anything else is an error naming it.
        variables::resolve(&md, &overrides.variables)?;
        let entries = overrides.settings()?;
        let settings = parameters::resolve(&md, &entries, Some(("i", 0))).map_err(|e| {
            if matches!(*e.problem, ParameterProblem::NoSuchVariable { .. }) {
                PlantError::NeedsFmu(e)
            } else {
                PlantError::Parameter(e)
            }
        })?;
        let mut p = Params::default();
        let mut t_ext = 0.0;
        for s in settings {
            match (s.name.as_str(), s.value) {
                ("friction_model", Typed::Integer(v)) => {
                    p.friction = FrictionModel::from_index(i64::from(v))
                        .expect("an item of the enumeration");
                }
                ("noise_seed", Typed::Real(v)) => {
                    if !(v.fract() == 0.0 && (0.0..=f64::from(i32::MAX)).contains(&v)) {
                        return Err(PlantError::NoiseSeed(v));
                    }
                    p.noise_seed = v as i32;
                }
                (name, Typed::Real(v)) => match p.real_mut(name) {
                    Some(field) => *field = v,
                    None => t_ext = v,
                },
                _ => unreachable!("every variable of the description is handled"),
            }
        }
        let plant = ModelPlant::new(p).map_err(|e| PlantError::InvalidParameters(e.0))?;
        Ok(Self {
            plant,
            t_ext,
            substeps: overrides.substeps(),
        })
    }
}

impl Plant for EmbeddedPlant {
    fn describe(&self) -> PlantInfo {
        PlantInfo {
            description: format!(
                "embedded model crate (friction {})",
                self.plant.params().friction.name()
            ),
            fmu: None,
            units: embedded_parameter_units(),
        }
    }

    fn reset(&mut self) -> Result<(), PlantError> {
        self.plant.reset();
        Ok(())
    }

    fn set_trial(&mut self, trial: usize) {
        // The model keeps its noise stream across resets, as the FMU's input does.
        self.plant.set_noise_stream(trial.saturating_sub(1) as u64);
    }

    fn outputs(&mut self) -> Result<Outputs, PlantError> {
        Ok(Outputs {
            x: self.plant.x(),
            t_f: self.plant.friction_torque(),
        })
    }

    fn step(&mut self, t: f64, h: f64, i: f64) -> Result<(), PlantError> {
        let sub = h / self.substeps as f64;
        for k in 0..self.substeps {
            self.plant
                .advance(i, self.t_ext, sub)
                .map_err(|e| PlantError::Model {
                    time: t + k as f64 * sub,
                    detail: e.0,
                })?;
        }
        Ok(())
    }

    /// The parameters under the names BallScrewStage.fmu gives them.
    fn parameters(&mut self) -> Result<Parameters, PlantError> {
        let p = self.plant.params();
        Ok(p.reals()
            .into_iter()
            .chain([
                ("noise_seed", f64::from(p.noise_seed)),
                ("friction_model", f64::from(p.friction as i32)),
            ])
            .map(|(k, v)| (k.to_string(), v))
            .collect())
    }
}
