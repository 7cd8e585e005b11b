//! An FMI 2.0 co-simulation instance, driven through the `fmi` crate.

use std::path::Path;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, FmuState, InstanceCS};
use fmi::fmi2::{Fmi2Error, Fmi2Res};
use fmi::traits::FmiStatus;

use super::{call_err, Calls, Cs, Logging, StepError};
use crate::plant::model_description::ModelDescription;
use crate::plant::parameters::{Setting, Typed};
use crate::plant::{CallStatus, PlantError, INSTANCE_NAME};

/// FMI 2.0's names of the calls pilc makes.
const CALLS: Calls = Calls {
    set_real: "fmi2SetReal",
    get_real: "fmi2GetReal",
    get_integer: "fmi2GetInteger",
    get_boolean: "fmi2GetBoolean",
    get_state: "fmi2GetFMUstate",
    discard: "fmi2Discard",
};

/// One instance and the FMU state it took, if any.
pub(super) struct Cs2 {
    // Field order: the state belongs to the instance and goes first.
    state: Option<FmuState>,
    inst: InstanceCS,
}

fn st(e: Fmi2Error) -> CallStatus {
    CallStatus::Fmi2(e)
}

/// A new instance of `import` (the FMU `path`), logging as `logging` says.
pub(super) fn instantiate(
    import: &Fmi2Import,
    path: &Path,
    logging: Logging<'_>,
) -> Result<Cs2, PlantError> {
    let new = |logging_on| {
        import
            .instantiate_cs(INSTANCE_NAME, false, logging_on)
            .map_err(|source| PlantError::Instantiate {
                path: path.to_path_buf(),
                source,
            })
    };
    let log_err = |e| call_err("fmi2SetDebugLogging", 0.0, String::new(), st(e));
    let inst = match logging {
        Logging::All => {
            let mut inst = new(true)?;
            // No categories named: every category (FMI 2.0, fmi2SetDebugLogging).
            inst.set_debug_logging(true, &[]).map_err(log_err)?;
            inst
        }
        Logging::Off => new(false)?,
        Logging::Only(names) => {
            let mut inst = new(true)?;
            // Every category off, then the problem categories on.
            inst.set_debug_logging(false, &[]).map_err(log_err)?;
            inst.set_debug_logging(true, names).map_err(log_err)?;
            inst
        }
    };
    Ok(Cs2 { state: None, inst })
}

impl Cs for Cs2 {
    fn calls(&self) -> &'static Calls {
        &CALLS
    }

    fn reset(&mut self) -> bool {
        self.inst.reset().is_ok()
    }

    fn initialise(
        &mut self,
        stop: f64,
        settings: &[Setting],
        _md: &ModelDescription,
    ) -> Result<(), PlantError> {
        let init = |call: &'static str| move |e| call_err(call, 0.0, String::new(), st(e));
        let inst = &mut self.inst;
        inst.setup_experiment(None, 0.0, Some(stop))
            .map_err(init("fmi2SetupExperiment"))?;
        for s in settings {
            let vr = [s.value_reference];
            let (call, result) = match s.value {
                Typed::Real(v) => ("fmi2SetReal", inst.set_real(&vr, &[v])),
                Typed::Integer(v) => ("fmi2SetInteger", inst.set_integer(&vr, &[v])),
                Typed::Boolean(v) => ("fmi2SetBoolean", inst.set_boolean(&vr, &[i32::from(v)])),
            };
            result
                .map_err(|e| call_err(call, 0.0, format!(": {} = {:?}", s.name, s.value), st(e)))?;
        }
        Common::enter_initialization_mode(inst).map_err(init("fmi2EnterInitializationMode"))?;
        inst.exit_initialization_mode()
            .map_err(init("fmi2ExitInitializationMode"))?;
        Ok(())
    }

    fn snapshot(&mut self) -> Result<(), CallStatus> {
        let taken = match self.state.take() {
            Some(s) => self.inst.update_fmu_state(&s).ok().map(|_| s),
            None => self.inst.get_fmu_state(),
        };
        self.state = Some(taken.map_err(st)?);
        Ok(())
    }

    fn restore(&mut self) -> bool {
        match &self.state {
            Some(s) => self.inst.set_fmu_state(s).ok().is_ok(),
            None => false,
        }
    }

    fn forget_snapshot(&mut self) {
        self.state = None;
    }

    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), CallStatus> {
        self.inst.set_real(&[vr], &[value]).map(drop).map_err(st)
    }

    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), CallStatus> {
        self.inst.get_real(vrs, out).map(drop).map_err(st)
    }

    /// Integers and enumerations alike through fmi2GetInteger, in one call.
    fn get_integer(&mut self, vrs: &[(u32, bool)], out: &mut [f64]) -> Result<(), CallStatus> {
        let vrs: Vec<u32> = vrs.iter().map(|(vr, _)| *vr).collect();
        let mut values = vec![0; vrs.len()];
        self.inst.get_integer(&vrs, &mut values).map_err(st)?;
        out.iter_mut()
            .zip(values)
            .for_each(|(o, v)| *o = f64::from(v));
        Ok(())
    }

    fn get_boolean(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), CallStatus> {
        let mut values = vec![0; vrs.len()];
        self.inst.get_boolean(vrs, &mut values).map_err(st)?;
        out.iter_mut()
            .zip(values)
            .for_each(|(o, v)| *o = f64::from(u8::from(v != 0)));
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), StepError> {
        Err(StepError::Status(match self.inst.do_step(t, h, true) {
            Ok(Fmi2Res::OK | Fmi2Res::Warning) => return Ok(()),
            Err(Fmi2Error::Discard) => return Err(StepError::Discard),
            Ok(Fmi2Res::Pending) => "fmi2Pending (asynchronous steps are not supported)",
            Err(Fmi2Error::Error) => "fmi2Error",
            Err(Fmi2Error::Fatal) => "fmi2Fatal",
            Err(Fmi2Error::TypesPlatformMismatch(_)) => "a types-platform mismatch",
        }))
    }

    fn discard_detail(&mut self) -> String {
        let inst = &mut self.inst;
        let reached = match inst.last_successful_time() {
            Ok(last) => format!("; the FMU got to t = {last:.6} s (fmi2LastSuccessfulTime)"),
            Err(e) => format!("; fmi2GetRealStatus(fmi2LastSuccessfulTime) returned {e}"),
        };
        let ends = match inst.terminated() {
            Ok(true) => " and cannot continue (fmi2Terminated)".to_string(),
            Ok(false) => " and could continue with a smaller step, which pilc does not try".into(),
            Err(e) => format!(", fmi2GetBooleanStatus(fmi2Terminated) returned {e}"),
        };
        reached + &ends
    }
}
