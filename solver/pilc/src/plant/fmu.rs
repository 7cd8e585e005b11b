//! An FMI 2.0 or FMI 3.0 co-simulation FMU as the plant.
//!
//! [`FmuFile`] is the unpacked and checked FMU, shared between threads; each [`FmuPlant`] is one
//! instance of it (an FMI instance is not `Send`: each worker thread opens its own).
//!
//! Opening an FMU reads its `modelDescription.xml` from the archive first and says what the
//! FMU is when pilc cannot drive it (Model Exchange only, FMI 1.0, ...); then it unpacks the
//! archive into a folder of this process (`scratch`, entries outside it refused: `archive`),
//! and checks the shared library before anything loads it (`library`). The version picks the
//! instance: FMI 2.0 through the `fmi` crate (`v2`), FMI 3.0 on its raw bindings (`v3`); the
//! learner sees one [`FmuPlant`] either way.
//!
//! Before an instance exists, the model description (read again here for what the `fmi`
//! crate's schema drops: units and enumeration items) is checked for the variables
//! `[plant.variables]` names, and every `[plant]` parameter is typed against it. Each sample
//! writes the current in the FMU's unit and reads the position and friction back in m and N m.
//!
//! Before every trial an instance is put back to its initial state in the first way that
//! works: restoring the FMU state taken after initialisation (when it declares
//! `canGetAndSetFMUstate`), else a reset (fmi2Reset, fmi3Reset) and a new initialisation with
//! the parameters set again, else (its reset failed) freeing the instance and instantiating it
//! again. An instance can also take other `[plant]` settings of the same unpacked FMU
//! ([`FmuPlant::configure`]: how a sweep's worker reuses its instance from run to run).
//!
//! Logging: by default pilc asks only for the FMU's categories of messages that report a
//! problem (declared names containing "warning", "discard", "error" or "fatal", such as the
//! standard `logStatusWarning` and `logStatusError`), so that an FMU does not format a message
//! for every step; [`FmuLog::All`] (`pilc run --fmu-log`) switches every category on. The
//! messages go to the `log` crate under the target [`INSTANCE_NAME`].

mod archive;
mod library;
mod scratch;
mod v2;
mod v3;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use fmi::fmi2::import::Fmi2Import;
use fmi::traits::FmiImport;

pub use archive::ArchiveError;
pub use library::LibraryProblem;
pub use scratch::root as unpack_root;

use super::flat::Flat;
use super::model_description::{Causality, FmiVersion, Head, Kind, ModelDescription};
use super::parameters::{self, Setting};
use super::variables::{self, Mapping};
use super::{
    CallStatus, FmuIdentity, Outputs, Parameters, Plant, PlantError, PlantInfo, PlantOverrides,
    ResetStrategy,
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
fn problem_categories(head: &Head) -> Vec<String> {
    head.log_categories
        .iter()
        .filter(|c| {
            let name = c.to_ascii_lowercase();
            PROBLEM_CATEGORIES.iter().any(|p| name.contains(p))
        })
        .cloned()
        .collect()
}

/// How an instance is asked to log.
#[derive(Clone, Copy)]
enum Logging<'a> {
    /// loggingOn = false.
    Off,
    /// Every category.
    All,
    /// Only these categories.
    Only(&'a [&'a str]),
}

/// The names of the calls an instance makes, for messages.
struct Calls {
    set_real: &'static str,
    get_real: &'static str,
    get_integer: &'static str,
    get_boolean: &'static str,
    get_state: &'static str,
    discard: &'static str,
}

/// Why a step did not complete.
enum StepError {
    /// The FMU discarded it (then [`Cs::discard_detail`] says more).
    Discard,
    /// Any other status, as it is written.
    Status(&'static str),
}

/// One co-simulation instance of either version, as [`FmuPlant`] drives it.
trait Cs {
    /// Its version's call names.
    fn calls(&self) -> &'static Calls;
    /// Back to the instantiated state; false when that failed.
    fn reset(&mut self) -> bool;
    /// From instantiated to stepping at t = 0: experiment, parameters, initialisation.
    fn initialise(
        &mut self,
        stop: f64,
        settings: &[Setting],
        md: &ModelDescription,
    ) -> Result<(), PlantError>;
    /// Takes the current state as its snapshot (into the snapshot's memory when there is one).
    fn snapshot(&mut self) -> Result<(), CallStatus>;
    /// Restores the snapshot; false when there is none or that failed.
    fn restore(&mut self) -> bool;
    /// Drops the snapshot.
    fn forget_snapshot(&mut self);
    /// Sets one Real / Float64.
    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), CallStatus>;
    /// Reads Reals / Float64s into `out` (as many as `vrs`).
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), CallStatus>;
    /// Reads integers (`true`: an enumeration) into `out`.
    fn get_integer(&mut self, vrs: &[(u32, bool)], out: &mut [f64]) -> Result<(), CallStatus>;
    /// Reads booleans into `out` as 0 or 1.
    fn get_boolean(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), CallStatus>;
    /// One step of `h` from `t`.
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), StepError>;
    /// After a discarded step: where the FMU got to and whether it can go on.
    fn discard_detail(&mut self) -> String;
}

/// The unpacked FMU (its folder goes with it).
#[allow(clippy::large_enum_variant, reason = "one per unpacked FMU")]
enum Import {
    /// As the `fmi` crate holds it.
    V2(Fmi2Import),
    /// The folder and the library's path inside it. Not an `Fmi3Import`: the `fmi` crate's
    /// FMI 3.0 schema rejects valid model descriptions (its `BaseUnit` spells `A` and `K` in
    /// lower case and refuses unknown attributes), and pilc reads the XML itself anyway.
    V3 {
        dir: tempfile::TempDir,
        library: PathBuf,
    },
}

impl Import {
    fn dir(&self) -> &Path {
        match self {
            Import::V2(i) => i.archive_path(),
            Import::V3 { dir, .. } => dir.path(),
        }
    }
}

/// The unpacked FMU and what was read from it, whatever the `[plant]` settings.
struct Unpacked {
    // Field order: the import (and its folder) goes before this process's folder.
    import: Import,
    head: Head,
    md: ModelDescription,
    path: PathBuf,
    problem_categories: Vec<String>,
    _scratch: Arc<scratch::ProcessDir>,
}

/// What every instance of an FMU with one set of `[plant]` settings shares: the unpacked FMU
/// and what was checked in it for those settings.
struct Shared {
    fmu: Arc<Unpacked>,
    mapping: Mapping,
    settings: Vec<Setting>,
    substeps: usize,
}

/// An FMI 2.0 or 3.0 co-simulation FMU unpacked once and checked for the variables
/// `[plant.variables]` names and the `[plant]` settings: it opens any number of [`FmuPlant`]s.
/// Cheap to clone, `Send` and `Sync`.
#[derive(Clone)]
pub struct FmuFile {
    shared: Arc<Shared>,
}

/// Reads, checks and unpacks the FMU `path` (see the module's text).
fn unpack(path: &Path) -> Result<Unpacked, PlantError> {
    let archive_err = |source| PlantError::Archive {
        path: path.to_path_buf(),
        source: Box::new(source),
    };
    let md_err = |source| PlantError::ModelDescription {
        path: path.to_path_buf(),
        source,
    };
    let mut archive = archive::Archive::open(path).map_err(archive_err)?;
    let xml = archive.model_description().map_err(archive_err)?;
    let head = Head::parse(&xml).map_err(md_err)?;
    if let Some(what) = head.unsupported() {
        return Err(PlantError::Unsupported {
            path: path.to_path_buf(),
            what,
        });
    }
    let md = ModelDescription::parse(&xml).map_err(md_err)?;
    let scratch = scratch::process_dir().map_err(|source| PlantError::Scratch {
        dir: scratch::root(),
        source,
    })?;
    let dir = tempfile::Builder::new()
        .prefix("fmu-")
        .tempdir_in(scratch.path())
        .map_err(|source| PlantError::Scratch {
            dir: scratch.path().to_path_buf(),
            source,
        })?;
    archive.unpack(dir.path()).map_err(archive_err)?;
    let schema_err = |source| PlantError::Schema {
        path: path.to_path_buf(),
        source: Flat(source),
    };
    let id = head
        .co_simulation
        .as_ref()
        .map_or("", |cs| cs.model_identifier.as_str());
    let import_err = |source| PlantError::Import {
        path: path.to_path_buf(),
        source,
    };
    let (import, library) = match head.version {
        FmiVersion::V3 => {
            let library = v3::library_path(id).map_err(import_err)?;
            (
                Import::V3 {
                    dir,
                    library: library.clone(),
                },
                library,
            )
        }
        FmiVersion::V2 | FmiVersion::V1 => {
            let import = Fmi2Import::new(dir, &xml).map_err(schema_err)?;
            let library = import.shared_lib_path(id).map_err(import_err)?;
            (Import::V2(import), library)
        }
    };
    let on_disk = import.dir().join(&library);
    let problem = if on_disk.exists() {
        library::check(&on_disk).err()
    } else {
        let present = archive.names_under("binaries/");
        Some(LibraryProblem::Missing {
            present: if present.is_empty() {
                "it has no binaries at all".into()
            } else {
                format!("it has {}", present.join(", "))
            },
        })
    };
    if let Some(problem) = problem {
        return Err(PlantError::Library {
            path: path.to_path_buf(),
            library,
            problem: Box::new(problem),
        });
    }
    Ok(Unpacked {
        import,
        problem_categories: problem_categories(&head),
        head,
        md,
        path: path.to_path_buf(),
        _scratch: scratch,
    })
}

impl FmuFile {
    /// The unit of each parameter that declares one, from its model description.
    pub fn parameter_units(&self) -> BTreeMap<String, String> {
        self.shared.fmu.md.parameter_units()
    }

    /// Reads and checks `path` (what it is, its library), unpacks it, and checks its variables
    /// and the `[plant]` settings against its model description.
    pub fn open(path: &Path, overrides: &PlantOverrides) -> Result<Self, PlantError> {
        if !path.is_file() {
            return Err(PlantError::NotFound(path.to_path_buf()));
        }
        Self::configured(Arc::new(unpack(path)?), overrides)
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

    /// Its FMI version.
    pub fn version(&self) -> FmiVersion {
        self.shared.fmu.head.version
    }

    /// The folder it is unpacked in (removed when the last clone and instance are gone).
    pub fn unpacked_dir(&self) -> &Path {
        self.shared.fmu.import.dir()
    }

    /// Whether the FMU declares canBeInstantiatedOnlyOncePerProcess (then no two instances may
    /// exist at once).
    pub fn once_per_process(&self) -> bool {
        let cs = self.shared.fmu.head.co_simulation.as_ref();
        cs.is_some_and(|cs| cs.once_per_process)
    }

    /// A new instance, initialised for trials of `stop_time` seconds, with the log categories
    /// `log` asks for.
    pub fn instantiate(&self, stop_time: f64, log: FmuLog) -> Result<FmuPlant, PlantError> {
        let mut plant = FmuPlant {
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

/// One instance of an FMI 2.0 or 3.0 co-simulation FMU.
pub struct FmuPlant {
    // Field order matters: the instance (and the state it took) is dropped before the shared
    // import (which owns the unpacked folder).
    /// None only while it is instantiated again.
    instance: Option<Box<dyn Cs>>,
    shared: Arc<Shared>,
    log: FmuLog,
    strategy: ResetStrategy,
    stop_time: f64,
    /// End of the last completed step (the time of the outputs).
    time: f64,
    /// The trial input's value after each reset (`Plant::set_trial`): trial - 1.
    trial_value: f64,
}

fn call_err(call: &'static str, time: f64, detail: String, source: CallStatus) -> PlantError {
    PlantError::Call {
        call,
        time,
        detail,
        source,
    }
}

impl FmuPlant {
    /// Back to the initial state by the current strategy, falling back to the next one.
    fn restart(&mut self) -> Result<(), PlantError> {
        self.time = 0.0;
        if self.strategy == ResetStrategy::FmuState {
            if self.instance().restore() {
                return Ok(());
            }
            // From now on, and in summary.json, the next way.
            self.instance().forget_snapshot();
            self.strategy = ResetStrategy::Reset;
        }
        if self.strategy == ResetStrategy::Reset {
            if self.instance().reset() {
                return self.initialise();
            }
            self.strategy = ResetStrategy::Reinstantiate;
        }
        self.instantiate()?;
        self.initialise()
    }

    /// Loads `path`, checks it (see [`FmuFile::open`]), instantiates it for co-simulation
    /// (problem log categories only) and initialises it. `stop_time` is the trial length passed
    /// to the initialisation. To open several instances, use [`FmuFile`].
    pub fn load(
        path: &Path,
        overrides: &PlantOverrides,
        stop_time: f64,
    ) -> Result<Self, PlantError> {
        FmuFile::open(path, overrides)?.instantiate(stop_time, FmuLog::default())
    }

    fn instance(&mut self) -> &mut dyn Cs {
        self.instance.as_deref_mut().expect("instantiated")
    }

    /// Takes the initialised state as the one each trial starts from, while the strategy is
    /// [`ResetStrategy::FmuState`] (into the snapshot's own memory when there is one).
    fn snapshot(&mut self) -> Result<(), PlantError> {
        if self.strategy != ResetStrategy::FmuState {
            return Ok(());
        }
        let inst = self.instance();
        let call = inst.calls().get_state;
        inst.snapshot()
            .map_err(|e| call_err(call, 0.0, String::new(), e))
    }

    /// Makes this instance one of `file` for trials of `stop_time` seconds, as
    /// [`FmuFile::instantiate`] would give it: `file` must be this instance's FMU with any
    /// `[plant]` settings ([`FmuFile::with_overrides`]). With the parameters and stop time it
    /// already has, nothing is called (every trial starts from the initial state anyway);
    /// otherwise a reset (or, if that fails, a new instance), the parameters and the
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
        let reset = self.instance.as_mut().map(|i| i.reset());
        if reset != Some(true) {
            self.instantiate()?;
        }
        self.initialise()?;
        self.snapshot()
    }

    fn instantiate(&mut self) -> Result<(), PlantError> {
        // The old instance (and any state it owns) goes before the new one exists: an FMU may
        // allow only one instance per process.
        self.instance = None;
        let fmu = &self.shared.fmu;
        let names: Vec<&str> = fmu.problem_categories.iter().map(String::as_str).collect();
        let logging = match self.log {
            FmuLog::All => Logging::All,
            // Nothing to choose from: debug logging off, as FMI defines loggingOn.
            FmuLog::Problems if names.is_empty() => Logging::Off,
            FmuLog::Problems => Logging::Only(&names),
        };
        let instance: Box<dyn Cs> = match &fmu.import {
            Import::V2(import) => Box::new(v2::instantiate(import, &fmu.path, logging)?),
            Import::V3 { dir, library } => Box::new(v3::instantiate(
                dir.path(),
                library,
                &fmu.head,
                &fmu.md,
                &fmu.path,
                logging,
            )?),
        };
        self.instance = Some(instance);
        Ok(())
    }

    /// Setup, parameters, initialisation: from the instantiated state to step-complete at t = 0.
    fn initialise(&mut self) -> Result<(), PlantError> {
        let stop = self.stop_time;
        let shared = Arc::clone(&self.shared);
        self.instance()
            .initialise(stop, &shared.settings, &shared.fmu.md)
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
        let head = &fmu.head;
        let model_identifier = head
            .co_simulation
            .as_ref()
            .map_or_else(|| head.model_name.clone(), |cs| cs.model_identifier.clone());
        let identity = FmuIdentity {
            path: std::path::absolute(&fmu.path).unwrap_or_else(|_| fmu.path.clone()),
            guid: head.guid.clone(),
            model_identifier,
            generation_tool: head.generation_tool.clone(),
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
            units: fmu.md.parameter_units(),
        }
    }

    fn reset(&mut self) -> Result<(), PlantError> {
        self.restart()?;
        let Some(trial) = &self.shared.mapping.trial else {
            return Ok(());
        };
        let (vr, raw) = (trial.value_reference, trial.from_si(self.trial_value));
        let name = trial.name.clone();
        let inst = self.instance();
        let call = inst.calls().set_real;
        inst.set_real(vr, raw)
            .map_err(|e| call_err(call, 0.0, format!(": {name} = {raw}"), e))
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
        let inst = self.instance.as_deref_mut().expect("instantiated");
        let call = inst.calls().get_real;
        match &m.friction {
            Some(f) => inst.get_real(&[m.position.value_reference, f.value_reference], &mut v),
            None => inst.get_real(&[m.position.value_reference], &mut v[..1]),
        }
        .map_err(|e| call_err(call, time, String::new(), e))?;
        if !v[0].is_finite() {
            return Err(PlantError::NonFiniteOutput {
                call,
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
        let inst = self.instance.as_deref_mut().expect("instantiated");
        if let Err(e) = inst.set_real(vr, raw) {
            let name = &self.shared.mapping.current.name;
            let call = inst.calls().set_real;
            return Err(call_err(call, t, format!(": {name} = {raw}"), e));
        }
        let sub = h / substeps as f64;
        for k in 0..substeps {
            let start = t + k as f64 * sub;
            let inst = self.instance.as_deref_mut().expect("instantiated");
            let (status, detail) = match inst.do_step(start, sub) {
                Ok(()) => continue,
                Err(StepError::Discard) => (inst.calls().discard, inst.discard_detail()),
                Err(StepError::Status(s)) => (s, self.step_hint(sub)),
            };
            return Err(PlantError::Step {
                time: start,
                status,
                detail,
            });
        }
        self.time = t + h;
        Ok(())
    }

    /// Every parameter (causality `parameter`) the FMU declares as Real, Integer, Boolean (as
    /// 0 or 1) or Enumeration, read back with its version's getters.
    fn parameters(&mut self) -> Result<Parameters, PlantError> {
        let (mut reals, mut integers, mut booleans) = (Vec::new(), Vec::new(), Vec::new());
        for v in &self.shared.fmu.md.variables {
            if v.causality != Causality::Parameter {
                continue;
            }
            let (name, vr) = (v.name.clone(), v.value_reference);
            match v.kind {
                Kind::Real { .. } => reals.push((name, vr)),
                Kind::Integer => integers.push((name, (vr, false))),
                Kind::Enumeration { .. } => integers.push((name, (vr, true))),
                Kind::Boolean => booleans.push((name, vr)),
                Kind::String | Kind::Other(_) => {}
            }
        }
        let time = self.time;
        let inst = self.instance.as_deref_mut().expect("instantiated");
        let calls = inst.calls();
        let err = |call| move |e| call_err(call, time, ": parameters".into(), e);
        let mut out = Parameters::new();
        let vrs: Vec<u32> = reals.iter().map(|(_, vr)| *vr).collect();
        let mut values = vec![0.0; vrs.len()];
        inst.get_real(&vrs, &mut values)
            .map_err(err(calls.get_real))?;
        out.extend(reals.into_iter().map(|(n, _)| n).zip(values));
        let vrs: Vec<(u32, bool)> = integers.iter().map(|(_, vr)| *vr).collect();
        let mut values = vec![0.0; vrs.len()];
        inst.get_integer(&vrs, &mut values)
            .map_err(err(calls.get_integer))?;
        out.extend(integers.into_iter().map(|(n, _)| n).zip(values));
        let vrs: Vec<u32> = booleans.iter().map(|(_, vr)| *vr).collect();
        let mut values = vec![0.0; vrs.len()];
        inst.get_boolean(&vrs, &mut values)
            .map_err(err(calls.get_boolean))?;
        out.extend(booleans.into_iter().map(|(n, _)| n).zip(values));
        Ok(out)
    }
}
