//! What the fuzzer expects of the glue (`fmu/export/src/fmi2/api.rs`, `instance.rs`, `state.rs`),
//! written down independently: the state each call is allowed in, the transitions, and the
//! argument checks whose outcome is certain. Where the outcome depends on the model (a step
//! that diverges), the expectation is [`Expect::OkOrError`].

use ballscrew_model::{FrictionModel, Params};

/// The co-simulation states of the glue. The codes are those `state.rs` serializes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fsm {
    Instantiated = 1,
    Initialization = 2,
    StepComplete = 4,
    Terminated = 8,
    Error = 16,
    /// After an fmi2Discard of fmi2DoStep ("slaveStepFailed").
    StepFailed = 32,
}

impl Fsm {
    pub fn from_code(code: f64) -> Option<Fsm> {
        [
            Fsm::Instantiated,
            Fsm::Initialization,
            Fsm::StepComplete,
            Fsm::Terminated,
            Fsm::Error,
            Fsm::StepFailed,
        ]
        .into_iter()
        .find(|s| *s as u8 as f64 == code)
    }
}

/// Groups of functions that share a set of allowed states (api.rs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Func {
    /// fmi2SetDebugLogging, fmi2Reset, the FMU-state functions, the unsupported functions.
    Any,
    /// fmi2SetupExperiment, fmi2EnterInitializationMode.
    Setup,
    Exit,
    Terminate,
    Get,
    Set,
    DoStep,
    /// fmi2GetStatus, fmi2GetRealStatus, fmi2GetBooleanStatus.
    Status,
}

impl Func {
    pub fn allowed(self, fsm: Fsm) -> bool {
        use Fsm::*;
        match self {
            Func::Any => true,
            Func::Setup => fsm == Instantiated,
            Func::Exit => fsm == Initialization,
            Func::DoStep => fsm == StepComplete,
            Func::Terminate => matches!(fsm, StepComplete | StepFailed),
            Func::Get => fsm != Instantiated,
            Func::Set => matches!(fsm, Instantiated | Initialization | StepComplete),
            Func::Status => matches!(fsm, StepComplete | StepFailed | Terminated | Error),
        }
    }
}

/// The expected status of one call.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Expect {
    Ok,
    Error,
    /// fmi2Discard (status the slave cannot give).
    Discard,
    OkOrError,
    /// fmi2DoStep with good arguments: the model may complete the step, discard it, or fail.
    Step,
}

impl Expect {
    pub fn admits(self, status: i32) -> bool {
        match self {
            Expect::Ok => status == 0,
            Expect::Error => status == 3,
            Expect::Discard => status == 2,
            Expect::OkOrError => status == 0 || status == 3,
            Expect::Step => matches!(status, 0 | 2 | 3),
        }
    }
    pub fn ok_if(ok: bool) -> Self {
        if ok {
            Expect::Ok
        } else {
            Expect::Error
        }
    }
}

/// Type of a variable as modelDescription.xml declares it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ty {
    Real,
    /// Integer or Enumeration (both through fmi2Get/SetInteger).
    Integer,
    Boolean,
    String,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    Input,
    Output,
    /// A parameter that may only be set before initialization ends (variability fixed).
    FixedParameter,
    /// Anything else (never set by this FMU's masters).
    Other,
}

#[derive(Clone, Debug)]
pub struct Var {
    pub name: String,
    pub vr: u32,
    pub ty: Ty,
    pub role: Role,
}

/// What the harness knows of one instance.
#[derive(Clone, Debug)]
pub struct Shadow {
    pub fsm: Fsm,
    /// End of the last step (`fmi2GetRealStatus(fmi2LastSuccessfulTime)`).
    pub time: f64,
    pub stop: Option<f64>,
    /// fmi2GetBooleanStatus(fmi2Terminated), where known (unknown after an fmi2Discard).
    pub terminate: Option<bool>,
    /// Value of each variable (table order) where known: set inputs and parameters, and outputs
    /// read since the last change of the plant. Integers as f64.
    pub values: Vec<Option<f64>>,
}

impl Shadow {
    /// Right after fmi2Instantiate or fmi2Reset: every variable at its fresh value.
    pub fn fresh(fresh_values: &[f64]) -> Self {
        Shadow {
            fsm: Fsm::Instantiated,
            time: 0.0,
            stop: None,
            terminate: Some(false),
            values: fresh_values.iter().map(|&v| Some(v)).collect(),
        }
    }

    /// Forgets the outputs (after the plant changed).
    pub fn forget_outputs(&mut self, vars: &[Var]) {
        for (v, var) in self.values.iter_mut().zip(vars) {
            if var.role == Role::Output {
                *v = None;
            }
        }
    }

    /// The parameters, if every one is known.
    pub fn params(&self, vars: &[Var]) -> Option<Params> {
        let mut p = Params::default();
        for (v, var) in self.values.iter().zip(vars) {
            if var.role == Role::FixedParameter {
                set_param(&mut p, &var.name, (*v)?)?;
            }
        }
        Some(p)
    }
}

/// Writes parameter `name` of `p`; None for an unknown name or friction index.
pub fn set_param(p: &mut Params, name: &str, v: f64) -> Option<()> {
    match name {
        "friction_model" => {
            p.friction = Some(v)
                .filter(|v| v.fract() == 0.0 && v.abs() < 1e3)
                .and_then(|v| FrictionModel::from_index(v as i64))?
        }
        "noise_seed" => {
            p.noise_seed = Some(v)
                .filter(|v| v.fract() == 0.0 && (0.0..=f64::from(i32::MAX)).contains(v))
                .map(|v| v as i32)?
        }
        _ => *p.real_mut(name)? = v,
    }
    Some(())
}

/// fmi2DoStep's argument checks (api.rs): `t` continues the last step within 1e-9 relative or
/// 1e-12 s, `h` is positive and finite, the step ends within the stop time (same slack).
pub fn step_arguments_valid(s: &Shadow, t: f64, h: f64) -> bool {
    let slack = |x: f64| (1e-9 * x.abs()).max(1e-12);
    t.is_finite()
        && h > 0.0
        && h.is_finite()
        && (t - s.time).abs() <= slack(s.time)
        && s.stop.is_none_or(|stop| t + h <= stop + slack(stop))
}

/// Whether fmi2SetupExperiment accepts these times.
pub fn setup_valid(start: f64, stop: Option<f64>) -> bool {
    start.is_finite() && stop.is_none_or(|s| s.is_finite() && s >= start)
}
