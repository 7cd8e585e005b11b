//! The `ballscrew-model` crate in-process, without FMI.

use ballscrew_model::{Params, Plant as ModelPlant};

use super::{Outputs, Parameters, Plant, PlantError, PlantInfo, PlantOverrides};

/// The ball-screw stage of the model crate, parameterised as the FMU would be.
pub struct EmbeddedPlant {
    plant: ModelPlant,
}

impl EmbeddedPlant {
    pub fn new(overrides: &PlantOverrides) -> Result<Self, PlantError> {
        if let Some(name) = overrides.fmu_parameters.keys().next() {
            return Err(PlantError::Setting(format!(
                "[plant.fmu_parameters] ({name}, ...) needs an FMU plant, not the embedded model"
            )));
        }
        let params = overrides.apply_to(Params::default());
        let plant = ModelPlant::new(params).map_err(|e| PlantError::InvalidParameters(e.0))?;
        Ok(Self { plant })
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
        }
    }

    fn reset(&mut self) -> Result<(), PlantError> {
        self.plant.reset();
        Ok(())
    }

    fn outputs(&mut self) -> Result<Outputs, PlantError> {
        Ok(Outputs {
            x: self.plant.x(),
            t_f: self.plant.friction_torque(),
        })
    }

    fn step(&mut self, t: f64, h: f64, i: f64) -> Result<(), PlantError> {
        self.plant
            .advance(i, 0.0, h)
            .map_err(|e| PlantError::Model {
                time: t,
                detail: e.0,
            })
    }

    /// The parameters under the names BallScrewStage.fmu gives them.
    fn parameters(&mut self) -> Result<Parameters, PlantError> {
        let p = self.plant.params();
        Ok([
            ("J", p.j),
            ("D", p.d),
            ("K_T", p.k_t),
            ("R", p.r),
            ("T_c", p.t_c),
            ("x_region", p.x_region),
            ("x_mu", p.x_mu),
            ("max_substep", p.max_substep),
            ("friction_model", f64::from(p.friction as i32)),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect())
    }
}
