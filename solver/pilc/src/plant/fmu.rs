//! An FMI 2.0 co-simulation FMU as the plant, loaded with the `fmi` crate.
//!
//! Before it is instantiated, its model description (read again here for what the `fmi`
//! crate's schema drops: units and enumeration items) is checked for the variables
//! `[plant.variables]` names, and every `[plant]` parameter is typed against it. Each sample
//! writes the current in the FMU's unit and reads the position and friction back in m and N m.
//!
//! Before every trial it is put back to its initial state in the first way that works:
//! restoring the FMU state taken after initialisation (when it declares
//! `canGetAndSetFMUstate`), else fmi2Reset and a new initialisation with the parameters set
//! again, else (its reset failed) freeing the instance and instantiating it again.

use std::path::{Path, PathBuf};

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, FmuState, InstanceCS};
use fmi::fmi2::{Fmi2Error, Fmi2Res};
use fmi::traits::{FmiImport, FmiStatus};

use super::model_description::{Causality, Kind, ModelDescription};
use super::parameters::{self, Setting, Typed};
use super::variables::{self, Mapping};
use super::{
    FmuIdentity, Outputs, Parameters, Plant, PlantError, PlantInfo, PlantOverrides, ResetStrategy,
};

/// An FMI 2.0 co-simulation FMU loaded with the `fmi` crate.
pub struct FmuPlant {
    // Field order matters: the snapshot and the instance are dropped before the import (which
    // owns the unpacked folder).
    /// Snapshot of the initialised state, restored before each trial while the strategy is
    /// [`ResetStrategy::FmuState`].
    initial: Option<FmuState>,
    /// None only while it is instantiated again.
    instance: Option<InstanceCS>,
    import: Fmi2Import,
    md: ModelDescription,
    path: PathBuf,
    mapping: Mapping,
    settings: Vec<Setting>,
    substeps: usize,
    strategy: ResetStrategy,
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
    /// Loads `path`, checks its variables and the `[plant]` settings against its model
    /// description, instantiates it for co-simulation and initialises it. `stop_time` is the
    /// trial length passed to `fmi2SetupExperiment`.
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
        let md_err = |detail: String| PlantError::ModelDescription {
            path: path.to_path_buf(),
            detail,
        };
        let xml = std::fs::read_to_string(import.archive_path().join("modelDescription.xml"))
            .map_err(|e| md_err(e.to_string()))?;
        let md = ModelDescription::parse(&xml).map_err(md_err)?;
        let mapping = variables::resolve(&md, &overrides.variables).map_err(PlantError::Setting)?;
        let entries = overrides.settings().map_err(PlantError::Setting)?;
        let current = (
            mapping.current.name.as_str(),
            mapping.current.value_reference,
        );
        let settings =
            parameters::resolve(&md, &entries, Some(current)).map_err(PlantError::Setting)?;
        let strategy = if md.can_get_and_set_fmu_state {
            ResetStrategy::FmuState
        } else {
            ResetStrategy::Reset
        };
        let mut plant = Self {
            initial: None,
            instance: None,
            import,
            md,
            path: path.to_path_buf(),
            mapping,
            settings,
            substeps: overrides.substeps(),
            strategy,
            stop_time,
            time: 0.0,
        };
        plant.instantiate()?;
        plant.initialise()?;
        if plant.strategy == ResetStrategy::FmuState {
            let s = plant
                .instance()
                .get_fmu_state()
                .map_err(init_err("fmi2GetFMUstate"))?;
            plant.initial = Some(s);
        }
        Ok(plant)
    }

    fn instance(&mut self) -> &mut InstanceCS {
        self.instance.as_mut().expect("instantiated")
    }

    fn instantiate(&mut self) -> Result<(), PlantError> {
        // The old instance (and any state it owns) goes before the new one exists: an FMU may
        // allow only one instance per process.
        self.initial = None;
        self.instance = None;
        let instance = self
            .import
            .instantiate_cs("pilc", false, true)
            .map_err(|source| PlantError::Instantiate {
                path: self.path.clone(),
                source,
            })?;
        self.instance = Some(instance);
        Ok(())
    }

    /// Setup, parameters, initialisation: from the instantiated state to step-complete at t = 0.
    fn initialise(&mut self) -> Result<(), PlantError> {
        let stop = self.stop_time;
        let settings = self.settings.clone();
        let inst = self.instance();
        inst.setup_experiment(None, 0.0, Some(stop))
            .map_err(init_err("fmi2SetupExperiment"))?;
        for s in &settings {
            let vr = [s.value_reference];
            let (call, result) = match s.value {
                Typed::Real(v) => ("fmi2SetReal", inst.set_real(&vr, &[v])),
                Typed::Integer(v) => ("fmi2SetInteger", inst.set_integer(&vr, &[v])),
                Typed::Boolean(v) => ("fmi2SetBoolean", inst.set_boolean(&vr, &[i32::from(v)])),
            };
            result.map_err(|e| call_err(call, 0.0, format!(": {} = {:?}", s.name, s.value), e))?;
        }
        Common::enter_initialization_mode(inst).map_err(init_err("fmi2EnterInitializationMode"))?;
        inst.exit_initialization_mode()
            .map_err(init_err("fmi2ExitInitializationMode"))?;
        Ok(())
    }

    /// The error for an fmi2Discard of the step from `t`, with what the status queries say.
    fn discarded(&mut self, t: f64) -> PlantError {
        let inst = self.instance();
        let reached = match inst.last_successful_time() {
            Ok(last) => format!("; the FMU got to t = {last:.6} s (fmi2LastSuccessfulTime)"),
            Err(e) => format!("; fmi2GetRealStatus(fmi2LastSuccessfulTime) returned {e}"),
        };
        let ends = match inst.terminated() {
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

    /// How the FMU is put back to its initial state now.
    pub fn reset_strategy(&self) -> ResetStrategy {
        self.strategy
    }

    /// A hint for a failed step when the FMU's default step is shorter than pilc's.
    fn step_hint(&self, h: f64) -> String {
        match self.md.default_step {
            Some(d) if d < h * (1.0 - 1e-9) => format!(
                " (the FMU's default step is {d} s, shorter than the {h} s pilc took: if it \
                 needs steps that short, set [plant] substeps = {})",
                (h * self.substeps as f64 / d).ceil()
            ),
            _ => String::new(),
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
            reset: Some(self.strategy),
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
        if self.strategy == ResetStrategy::FmuState {
            let restored = match &self.initial {
                Some(s) => self
                    .instance
                    .as_mut()
                    .expect("instantiated")
                    .set_fmu_state(s)
                    .ok(),
                None => Err(Fmi2Error::Error),
            };
            if restored.is_ok() {
                return Ok(());
            }
            // From now on, and in summary.json, the next way.
            self.initial = None;
            self.strategy = ResetStrategy::Reset;
        }
        if self.strategy == ResetStrategy::Reset {
            if self.instance().reset().is_ok() {
                return self.initialise();
            }
            self.strategy = ResetStrategy::Reinstantiate;
        }
        self.instantiate()?;
        self.initialise()
    }

    fn outputs(&mut self) -> Result<Outputs, PlantError> {
        let (time, m) = (self.time, self.mapping.clone());
        let mut v = [0.0, f64::NAN];
        let inst = self.instance();
        match &m.friction {
            Some(f) => inst.get_real(&[m.position.value_reference, f.value_reference], &mut v),
            None => inst.get_real(&[m.position.value_reference], &mut v[..1]),
        }
        .map_err(|e| call_err("fmi2GetReal", time, String::new(), e))?;
        if !v[0].is_finite() {
            return Err(PlantError::NonFiniteOutput {
                name: m.position.name.clone(),
                value: v[0],
                time,
            });
        }
        Ok(Outputs {
            x: m.position.to_si(v[0]),
            t_f: m.friction.as_ref().map_or(f64::NAN, |f| f.to_si(v[1])),
        })
    }

    fn step(&mut self, t: f64, h: f64, i: f64) -> Result<(), PlantError> {
        let current = &self.mapping.current;
        let (vr, raw, name) = (
            current.value_reference,
            current.from_si(i),
            current.name.clone(),
        );
        self.instance()
            .set_real(&[vr], &[raw])
            .map_err(|e| call_err("fmi2SetReal", t, format!(": {name} = {raw}"), e))?;
        let sub = h / self.substeps as f64;
        for k in 0..self.substeps {
            let start = t + k as f64 * sub;
            let status = match self.instance().do_step(start, sub, true) {
                Ok(Fmi2Res::OK | Fmi2Res::Warning) => continue,
                Err(Fmi2Error::Discard) => return Err(self.discarded(start)),
                Ok(Fmi2Res::Pending) => "fmi2Pending (asynchronous steps are not supported)",
                Err(Fmi2Error::Error) => "fmi2Error",
                Err(Fmi2Error::Fatal) => "fmi2Fatal",
                Err(Fmi2Error::TypesPlatformMismatch(_)) => "a types-platform mismatch",
            };
            return Err(PlantError::Step {
                time: start,
                status,
                detail: self.step_hint(sub),
            });
        }
        self.time = t + h;
        Ok(())
    }

    /// Every parameter (causality `parameter`) the FMU declares as Real, Integer, Boolean (as
    /// 0 or 1) or Enumeration, read back with fmi2GetReal / GetInteger / GetBoolean.
    fn parameters(&mut self) -> Result<Parameters, PlantError> {
        let (mut reals, mut integers, mut booleans) = (Vec::new(), Vec::new(), Vec::new());
        for v in &self.md.variables {
            if v.causality != Causality::Parameter {
                continue;
            }
            let entry = (v.name.clone(), v.value_reference);
            match v.kind {
                Kind::Real { .. } => reals.push(entry),
                Kind::Integer | Kind::Enumeration { .. } => integers.push(entry),
                Kind::Boolean => booleans.push(entry),
                Kind::String => {}
            }
        }
        let time = self.time;
        let inst = self.instance.as_mut().expect("instantiated");
        let mut out = Parameters::new();
        let vrs: Vec<u32> = reals.iter().map(|(_, vr)| *vr).collect();
        let mut values = vec![0.0; vrs.len()];
        inst.get_real(&vrs, &mut values)
            .map_err(|e| call_err("fmi2GetReal", time, ": parameters".into(), e))?;
        out.extend(reals.into_iter().map(|(n, _)| n).zip(values));
        let vrs: Vec<u32> = integers.iter().map(|(_, vr)| *vr).collect();
        let mut values = vec![0; vrs.len()];
        inst.get_integer(&vrs, &mut values)
            .map_err(|e| call_err("fmi2GetInteger", time, ": parameters".into(), e))?;
        out.extend(
            integers
                .into_iter()
                .map(|(n, _)| n)
                .zip(values.into_iter().map(f64::from)),
        );
        let vrs: Vec<u32> = booleans.iter().map(|(_, vr)| *vr).collect();
        let mut values = vec![0; vrs.len()];
        inst.get_boolean(&vrs, &mut values)
            .map_err(|e| call_err("fmi2GetBoolean", time, ": parameters".into(), e))?;
        out.extend(
            booleans
                .into_iter()
                .map(|(n, _)| n)
                .zip(values.into_iter().map(|b| f64::from(u8::from(b != 0)))),
        );
        Ok(out)
    }
}
