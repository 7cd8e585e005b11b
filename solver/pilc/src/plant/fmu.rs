//! An FMI 2.0 co-simulation FMU as the plant, loaded with the `fmi` crate.
//!
//! [`FmuFile`] is the unpacked and checked FMU, shared between threads; each [`FmuPlant`] is one
//! instance of it (an FMI instance is not `Send`: each worker thread opens its own).
//!
//! Before an instance exists, the model description (read again here for what the `fmi`
//! crate's schema drops: units and enumeration items) is checked for the variables
//! `[plant.variables]` names, and every `[plant]` parameter is typed against it. Each sample
//! writes the current in the FMU's unit and reads the position and friction back in m and N m.
//!
//! Before every trial an instance is put back to its initial state in the first way that
//! works: restoring the FMU state taken after initialisation (when it declares
//! `canGetAndSetFMUstate`), else fmi2Reset and a new initialisation with the parameters set
//! again, else (its reset failed) freeing the instance and instantiating it again. An
//! instance can also take other `[plant]` settings of the same unpacked FMU
//! ([`FmuPlant::configure`]: how a sweep's worker reuses its instance from run to run).
//!
//! Logging: by default pilc asks only for the FMU's categories of messages that report a
//! problem (declared names containing "warning", "discard", "error" or "fatal", such as the
//! standard `logStatusWarning` and `logStatusError`), so that an FMU does not format a message
//! for every step; [`FmuLog::All`] (`pilc run --fmu-log`) switches every category on. The
//! messages go to the `log` crate under the target [`INSTANCE_NAME`].

use std::path::{Path, PathBuf};
use std::sync::Arc;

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

/// The unpacked FMU and what was read from it, whatever the `[plant]` settings.
struct Unpacked {
    import: Fmi2Import,
    md: ModelDescription,
    path: PathBuf,
    once_per_process: bool,
    problem_categories: Vec<String>,
}

/// What every instance of an FMU with one set of `[plant]` settings shares: the unpacked FMU
/// and what was checked in it for those settings.
struct Shared {
    fmu: Arc<Unpacked>,
    mapping: Mapping,
    settings: Vec<Setting>,
    substeps: usize,
}

/// An FMI 2.0 co-simulation FMU unpacked once and checked for the variables `[plant.variables]`
/// names and the `[plant]` settings: it opens any number of [`FmuPlant`]s. Cheap to clone,
/// `Send` and `Sync`.
#[derive(Clone)]
pub struct FmuFile {
    shared: Arc<Shared>,
}

impl FmuFile {
    /// Unpacks `path` and checks its variables and the `[plant]` settings against its model
    /// description.
    pub fn open(path: &Path, overrides: &PlantOverrides) -> Result<Self, PlantError> {
        if !path.is_file() {
            return Err(PlantError::NotFound(path.to_path_buf()));
        }
        let import: Fmi2Import =
            fmi::import::from_path(path).map_err(|source| PlantError::Import {
                path: path.to_path_buf(),
                source,
            })?;
        let xml = std::fs::read_to_string(import.archive_path().join("modelDescription.xml"))
            .map_err(|source| PlantError::ReadModelDescription {
                path: path.to_path_buf(),
                source,
            })?;
        let md = ModelDescription::parse(&xml).map_err(|source| PlantError::ModelDescription {
            path: path.to_path_buf(),
            source,
        })?;
        let once_per_process = import
            .model_description()
            .co_simulation
            .as_ref()
            .and_then(|cs| cs.can_be_instantiated_only_once_per_process)
            .unwrap_or(false);
        let problem_categories = problem_categories(&import);
        let fmu = Arc::new(Unpacked {
            import,
            md,
            path: path.to_path_buf(),
            once_per_process,
            problem_categories,
        });
        Self::configured(fmu, overrides)
    }

    /// The same unpacked FMU with other `[plant]` settings, checked against its model
    /// description (nothing is unpacked or loaded again). Its instances can take over one
    /// of this file's ([`FmuPlant::configure`]).
    pub fn with_overrides(&self, overrides: &PlantOverrides) -> Result<Self, PlantError> {
        Self::configured(Arc::clone(&self.shared.fmu), overrides)
    }

    fn configured(fmu: Arc<Unpacked>, overrides: &PlantOverrides) -> Result<Self, PlantError> {
        let md = &fmu.md;
        let mapping = variables::resolve(md, &overrides.variables)?;
        let entries = overrides.settings()?;
        let current = (
            mapping.current.name.as_str(),
            mapping.current.value_reference,
        );
        let settings = parameters::resolve(md, &entries, Some(current))?;
        Ok(Self {
            shared: Arc::new(Shared {
                fmu,
                mapping,
                settings,
                substeps: overrides.substeps(),
            }),
        })
    }

    /// The FMU file.
    pub fn path(&self) -> &Path {
        &self.shared.fmu.path
    }

    /// Whether the FMU declares canBeInstantiatedOnlyOncePerProcess (then no two instances may
    /// exist at once).
    pub fn once_per_process(&self) -> bool {
        self.shared.fmu.once_per_process
    }

    /// A new instance, initialised for trials of `stop_time` seconds, with the log categories
    /// `log` asks for.
    pub fn instantiate(&self, stop_time: f64, log: FmuLog) -> Result<FmuPlant, PlantError> {
        let mut plant = FmuPlant {
            initial: None,
            instance: None,
            shared: Arc::clone(&self.shared),
            log,
            strategy: self.shared.first_strategy(),
            stop_time,
            time: 0.0,
            trial_value: 0.0,
        };
        plant.instantiate()?;
        plant.initialise()?;
        plant.snapshot()?;
        Ok(plant)
    }
}

impl Shared {
    /// How an instance is put back to its initial state first (see the module's text).
    fn first_strategy(&self) -> ResetStrategy {
        if self.fmu.md.can_get_and_set_fmu_state {
            ResetStrategy::FmuState
        } else {
            ResetStrategy::Reset
        }
    }
}

/// One instance of an FMI 2.0 co-simulation FMU, driven through the `fmi` crate.
pub struct FmuPlant {
    // Field order matters: the snapshot and the instance are dropped before the shared import
    // (which owns the unpacked folder).
    /// Snapshot of the initialised state, restored before each trial while the strategy is
    /// [`ResetStrategy::FmuState`].
    initial: Option<FmuState>,
    /// None only while it is instantiated again.
    instance: Option<InstanceCS>,
    shared: Arc<Shared>,
    log: FmuLog,
    strategy: ResetStrategy,
    stop_time: f64,
    /// End of the last completed step (the time of the outputs).
    time: f64,
    /// The trial input's value after each reset (`Plant::set_trial`): trial - 1.
    trial_value: f64,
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
    /// Back to the initial state by the current strategy, falling back to the next one.
    fn restart(&mut self) -> Result<(), PlantError> {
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

    /// Loads `path`, checks it (see [`FmuFile::open`]), instantiates it for co-simulation
    /// (problem log categories only) and initialises it. `stop_time` is the trial length passed
    /// to `fmi2SetupExperiment`. To open several instances, use [`FmuFile`].
    pub fn load(
        path: &Path,
        overrides: &PlantOverrides,
        stop_time: f64,
    ) -> Result<Self, PlantError> {
        FmuFile::open(path, overrides)?.instantiate(stop_time, FmuLog::default())
    }

    fn instance(&mut self) -> &mut InstanceCS {
        self.instance.as_mut().expect("instantiated")
    }

    /// Takes the initialised state as the one each trial starts from, while the strategy is
    /// [`ResetStrategy::FmuState`] (into the snapshot's own memory when there is one).
    fn snapshot(&mut self) -> Result<(), PlantError> {
        if self.strategy != ResetStrategy::FmuState {
            return Ok(());
        }
        let taken = match self.initial.take() {
            Some(s) => {
                let updated = self.instance().update_fmu_state(&s).ok();
                updated.map(|_| s)
            }
            None => self.instance().get_fmu_state(),
        };
        self.initial = Some(taken.map_err(init_err("fmi2GetFMUstate"))?);
        Ok(())
    }

    /// Makes this instance one of `file` for trials of `stop_time` seconds, as
    /// [`FmuFile::instantiate`] would give it: `file` must be this instance's FMU with any
    /// `[plant]` settings ([`FmuFile::with_overrides`]). With the parameters and stop time it
    /// already has, nothing is called (every trial starts from the initial state anyway);
    /// otherwise fmi2Reset (or, if that fails, a new instance), the parameters and the
    /// initialisation again, and a new snapshot of the initial state.
    pub fn configure(&mut self, file: &FmuFile, stop_time: f64) -> Result<(), PlantError> {
        if !Arc::ptr_eq(&self.shared.fmu, &file.shared.fmu) {
            return Err(PlantError::OtherFmu {
                instance: self.shared.fmu.path.clone(),
                file: file.path().to_path_buf(),
            });
        }
        let same = self.shared.settings == file.shared.settings
            && self.stop_time.to_bits() == stop_time.to_bits()
            && self.instance.is_some();
        self.shared = Arc::clone(&file.shared);
        self.stop_time = stop_time;
        self.time = 0.0;
        if same && self.strategy == self.shared.first_strategy() {
            return Ok(());
        }
        self.strategy = self.shared.first_strategy();
        let reset = self.instance.as_mut().map(|i| i.reset().is_ok());
        if reset != Some(true) {
            self.instantiate()?;
        }
        self.initialise()?;
        self.snapshot()
    }

    fn instantiate(&mut self) -> Result<(), PlantError> {
        // The old instance (and any state it owns) goes before the new one exists: an FMU may
        // allow only one instance per process.
        self.initial = None;
        self.instance = None;
        let sh = &self.shared.fmu;
        let instantiate_err = |source| PlantError::Instantiate {
            path: sh.path.clone(),
            source,
        };
        let log_err = |e| call_err("fmi2SetDebugLogging", 0.0, String::new(), e);
        let instance = match self.log {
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
        self.instance = Some(instance);
        Ok(())
    }

    /// Setup, parameters, initialisation: from the instantiated state to step-complete at t = 0.
    fn initialise(&mut self) -> Result<(), PlantError> {
        let stop = self.stop_time;
        let shared = Arc::clone(&self.shared);
        let inst = self.instance();
        inst.setup_experiment(None, 0.0, Some(stop))
            .map_err(init_err("fmi2SetupExperiment"))?;
        for s in &shared.settings {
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

    /// A hint for a failed step when the FMU's default step is shorter than pilc's.
    fn step_hint(&self, h: f64) -> String {
        match self.shared.fmu.md.default_step {
            Some(d) if d < h * (1.0 - 1e-9) => format!(
                " (the FMU's default step is {d} s, shorter than the {h} s pilc took: if it \
                 needs steps that short, set [plant] substeps = {})",
                (h * self.shared.substeps as f64 / d).ceil()
            ),
            _ => String::new(),
        }
    }
}

impl Plant for FmuPlant {
    fn describe(&self) -> PlantInfo {
        let fmu = &self.shared.fmu;
        let md = fmu.import.model_description();
        let model_identifier = md
            .co_simulation
            .as_ref()
            .map_or_else(|| md.model_name.clone(), |cs| cs.model_identifier.clone());
        let identity = FmuIdentity {
            path: std::path::absolute(&fmu.path).unwrap_or_else(|_| fmu.path.clone()),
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
        self.restart()?;
        let Some(trial) = &self.shared.mapping.trial else {
            return Ok(());
        };
        let (vr, raw) = (trial.value_reference, trial.from_si(self.trial_value));
        let name = trial.name.clone();
        self.instance()
            .set_real(&[vr], &[raw])
            .map_err(|e| call_err("fmi2SetReal", 0.0, format!(": {name} = {raw}"), e))?;
        Ok(())
    }

    fn set_trial(&mut self, trial: usize) {
        self.trial_value = trial.saturating_sub(1) as f64;
    }

    fn outputs(&mut self) -> Result<Outputs, PlantError> {
        // Fields borrowed apart, not `Arc::clone(&self.shared)`: the plants of parallel
        // workers share that Arc, and a count changed at every step bounces its cache line
        // between the cores.
        let (time, m) = (self.time, &self.shared.mapping);
        let mut v = [0.0, f64::NAN];
        let inst = self.instance.as_mut().expect("instantiated");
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
        let current = &self.shared.mapping.current;
        let (vr, raw) = (current.value_reference, current.from_si(i));
        let substeps = self.shared.substeps;
        if let Err(e) = self.instance().set_real(&[vr], &[raw]) {
            let name = &self.shared.mapping.current.name;
            return Err(call_err("fmi2SetReal", t, format!(": {name} = {raw}"), e));
        }
        let sub = h / substeps as f64;
        for k in 0..substeps {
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
        for v in &self.shared.fmu.md.variables {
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
