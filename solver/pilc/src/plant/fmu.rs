//! An FMI 2.0 co-simulation FMU as the plant, loaded with the `fmi` crate. Put back to its initial
//! state before every trial: by restoring an FMU state taken after initialisation when the FMU
//! can, otherwise by fmi2Reset and a new initialisation.
//!
//! [`FmuFile`] is the unpacked and checked FMU, shared between threads; each [`FmuPlant`] is one
//! instance of it (an FMI instance is not `Send`: each worker thread opens its own).
//!
//! Logging: by default pilc asks only for the FMU's categories of messages that report a
//! problem (declared names containing "warning", "discard", "error" or "fatal", such as the
//! standard `logStatusWarning` and `logStatusError`), so that an FMU does not format a message
//! for every step; [`FmuLog::All`] (`pilc run --fmu-log`) switches every category on. The
//! messages go to the `log` crate under the target [`INSTANCE_NAME`].

use std::path::{Path, PathBuf};
use std::sync::Arc;

use ballscrew_model::FrictionModel;
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, FmuState, InstanceCS};
use fmi::fmi2::schema::{Causality, ScalarVariableElement};
use fmi::fmi2::{Fmi2Error, Fmi2Res};
use fmi::traits::{FmiImport, FmiStatus};

use super::{FmuIdentity, Outputs, Parameters, Plant, PlantError, PlantInfo, PlantOverrides};

/// The instance name pilc gives an FMU, also the `log` target of its messages.
pub const INSTANCE_NAME: &str = "pilc";

/// Which of the FMU's log categories pilc switches on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FmuLog {
    /// Only the categories of messages that report a problem (warnings, discards, errors).
    #[default]
    Problems,
    /// Every category (for debugging: an FMU may then log every call).
    All,
}

/// Name fragments of the log categories [`FmuLog::Problems`] switches on.
const PROBLEM_CATEGORIES: [&str; 4] = ["warning", "discard", "error", "fatal"];

/// The declared categories [`FmuLog::Problems`] switches on.
fn problem_categories(import: &Fmi2Import) -> Vec<String> {
    let declared = import.model_description().log_categories.as_ref();
    declared
        .map(|c| c.categories.as_slice())
        .unwrap_or_default()
        .iter()
        .filter(|c| {
            let name = c.name.to_ascii_lowercase();
            PROBLEM_CATEGORIES.iter().any(|p| name.contains(p))
        })
        .map(|c| c.name.clone())
        .collect()
}

/// Value references the learner uses.
#[derive(Clone, Copy)]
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

/// What every instance of an FMU shares: the unpacked FMU and what was checked in it.
struct Shared {
    import: Fmi2Import,
    path: PathBuf,
    refs: Refs,
    overrides: PlantOverrides,
    extra: Vec<(String, u32, Value)>,
    can_snapshot: bool,
    once_per_process: bool,
    problem_categories: Vec<String>,
}

/// An FMI 2.0 co-simulation FMU unpacked once and checked for the variables the learner needs
/// and the `[plant]` settings: it opens any number of [`FmuPlant`]s. Cheap to clone, `Send`
/// and `Sync`.
#[derive(Clone)]
pub struct FmuFile {
    shared: Arc<Shared>,
}

impl FmuFile {
    /// Unpacks `path` and checks that it has an input `i`, an output `x` and every variable
    /// `overrides` sets.
    pub fn open(path: &Path, overrides: &PlantOverrides) -> Result<Self, PlantError> {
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
        let cs = md.co_simulation.as_ref();
        let can_snapshot = cs
            .and_then(|cs| cs.can_get_and_set_fmu_state)
            .unwrap_or(false);
        let once_per_process = cs
            .and_then(|cs| cs.can_be_instantiated_only_once_per_process)
            .unwrap_or(false);
        let problem_categories = problem_categories(&import);
        Ok(Self {
            shared: Arc::new(Shared {
                import,
                path: path.to_path_buf(),
                refs,
                overrides: overrides.clone(),
                extra,
                can_snapshot,
                once_per_process,
                problem_categories,
            }),
        })
    }

    /// The FMU file.
    pub fn path(&self) -> &Path {
        &self.shared.path
    }

    /// Whether the FMU declares canBeInstantiatedOnlyOncePerProcess (then no two instances may
    /// exist at once).
    pub fn once_per_process(&self) -> bool {
        self.shared.once_per_process
    }

    /// A new instance, initialised for trials of `stop_time` seconds, with the log categories
    /// `log` asks for.
    pub fn instantiate(&self, stop_time: f64, log: FmuLog) -> Result<FmuPlant, PlantError> {
        let sh = &self.shared;
        let instantiate_err = |source| PlantError::Instantiate {
            path: sh.path.clone(),
            source,
        };
        let log_err = |e| call_err("fmi2SetDebugLogging", 0.0, String::new(), e);
        let instance = match log {
            FmuLog::All => {
                let mut inst = sh
                    .import
                    .instantiate_cs(INSTANCE_NAME, false, true)
                    .map_err(instantiate_err)?;
                // No categories named: every category (FMI 2.0, fmi2SetDebugLogging).
                inst.set_debug_logging(true, &[]).map_err(log_err)?;
                inst
            }
            FmuLog::Problems if sh.problem_categories.is_empty() => {
                // Nothing to choose from: debug logging off, as FMI 2.0 defines loggingOn.
                sh.import
                    .instantiate_cs(INSTANCE_NAME, false, false)
                    .map_err(instantiate_err)?
            }
            FmuLog::Problems => {
                let mut inst = sh
                    .import
                    .instantiate_cs(INSTANCE_NAME, false, true)
                    .map_err(instantiate_err)?;
                let names: Vec<&str> = sh.problem_categories.iter().map(String::as_str).collect();
                // Every category off, then the problem categories on.
                inst.set_debug_logging(false, &[]).map_err(log_err)?;
                inst.set_debug_logging(true, &names).map_err(log_err)?;
                inst
            }
        };
        let mut plant = FmuPlant {
            instance,
            shared: Arc::clone(&self.shared),
            initial: None,
            stop_time,
            time: 0.0,
        };
        plant.initialise()?;
        if sh.can_snapshot {
            let s = plant
                .instance
                .get_fmu_state()
                .map_err(init_err("fmi2GetFMUstate"))?;
            plant.initial = Some(s);
        }
        Ok(plant)
    }
}

/// One instance of an FMI 2.0 co-simulation FMU, driven through the `fmi` crate.
pub struct FmuPlant {
    // Field order matters: the instance is dropped before the shared import (which owns the
    // unpacked folder).
    instance: InstanceCS,
    shared: Arc<Shared>,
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
    /// Loads `path`, instantiates it for co-simulation (problem log categories only) and checks
    /// it has the variables needed. `stop_time` is the trial length passed to
    /// `fmi2SetupExperiment`. To open several instances, use [`FmuFile`].
    pub fn load(
        path: &Path,
        overrides: &PlantOverrides,
        stop_time: f64,
    ) -> Result<Self, PlantError> {
        FmuFile::open(path, overrides)?.instantiate(stop_time, FmuLog::default())
    }

    fn vr(&self, name: &str) -> Result<u32, PlantError> {
        self.shared
            .import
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
        let shared = Arc::clone(&self.shared);
        for (name, value) in shared.overrides.reals() {
            let vr = self.vr(name)?;
            self.instance
                .set_real(&[vr], &[value])
                .map_err(|e| call_err("fmi2SetReal", 0.0, format!(": {name} = {value}"), e))?;
        }
        if let Some(f) = shared.overrides.friction_model {
            let vr = self.vr("friction_model")?;
            let v = FrictionModel::from(f) as i32;
            self.instance
                .set_integer(&[vr], &[v])
                .map_err(|e| call_err("fmi2SetInteger", 0.0, ": friction_model".into(), e))?;
        }
        for (name, vr, value) in &shared.extra {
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
        let md = self.shared.import.model_description();
        let model_identifier = md
            .co_simulation
            .as_ref()
            .map_or_else(|| md.model_name.clone(), |cs| cs.model_identifier.clone());
        let identity = FmuIdentity {
            path: std::path::absolute(&self.shared.path)
                .unwrap_or_else(|_| self.shared.path.clone()),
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
        match self.shared.refs.t_f {
            Some(tf) => self.instance.get_real(&[self.shared.refs.x, tf], &mut v),
            None => self.instance.get_real(&[self.shared.refs.x], &mut v[..1]),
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
            .set_real(&[self.shared.refs.i], &[i])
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
        for v in self.shared.import.model_description().get_model_variables() {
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
