//! An FMI 3.0 co-simulation instance, on the `fmi` crate's raw bindings (`fmi::fmi3::binding`).
//! The crate's own FMI 3.0 instance has no FMU state functions (and its logger panics on a
//! status it does not know), so pilc makes the calls it needs itself: instantiate without event mode, logging, initialisation, reset, the
//! Float64 / Int32 / Int64 (enumerations) / Boolean getters and setters, fmi3DoStep, and
//! get / set / free FMU state.

use std::ffi::{c_char, CStr, CString};
use std::path::{Path, PathBuf};
use std::ptr;

use fmi::fmi3::binding::{self as b, Fmi3Binding};
use fmi::fmi3::Fmi3Error;

use super::{call_err, Calls, Cs, Logging, StepError};
use crate::plant::model_description::{Head, Kind, ModelDescription};
use crate::plant::parameters::{Setting, Typed};
use crate::plant::{CallStatus, PlantError, INSTANCE_NAME};

/// FMI 3.0's names of the calls pilc makes.
const CALLS: Calls = Calls {
    set_real: "fmi3SetFloat64",
    get_real: "fmi3GetFloat64",
    get_integer: "fmi3GetInt32 / fmi3GetInt64",
    get_boolean: "fmi3GetBoolean",
    get_state: "fmi3GetFMUState",
    discard: "fmi3Discard",
};

/// One instance, the FMU state it took (null: none) and what its last fmi3DoStep reported.
pub(super) struct Cs3 {
    state: b::fmi3FMUState,
    ptr: b::fmi3Instance,
    /// The FMU's functions; the library stays loaded while this lives.
    binding: Fmi3Binding,
    terminate: bool,
    last_successful_time: f64,
}

/// The status as a result, without trusting it to be one of the five.
fn status(s: b::fmi3Status) -> Result<(), CallStatus> {
    #[allow(non_upper_case_globals, reason = "the FMI 3.0 header's names")]
    match s {
        b::fmi3Status_fmi3OK | b::fmi3Status_fmi3Warning => Ok(()),
        b::fmi3Status_fmi3Discard => Err(CallStatus::Fmi3(Fmi3Error::Discard)),
        b::fmi3Status_fmi3Error => Err(CallStatus::Fmi3(Fmi3Error::Error)),
        _ => Err(CallStatus::Fmi3(Fmi3Error::Fatal)),
    }
}

/// fmi3LogMessageCallback: the FMU's messages to the `log` crate under [`INSTANCE_NAME`].
unsafe extern "C" fn log_message(
    _env: b::fmi3InstanceEnvironment,
    level: b::fmi3Status,
    category: b::fmi3String,
    message: b::fmi3String,
) {
    let text = |s: *const c_char| {
        if s.is_null() {
            String::new()
        } else {
            // SAFETY: a NUL-terminated string from the FMU, valid during the call.
            unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned()
        }
    };
    let (category, message) = (text(category), text(message));
    #[allow(non_upper_case_globals, reason = "the FMI 3.0 header's names")]
    let level = match level {
        b::fmi3Status_fmi3OK => log::Level::Info,
        b::fmi3Status_fmi3Warning | b::fmi3Status_fmi3Discard => log::Level::Warn,
        _ => log::Level::Error,
    };
    // A panic must not unwind into the FMU.
    let _ = std::panic::catch_unwind(|| {
        log::logger().log(
            &log::Record::builder()
                .args(format_args!("[{category}] {message}"))
                .level(level)
                .target(INSTANCE_NAME)
                .build(),
        );
    });
}

/// The FMI 3.0 functions pilc calls, each checked present before the first call (the binding
/// panics on a missing one).
fn missing(binding: &Fmi3Binding, with_state: bool) -> Option<&'static str> {
    let always = [
        (
            "fmi3InstantiateCoSimulation",
            binding.fmi3InstantiateCoSimulation.is_ok(),
        ),
        ("fmi3FreeInstance", binding.fmi3FreeInstance.is_ok()),
        ("fmi3SetDebugLogging", binding.fmi3SetDebugLogging.is_ok()),
        (
            "fmi3EnterInitializationMode",
            binding.fmi3EnterInitializationMode.is_ok(),
        ),
        (
            "fmi3ExitInitializationMode",
            binding.fmi3ExitInitializationMode.is_ok(),
        ),
        ("fmi3Reset", binding.fmi3Reset.is_ok()),
        ("fmi3SetFloat64", binding.fmi3SetFloat64.is_ok()),
        ("fmi3GetFloat64", binding.fmi3GetFloat64.is_ok()),
        ("fmi3SetInt32", binding.fmi3SetInt32.is_ok()),
        ("fmi3GetInt32", binding.fmi3GetInt32.is_ok()),
        ("fmi3SetInt64", binding.fmi3SetInt64.is_ok()),
        ("fmi3GetInt64", binding.fmi3GetInt64.is_ok()),
        ("fmi3SetBoolean", binding.fmi3SetBoolean.is_ok()),
        ("fmi3GetBoolean", binding.fmi3GetBoolean.is_ok()),
        ("fmi3DoStep", binding.fmi3DoStep.is_ok()),
    ];
    let state = [
        ("fmi3GetFMUState", binding.fmi3GetFMUState.is_ok()),
        ("fmi3SetFMUState", binding.fmi3SetFMUState.is_ok()),
        ("fmi3FreeFMUState", binding.fmi3FreeFMUState.is_ok()),
    ];
    let state = if with_state { &state[..] } else { &[] };
    always
        .iter()
        .chain(state)
        .find(|(_, present)| !present)
        .map(|(name, _)| *name)
}

/// Where FMI 3.0 puts the library of `model_identifier` for this platform, e.g.
/// `binaries/x86_64-linux/M.so`.
pub(super) fn library_path(model_identifier: &str) -> Result<PathBuf, fmi::Error> {
    use std::env::consts::{ARCH, DLL_SUFFIX, OS};
    let platform = fmi::fmi3::platform_folder(OS, ARCH)?;
    Ok(Path::new("binaries")
        .join(platform)
        .join(format!("{model_identifier}{DLL_SUFFIX}")))
}

/// A new instance of the FMU `path` unpacked in `dir` with its library at `library` (inside
/// `dir`), logging as `logging` says.
pub(super) fn instantiate(
    dir: &Path,
    library: &Path,
    head: &Head,
    md: &ModelDescription,
    path: &Path,
    logging: Logging<'_>,
) -> Result<Cs3, PlantError> {
    let instantiate_err = |source| PlantError::Instantiate {
        path: path.to_path_buf(),
        source,
    };
    // SAFETY: a library pilc checked (`super::library`) before; loading it runs its
    // initialisers, which is what loading an FMU means.
    let binding = unsafe { Fmi3Binding::new(dir.join(library)) }
        .map_err(|e| instantiate_err(fmi::Error::from(e)))?;
    if let Some(function) = missing(&binding, md.can_get_and_set_fmu_state) {
        return Err(PlantError::MissingFunction {
            path: path.to_path_buf(),
            function,
        });
    }
    let cstring = |s: &str| CString::new(s).map_err(|_| instantiate_err(fmi::Error::Instantiation));
    let name = cstring(INSTANCE_NAME)?;
    let token = cstring(&head.guid)?;
    // FMI 3.0: an absolute path with a trailing separator.
    let mut resources = std::path::absolute(dir.join("resources"))
        .unwrap_or_else(|_| dir.join("resources"))
        .display()
        .to_string();
    resources.push(std::path::MAIN_SEPARATOR);
    let resources = cstring(&resources)?;
    let logging_on = !matches!(logging, Logging::Off);
    // SAFETY: the strings live through the call; no intermediate variables (null, 0); the
    // logger is a function of this module that touches only its arguments.
    let ptr = unsafe {
        binding.fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            resources.as_ptr(),
            false,
            logging_on,
            false,
            false,
            ptr::null(),
            0,
            ptr::null_mut(),
            Some(log_message),
            None,
        )
    };
    if ptr.is_null() {
        return Err(instantiate_err(fmi::Error::Instantiation));
    }
    let mut inst = Cs3 {
        state: ptr::null_mut(),
        ptr,
        binding,
        terminate: false,
        last_successful_time: 0.0,
    };
    let log_err = |e| call_err("fmi3SetDebugLogging", 0.0, String::new(), e);
    match logging {
        Logging::Off => {}
        // No categories named: every category.
        Logging::All => inst.debug_logging(true, &[]).map_err(log_err)?,
        Logging::Only(names) => {
            // Every category off, then the problem categories on.
            inst.debug_logging(false, &[]).map_err(log_err)?;
            inst.debug_logging(true, names).map_err(log_err)?;
        }
    }
    Ok(inst)
}

impl Cs3 {
    fn debug_logging(&mut self, on: bool, names: &[&str]) -> Result<(), CallStatus> {
        let names: Vec<CString> = names.iter().filter_map(|n| CString::new(*n).ok()).collect();
        let pointers: Vec<b::fmi3String> = names.iter().map(|n| n.as_ptr()).collect();
        // SAFETY: `pointers` (and the strings they point to) live through the call.
        status(unsafe {
            self.binding
                .fmi3SetDebugLogging(self.ptr, on, pointers.len(), pointers.as_ptr())
        })
    }

    fn set_int32(&mut self, vr: u32, v: i32) -> Result<(), CallStatus> {
        // SAFETY: one value reference and one value, as the counts say.
        status(unsafe { self.binding.fmi3SetInt32(self.ptr, &vr, 1, &v, 1) })
    }

    fn set_int64(&mut self, vr: u32, v: i64) -> Result<(), CallStatus> {
        // SAFETY: one value reference and one value, as the counts say.
        status(unsafe { self.binding.fmi3SetInt64(self.ptr, &vr, 1, &v, 1) })
    }

    fn set_boolean(&mut self, vr: u32, v: bool) -> Result<(), CallStatus> {
        // SAFETY: one value reference and one value, as the counts say.
        status(unsafe { self.binding.fmi3SetBoolean(self.ptr, &vr, 1, &v, 1) })
    }
}

impl Drop for Cs3 {
    fn drop(&mut self) {
        // SAFETY: the state (if any) and the instance are this FMU's, freed once, state first.
        unsafe {
            if !self.state.is_null() {
                self.binding.fmi3FreeFMUState(self.ptr, &mut self.state);
            }
            self.binding.fmi3FreeInstance(self.ptr);
        }
    }
}

impl Cs for Cs3 {
    fn calls(&self) -> &'static Calls {
        &CALLS
    }

    fn reset(&mut self) -> bool {
        // SAFETY: a live instance.
        status(unsafe { self.binding.fmi3Reset(self.ptr) }).is_ok()
    }

    fn initialise(
        &mut self,
        stop: f64,
        settings: &[Setting],
        md: &ModelDescription,
    ) -> Result<(), PlantError> {
        let init = |call: &'static str| move |e| call_err(call, 0.0, String::new(), e);
        for s in settings {
            let enumeration = md
                .variable(&s.name)
                .is_some_and(|v| matches!(v.kind, Kind::Enumeration { .. }));
            let vr = s.value_reference;
            let (call, result) = match s.value {
                Typed::Real(v) => ("fmi3SetFloat64", self.set_real(vr, v)),
                Typed::Integer(v) if enumeration => {
                    ("fmi3SetInt64", self.set_int64(vr, i64::from(v)))
                }
                Typed::Integer(v) => ("fmi3SetInt32", self.set_int32(vr, v)),
                Typed::Boolean(v) => ("fmi3SetBoolean", self.set_boolean(vr, v)),
            };
            result.map_err(|e| call_err(call, 0.0, format!(": {} = {:?}", s.name, s.value), e))?;
        }
        // SAFETY: a live instance.
        status(unsafe {
            self.binding
                .fmi3EnterInitializationMode(self.ptr, false, 0.0, 0.0, true, stop)
        })
        .map_err(init("fmi3EnterInitializationMode"))?;
        // SAFETY: a live instance.
        status(unsafe { self.binding.fmi3ExitInitializationMode(self.ptr) })
            .map_err(init("fmi3ExitInitializationMode"))
    }

    fn snapshot(&mut self) -> Result<(), CallStatus> {
        // Into the state's own memory when there is one (fmi3GetFMUState updates it).
        // SAFETY: a live instance and its own state or null.
        status(unsafe { self.binding.fmi3GetFMUState(self.ptr, &mut self.state) })
    }

    fn restore(&mut self) -> bool {
        if self.state.is_null() {
            return false;
        }
        // SAFETY: a state this instance took.
        status(unsafe { self.binding.fmi3SetFMUState(self.ptr, self.state) }).is_ok()
    }

    fn forget_snapshot(&mut self) {
        if !self.state.is_null() {
            // SAFETY: a state this instance took, freed once (the pointer is nulled).
            unsafe { self.binding.fmi3FreeFMUState(self.ptr, &mut self.state) };
            self.state = ptr::null_mut();
        }
    }

    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), CallStatus> {
        // SAFETY: one value reference and one value, as the counts say.
        status(unsafe { self.binding.fmi3SetFloat64(self.ptr, &vr, 1, &value, 1) })
    }

    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), CallStatus> {
        let n = vrs.len().min(out.len());
        // SAFETY: n value references and room for n values.
        status(unsafe {
            self.binding
                .fmi3GetFloat64(self.ptr, vrs.as_ptr(), n, out.as_mut_ptr(), n)
        })
    }

    /// Int32 variables through fmi3GetInt32, enumerations through fmi3GetInt64.
    fn get_integer(&mut self, vrs: &[(u32, bool)], out: &mut [f64]) -> Result<(), CallStatus> {
        for ((vr, enumeration), o) in vrs.iter().zip(out.iter_mut()) {
            if *enumeration {
                let mut v = 0i64;
                // SAFETY: one value reference and room for one value.
                status(unsafe { self.binding.fmi3GetInt64(self.ptr, vr, 1, &mut v, 1) })?;
                *o = v as f64;
            } else {
                let mut v = 0i32;
                // SAFETY: one value reference and room for one value.
                status(unsafe { self.binding.fmi3GetInt32(self.ptr, vr, 1, &mut v, 1) })?;
                *o = f64::from(v);
            }
        }
        Ok(())
    }

    fn get_boolean(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), CallStatus> {
        let mut values = vec![false; vrs.len()];
        // SAFETY: as many value references as room for values.
        status(unsafe {
            self.binding.fmi3GetBoolean(
                self.ptr,
                vrs.as_ptr(),
                vrs.len(),
                values.as_mut_ptr(),
                values.len(),
            )
        })?;
        out.iter_mut()
            .zip(values)
            .for_each(|(o, v)| *o = f64::from(u8::from(v)));
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), StepError> {
        let (mut event, mut terminate, mut early) = (false, false, false);
        let mut last = t;
        // SAFETY: a live instance; the four outputs point to locals.
        let s = unsafe {
            self.binding.fmi3DoStep(
                self.ptr,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        self.terminate = terminate;
        self.last_successful_time = last;
        match status(s) {
            Ok(()) if terminate => Err(StepError::Status(
                "fmi3OK with terminateSimulation = true (the FMU asks to stop)",
            )),
            Ok(()) => Ok(()),
            Err(CallStatus::Fmi3(Fmi3Error::Discard)) => Err(StepError::Discard),
            Err(CallStatus::Fmi3(Fmi3Error::Error)) => Err(StepError::Status("fmi3Error")),
            Err(_) => Err(StepError::Status("fmi3Fatal")),
        }
    }

    fn discard_detail(&mut self) -> String {
        let reached = format!(
            "; the FMU got to t = {:.6} s (lastSuccessfulTime)",
            self.last_successful_time
        );
        let ends = if self.terminate {
            " and cannot continue (terminateSimulation)"
        } else {
            " and could continue with a smaller step, which pilc does not try"
        };
        reached + ends
    }
}
