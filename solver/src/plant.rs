//! The plant a trial runs against: an FMI 2.0 co-simulation FMU (through the `fmi` crate) or the
//! `model` crate in-process. Both are put back to their initial state before every trial.

use std::path::{Path, PathBuf};

use ballscrew_model::{FrictionModel, Params, Plant as ModelPlant};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, FmuState, InstanceCS};
use fmi::traits::{FmiImport, FmiStatus};
use serde::{Deserialize, Serialize};

/// Plant parameters to write before initialisation; `None` keeps the plant's own start value.
/// Names are the FMU's variable names.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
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
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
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
    fn reals(&self) -> Vec<(&'static str, f64)> {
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

#[derive(Debug, thiserror::Error)]
pub enum PlantError {
    #[error("{0}")]
    Load(String),
    #[error(
        "the FMU has no variable `{0}` (a plant needs an input `i` [A] and an output `x` [m])"
    )]
    MissingVariable(String),
    #[error("FMU call {call} failed at t = {time:.6} s: {detail}")]
    Call {
        call: &'static str,
        time: f64,
        detail: String,
    },
    #[error("the plant produced a non-finite output at t = {time:.6} s")]
    NonFinite { time: f64 },
}

/// What a trial reads from the plant at each sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outputs {
    /// Stage position [m].
    pub x: f64,
    /// Friction torque [N m] (NaN when the plant does not provide it).
    pub t_f: f64,
}

/// A plant a trial can drive.
pub trait Plant {
    /// One line saying what this plant is.
    fn describe(&self) -> String;
    /// Puts the plant into its initial state at t = 0, ready to step.
    fn reset(&mut self) -> Result<(), PlantError>;
    /// Outputs at the current time.
    fn outputs(&mut self) -> Result<Outputs, PlantError>;
    /// Holds current `i` [A] over [t, t + h) and advances to t + h.
    fn step(&mut self, t: f64, h: f64, i: f64) -> Result<(), PlantError>;
    /// The plant's physical parameters as it uses them (read back from the FMU).
    fn params(&mut self) -> Result<Params, PlantError>;
}

/// The `model` crate in-process.
pub struct EmbeddedPlant {
    plant: ModelPlant,
}

impl EmbeddedPlant {
    pub fn new(overrides: &PlantOverrides) -> Result<Self, PlantError> {
        let params = overrides.apply_to(Params::default());
        let plant = ModelPlant::new(params)
            .map_err(|e| PlantError::Load(format!("invalid plant parameters: {}", e.0)))?;
        Ok(Self { plant })
    }
}

impl Plant for EmbeddedPlant {
    fn describe(&self) -> String {
        format!(
            "embedded model crate (friction {})",
            self.plant.params().friction.name()
        )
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
        self.plant.advance(i, 0.0, h).map_err(|e| PlantError::Call {
            call: "advance",
            time: t,
            detail: e.0,
        })
    }
    fn params(&mut self) -> Result<Params, PlantError> {
        Ok(*self.plant.params())
    }
}

/// Value references the learner uses.
struct Refs {
    i: u32,
    x: u32,
    t_f: Option<u32>,
}

/// An FMI 2.0 co-simulation FMU loaded with the `fmi` crate.
pub struct FmuPlant {
    // Field order matters: the instance is dropped before the import (which owns the unpacked
    // folder).
    instance: InstanceCS,
    import: Fmi2Import,
    path: PathBuf,
    refs: Refs,
    overrides: PlantOverrides,
    /// Snapshot of the initialised state, restored before each trial when the FMU can do it.
    initial: Option<FmuState>,
    stop_time: f64,
}

fn call_err(call: &'static str, time: f64, e: impl std::fmt::Display) -> PlantError {
    PlantError::Call {
        call,
        time,
        detail: e.to_string(),
    }
}

impl FmuPlant {
    /// Loads `path`, instantiates it for co-simulation and checks it has the variables needed.
    /// `stop_time` is the trial length passed to `fmi2SetupExperiment`.
    pub fn load(
        path: &Path,
        overrides: &PlantOverrides,
        stop_time: f64,
    ) -> Result<Self, PlantError> {
        if !path.is_file() {
            return Err(PlantError::Load(format!(
                "FMU file {} does not exist",
                path.display()
            )));
        }
        let import: Fmi2Import = fmi::import::from_path(path).map_err(|e| {
            PlantError::Load(format!("{} is not a loadable FMU: {e}", path.display()))
        })?;
        let md = import.model_description();
        let vr = |name: &str| {
            md.model_variable_by_name(name)
                .map(|v| v.value_reference)
                .map_err(|_| PlantError::MissingVariable(name.to_string()))
        };
        let refs = Refs {
            i: vr("i")?,
            x: vr("x")?,
            t_f: vr("T_f").ok(),
        };
        for (name, _) in overrides.reals() {
            vr(name)?;
        }
        if overrides.friction_model.is_some() {
            vr("friction_model")?;
        }
        let can_snapshot = md
            .co_simulation
            .as_ref()
            .and_then(|cs| cs.can_get_and_set_fmu_state)
            .unwrap_or(false);
        let instance = import.instantiate_cs("pilc", false, true).map_err(|e| {
            PlantError::Load(format!("{}: instantiation failed: {e}", path.display()))
        })?;
        let mut plant = Self {
            instance,
            import,
            path: path.to_path_buf(),
            refs,
            overrides: overrides.clone(),
            initial: None,
            stop_time,
        };
        plant.initialise()?;
        if can_snapshot {
            let s = plant
                .instance
                .get_fmu_state()
                .map_err(|e| call_err("fmi2GetFMUstate", 0.0, e))?;
            plant.initial = Some(s);
        }
        Ok(plant)
    }

    fn vr(&self, name: &str) -> Result<u32, PlantError> {
        self.import
            .model_description()
            .model_variable_by_name(name)
            .map(|v| v.value_reference)
            .map_err(|_| PlantError::MissingVariable(name.to_string()))
    }

    /// Setup, parameters, initialisation: from the instantiated state to step-complete at t = 0.
    fn initialise(&mut self) -> Result<(), PlantError> {
        self.instance
            .setup_experiment(None, 0.0, Some(self.stop_time))
            .map_err(|e| call_err("fmi2SetupExperiment", 0.0, e))?;
        for (name, value) in self.overrides.reals() {
            let vr = self.vr(name)?;
            self.instance
                .set_real(&[vr], &[value])
                .map_err(|e| call_err("fmi2SetReal", 0.0, format!("{name} = {value}: {e}")))?;
        }
        if let Some(f) = self.overrides.friction_model {
            let vr = self.vr("friction_model")?;
            let v = FrictionModel::from(f) as i32;
            self.instance
                .set_integer(&[vr], &[v])
                .map_err(|e| call_err("fmi2SetInteger", 0.0, format!("friction_model: {e}")))?;
        }
        Common::enter_initialization_mode(&mut self.instance)
            .map_err(|e| call_err("fmi2EnterInitializationMode", 0.0, e))?;
        self.instance
            .exit_initialization_mode()
            .map_err(|e| call_err("fmi2ExitInitializationMode", 0.0, e))?;
        Ok(())
    }

    fn get_real(&mut self, name: &str) -> Result<f64, PlantError> {
        let vr = self.vr(name)?;
        let mut v = [0.0];
        self.instance
            .get_real(&[vr], &mut v)
            .map_err(|e| call_err("fmi2GetReal", 0.0, format!("{name}: {e}")))?;
        Ok(v[0])
    }
}

impl Plant for FmuPlant {
    fn describe(&self) -> String {
        format!("FMU {}", self.path.display())
    }

    fn reset(&mut self) -> Result<(), PlantError> {
        if let Some(s) = &self.initial {
            self.instance
                .set_fmu_state(s)
                .ok()
                .map_err(|e| call_err("fmi2SetFMUstate", 0.0, e))?;
            return Ok(());
        }
        self.instance
            .reset()
            .map_err(|e| call_err("fmi2Reset", 0.0, e))?;
        self.initialise()
    }

    fn outputs(&mut self) -> Result<Outputs, PlantError> {
        let mut v = [0.0, f64::NAN];
        match self.refs.t_f {
            Some(tf) => self.instance.get_real(&[self.refs.x, tf], &mut v),
            None => self.instance.get_real(&[self.refs.x], &mut v[..1]),
        }
        .map_err(|e| call_err("fmi2GetReal", f64::NAN, e))?;
        Ok(Outputs { x: v[0], t_f: v[1] })
    }

    fn step(&mut self, t: f64, h: f64, i: f64) -> Result<(), PlantError> {
        self.instance
            .set_real(&[self.refs.i], &[i])
            .map_err(|e| call_err("fmi2SetReal", t, e))?;
        match self.instance.do_step(t, h, true) {
            Ok(fmi::fmi2::Fmi2Res::OK) | Ok(fmi::fmi2::Fmi2Res::Warning) => Ok(()),
            Ok(other) => Err(call_err("fmi2DoStep", t, format!("returned {other:?}"))),
            Err(e) => Err(call_err("fmi2DoStep", t, e)),
        }
    }

    fn params(&mut self) -> Result<Params, PlantError> {
        let mut p = Params {
            j: self.get_real("J")?,
            d: self.get_real("D")?,
            k_t: self.get_real("K_T")?,
            r: self.get_real("R")?,
            t_c: self.get_real("T_c")?,
            x_region: self.get_real("x_region")?,
            x_mu: self.get_real("x_mu")?,
            ..Params::default()
        };
        let vr = self.vr("friction_model")?;
        let mut f = [0];
        self.instance
            .get_integer(&[vr], &mut f)
            .map_err(|e| call_err("fmi2GetInteger", 0.0, e))?;
        p.friction = FrictionModel::from_index(f[0] as i64).unwrap_or(p.friction);
        Ok(p)
    }
}
