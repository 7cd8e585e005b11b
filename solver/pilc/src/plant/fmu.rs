//! An FMI 2.0 co-simulation FMU as the plant, loaded with the `fmi` crate. Put back to its initial
//! state before every trial: by restoring an FMU state taken after initialisation when the FMU
//! can, otherwise by fmi2Reset and a new initialisation.

use std::path::{Path, PathBuf};

use ballscrew_model::FrictionModel;
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, FmuState, InstanceCS};
use fmi::fmi2::schema::{Causality, ScalarVariableElement};
use fmi::fmi2::{Fmi2Error, Fmi2Res};
use fmi::traits::{FmiImport, FmiStatus};

use super::{FmuIdentity, Outputs, Parameters, Plant, PlantError, PlantInfo, PlantOverrides};

/// Value references the learner uses.
struct Refs {
    i: u32,
    x: u32,
    t_f: Option<u32>,
}

/// A value of `[plant.fmu_parameters]`, typed as the FMU declares the variable.
#[derive(Clone, Copy, Debug)]
enum Value {
    Real(f64),
    Integer(i32),
}

/// `[plant.fmu_parameters]` checked against the model description: (name, vr, value).
fn check_fmu_parameters(
    import: &Fmi2Import,
    overrides: &PlantOverrides,
) -> Result<Vec<(String, u32, Value)>, PlantError> {
    let md = import.model_description();
    let named: Vec<&str> = overrides.reals().into_iter().map(|(n, _)| n).collect();
    let mut out = Vec::new();
    for (name, &v) in &overrides.fmu_parameters {
        let bad =
            |why: String| PlantError::Setting(format!("[plant.fmu_parameters] {name}: {why}"));
        if named.contains(&name.as_str())
            || (name == "friction_model" && overrides.friction_model.is_some())
        {
            return Err(bad("also set under [plant]".into()));
        }
        let var = md
            .model_variable_by_name(name)
            .map_err(|_| bad("the FMU has no such variable".into()))?;
        let value = match var.elem {
            ScalarVariableElement::Real(_) => Value::Real(v),
            ScalarVariableElement::Integer(_) | ScalarVariableElement::Enumeration => {
                if v.fract() != 0.0 || v.abs() > f64::from(i32::MAX) {
                    return Err(bad(format!("{v} is not an integer")));
                }
                Value::Integer(v as i32)
            }
            _ => return Err(bad("only Real, Integer and Enumeration variables".into())),
        };
        out.push((name.clone(), var.value_reference, value));
    }
    Ok(out)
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
    extra: Vec<(String, u32, Value)>,
    /// Snapshot of the initialised state, restored before each trial when the FMU can do it.
    initial: Option<FmuState>,
    stop_time: f64,
    /// End of the last completed step (the time of the outputs).
    time: f64,
}

fn call_err(call: &'static str, time: f64, detail: String, source: Fmi2Error) -> PlantError {
    PlantError::Call {
        call,
        time,
        detail,
        source,
    }
}

/// `call` at t = 0 with nothing more to say.
fn init_err(call: &'static str) -> impl FnOnce(Fmi2Error) -> PlantError {
    move |e| call_err(call, 0.0, String::new(), e)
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
            return Err(PlantError::NotFound(path.to_path_buf()));
        }
        let import: Fmi2Import =
            fmi::import::from_path(path).map_err(|source| PlantError::Import {
                path: path.to_path_buf(),
                source,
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
        let extra = check_fmu_parameters(&import, overrides)?;
        let can_snapshot = md
            .co_simulation
            .as_ref()
            .and_then(|cs| cs.can_get_and_set_fmu_state)
            .unwrap_or(false);
        let instance = import
            .instantiate_cs("pilc", false, true)
            .map_err(|source| PlantError::Instantiate {
                path: path.to_path_buf(),
                source,
            })?;
        let mut plant = Self {
            instance,
            import,
            path: path.to_path_buf(),
            refs,
            overrides: overrides.clone(),
            extra,
            initial: None,
            stop_time,
            time: 0.0,
        };
        plant.initialise()?;
        if can_snapshot {
            let s = plant
                .instance
                .get_fmu_state()
                .map_err(init_err("fmi2GetFMUstate"))?;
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
            .map_err(init_err("fmi2SetupExperiment"))?;
        for (name, value) in self.overrides.reals() {
            let vr = self.vr(name)?;
            self.instance
                .set_real(&[vr], &[value])
                .map_err(|e| call_err("fmi2SetReal", 0.0, format!(": {name} = {value}"), e))?;
        }
        if let Some(f) = self.overrides.friction_model {
            let vr = self.vr("friction_model")?;
            let v = FrictionModel::from(f) as i32;
            self.instance
                .set_integer(&[vr], &[v])
                .map_err(|e| call_err("fmi2SetInteger", 0.0, ": friction_model".into(), e))?;
        }
        for (name, vr, value) in &self.extra {
            let (call, result) = match *value {
                Value::Real(v) => ("fmi2SetReal", self.instance.set_real(&[*vr], &[v])),
                Value::Integer(v) => ("fmi2SetInteger", self.instance.set_integer(&[*vr], &[v])),
            };
            result.map_err(|e| call_err(call, 0.0, format!(": {name}"), e))?;
        }
        Common::enter_initialization_mode(&mut self.instance)
            .map_err(init_err("fmi2EnterInitializationMode"))?;
        self.instance
            .exit_initialization_mode()
            .map_err(init_err("fmi2ExitInitializationMode"))?;
        Ok(())
    }

    /// The error for an fmi2Discard of the step from `t`, with what the status queries say.
    fn discarded(&mut self, t: f64) -> PlantError {
        let reached = match self.instance.last_successful_time() {
            Ok(last) => format!("; the FMU got to t = {last:.6} s (fmi2LastSuccessfulTime)"),
            Err(e) => format!("; fmi2GetRealStatus(fmi2LastSuccessfulTime) returned {e}"),
        };
        let ends = match self.instance.terminated() {
            Ok(true) => " and cannot continue (fmi2Terminated)".to_string(),
            Ok(false) => " and could continue with a smaller step, which pilc does not try".into(),
            Err(e) => format!(", fmi2GetBooleanStatus(fmi2Terminated) returned {e}"),
        };
        PlantError::Step {
            time: t,
            status: "fmi2Discard",
            detail: reached + &ends,
        }
    }
}

impl Plant for FmuPlant {
    fn describe(&self) -> PlantInfo {
        let md = self.import.model_description();
        let model_identifier = md
            .co_simulation
            .as_ref()
            .map_or_else(|| md.model_name.clone(), |cs| cs.model_identifier.clone());
        let identity = FmuIdentity {
            path: std::path::absolute(&self.path).unwrap_or_else(|_| self.path.clone()),
            guid: md.guid.clone(),
            model_identifier,
            generation_tool: md.generation_tool.clone(),
        };
        PlantInfo {
            description: format!(
                "FMU {} ({}, GUID {})",
                identity.path.display(),
                identity.model_identifier,
                identity.guid
            ),
            fmu: Some(identity),
        }
    }

    fn reset(&mut self) -> Result<(), PlantError> {
        self.time = 0.0;
        if let Some(s) = &self.initial {
            self.instance
                .set_fmu_state(s)
                .ok()
                .map_err(init_err("fmi2SetFMUstate"))?;
            return Ok(());
        }
        self.instance.reset().map_err(init_err("fmi2Reset"))?;
        self.initialise()
    }

    fn outputs(&mut self) -> Result<Outputs, PlantError> {
        let mut v = [0.0, f64::NAN];
        match self.refs.t_f {
            Some(tf) => self.instance.get_real(&[self.refs.x, tf], &mut v),
            None => self.instance.get_real(&[self.refs.x], &mut v[..1]),
        }
        .map_err(|e| call_err("fmi2GetReal", self.time, String::new(), e))?;
        if !v[0].is_finite() {
            return Err(PlantError::NonFiniteOutput {
                name: "x",
                value: v[0],
                time: self.time,
            });
        }
        Ok(Outputs { x: v[0], t_f: v[1] })
    }

    fn step(&mut self, t: f64, h: f64, i: f64) -> Result<(), PlantError> {
        self.instance
            .set_real(&[self.refs.i], &[i])
            .map_err(|e| call_err("fmi2SetReal", t, format!(": i = {i}"), e))?;
        let status = match self.instance.do_step(t, h, true) {
            Ok(Fmi2Res::OK | Fmi2Res::Warning) => {
                self.time = t + h;
                return Ok(());
            }
            Err(Fmi2Error::Discard) => return Err(self.discarded(t)),
            Ok(Fmi2Res::Pending) => "fmi2Pending (asynchronous steps are not supported)",
            Err(Fmi2Error::Error) => "fmi2Error",
            Err(Fmi2Error::Fatal) => "fmi2Fatal",
            Err(Fmi2Error::TypesPlatformMismatch(_)) => "a types-platform mismatch",
        };
        Err(PlantError::Step {
            time: t,
            status,
            detail: String::new(),
        })
    }

    /// Every parameter (causality `parameter`) the FMU declares as Real, Integer or
    /// Enumeration, read back with fmi2GetReal / fmi2GetInteger.
    fn parameters(&mut self) -> Result<Parameters, PlantError> {
        let mut reals = Vec::new();
        let mut integers = Vec::new();
        for v in self.import.model_description().get_model_variables() {
            if !matches!(v.causality, Causality::Parameter) {
                continue;
            }
            match v.elem {
                ScalarVariableElement::Real(_) => reals.push((v.name.clone(), v.value_reference)),
                ScalarVariableElement::Integer(_) | ScalarVariableElement::Enumeration => {
                    integers.push((v.name.clone(), v.value_reference))
                }
                _ => {}
            }
        }
        let mut out = Parameters::new();
        let read = |e| call_err("fmi2GetReal", self.time, ": parameters".into(), e);
        let vrs: Vec<u32> = reals.iter().map(|(_, vr)| *vr).collect();
        let mut values = vec![0.0; vrs.len()];
        self.instance.get_real(&vrs, &mut values).map_err(read)?;
        out.extend(reals.into_iter().map(|(n, _)| n).zip(values));
        let vrs: Vec<u32> = integers.iter().map(|(_, vr)| *vr).collect();
        let mut values = vec![0; vrs.len()];
        self.instance
            .get_integer(&vrs, &mut values)
            .map_err(|e| call_err("fmi2GetInteger", self.time, ": parameters".into(), e))?;
        out.extend(
            integers
                .into_iter()
                .map(|(n, _)| n)
                .zip(values.into_iter().map(f64::from)),
        );
        Ok(out)
    }
}
