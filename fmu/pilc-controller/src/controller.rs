//! The controller bound to the FMI glue: THE variable table and the model adapter.
//!
//! At each communication point t_k the master sets the inputs r, r_dot, r_ddot (the reference
//! and its derivatives) and x (the measured position); the outputs are then
//!
//! ```text
//! e = r - x,   u = C(z) e,   f = theta_1 r_ddot + theta_2 r_dot + theta_3 b_rf,   i = u + f
//! ```
//!
//! computed from the inputs of that point (direct feedthrough, declared in ModelStructure) and
//! the state of the samples before. fmi2DoStep(t_k, Ts) commits sample k: C(z) and b_rf take it
//! into their state. This is `pilc`'s closed loop, sample for sample.

use fmu_export::model::vars::Causality::{Input, Output, Parameter};
use fmu_export::model::vars::Variability::{Continuous, Fixed};
use fmu_export::model::vars::*;
use fmu_export::model::{InstantiateError, Model};

use crate::brf::BrfState;

/// Model identifier: name of the library in `binaries/<platform>/` and of the .fmu.
pub const MODEL_IDENTIFIER: &str = "PilcController";

/// Why the controller rejects a parameter, a step or a snapshot.
#[derive(Debug, thiserror::Error)]
pub enum ControllerError {
    /// A parameter that must be positive.
    #[error("{what} must be > 0, got {value}")]
    NotPositive {
        /// The parameter.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A negative `rest_speed`.
    #[error("rest_speed must be >= 0, got {0}")]
    NegativeRestSpeed(f64),
    /// A communication step other than `ts`.
    #[error("communication step {h} s: C(z) is discrete at ts = {ts} s, every step must be ts")]
    StepLength {
        /// The step.
        h: f64,
        /// The sample time.
        ts: f64,
    },
    /// A snapshot flag that is neither 0 nor 1.
    #[error("invalid flag {0}")]
    Flag(f64),
    /// A snapshot direction that is not -1, 0 or 1.
    #[error("invalid direction {0}")]
    Direction(f64),
}

/// The parameters, in the order of the variable table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// [J/(R K_T), D/(R K_T), T_c/K_T] [A s^2/m, A s/m, A].
    pub theta: [f64; 3],
    /// Slope width of b_rf \[m\].
    pub x_mu: f64,
    /// |r_dot| at or below this is rest for b_rf [m/s].
    pub rest_speed: f64,
    /// Sample time of C(z): the communication step \[s\].
    pub ts: f64,
    /// C(z) = (b0 z^2 + b1 z + b2) / (z^2 + a1 z + a2) [A/m].
    pub b: [f64; 3],
    /// C(z)'s denominator a1, a2.
    pub a: [f64; 2],
}

impl Default for Params {
    /// The generic FMU's values: no feedforward and no feedback until a session's are set
    /// (`pilc export --fmu` writes them as start values).
    fn default() -> Self {
        Self {
            theta: [0.0; 3],
            x_mu: 5e-6,
            rest_speed: 0.0,
            ts: 1e-3,
            b: [0.0; 3],
            a: [0.0; 2],
        }
    }
}

/// The inputs of the current communication point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inputs {
    /// Position reference \[m\].
    pub r: f64,
    /// Its first derivative [m/s].
    pub r_dot: f64,
    /// Its second derivative [m/s^2].
    pub r_ddot: f64,
    /// Measured position \[m\].
    pub x: f64,
}

/// Model data of one FMU instance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Controller {
    /// The parameters.
    pub params: Params,
    /// The inputs of this point.
    pub inputs: Inputs,
    /// Direct form II transposed state of C(z).
    pub s: [f64; 2],
    /// b_rf's state.
    pub brf: BrfState,
}

impl Controller {
    /// The tracking error e = r - x at this point.
    pub fn e(&self) -> f64 {
        self.inputs.r - self.inputs.x
    }

    /// u = C(z) e at this point (DF2T output; the state moves in `do_step`).
    pub fn u(&self) -> f64 {
        self.params.b[0] * self.e() + self.s[0]
    }

    /// b_rf at this point and the state after it.
    fn brf_now(&self) -> (f64, BrfState) {
        let p = &self.params;
        self.brf
            .at(self.inputs.r, self.inputs.r_dot, p.x_mu, p.rest_speed)
    }

    /// The feedforward f = theta_1 r_ddot + theta_2 r_dot + theta_3 b_rf at this point.
    pub fn f(&self) -> f64 {
        let th = &self.params.theta;
        let i = &self.inputs;
        i.r_ddot * th[0] + i.r_dot * th[1] + self.brf_now().0 * th[2]
    }

    /// The current command i = u + f at this point.
    pub fn i(&self) -> f64 {
        self.u() + self.f()
    }

    fn set_param(
        &mut self,
        change: impl FnOnce(&mut Params),
        check: Check,
    ) -> Result<(), ControllerError> {
        let mut p = self.params;
        change(&mut p);
        check(&p)?;
        self.params = p;
        Ok(())
    }
}

type Check = fn(&Params) -> Result<(), ControllerError>;

fn any(_: &Params) -> Result<(), ControllerError> {
    Ok(())
}

fn positive(value: f64, what: &'static str) -> Result<(), ControllerError> {
    if value > 0.0 {
        Ok(())
    } else {
        Err(ControllerError::NotPositive { what, value })
    }
}

fn check_x_mu(p: &Params) -> Result<(), ControllerError> {
    positive(p.x_mu, "x_mu")
}

fn check_ts(p: &Params) -> Result<(), ControllerError> {
    positive(p.ts, "ts")
}

fn check_rest(p: &Params) -> Result<(), ControllerError> {
    if p.rest_speed >= 0.0 {
        Ok(())
    } else {
        Err(ControllerError::NegativeRestSpeed(p.rest_speed))
    }
}

const NO_DEPS: &[u32] = &[];

macro_rules! param {
    ($name:literal, $vr:literal, $unit:expr, $field:ident $([$k:literal])?, $check:expr, $desc:literal) => {
        Variable {
            name: $name,
            vr: $vr,
            description: $desc,
            causality: Parameter,
            variability: Fixed,
            initial: Some(Initial::Exact),
            kind: Kind::Real {
                unit: $unit,
                display_unit: None,
                min: None,
                max: None,
                get: |c| c.params.$field $([$k])?,
                set: Some(|c, v| c.set_param(|p| p.$field $([$k])? = v, $check)),
            },
            depends_on: NO_DEPS,
        }
    };
}

macro_rules! input {
    ($name:literal, $vr:literal, $unit:literal, $field:ident, $desc:literal) => {
        Variable {
            name: $name,
            vr: $vr,
            description: $desc,
            causality: Input,
            variability: Continuous,
            initial: None,
            kind: Kind::Real {
                unit: Some($unit),
                display_unit: None,
                min: None,
                max: None,
                get: |c| c.inputs.$field,
                set: Some(|c, v| {
                    c.inputs.$field = v;
                    Ok(())
                }),
            },
            depends_on: NO_DEPS,
        }
    };
}

macro_rules! output {
    ($name:literal, $vr:literal, $unit:literal, $get:expr, $deps:expr, $desc:literal) => {
        Variable {
            name: $name,
            vr: $vr,
            description: $desc,
            causality: Output,
            variability: Continuous,
            initial: Some(Initial::Calculated),
            kind: Kind::Real {
                unit: Some($unit),
                display_unit: None,
                min: None,
                max: None,
                get: $get,
                set: None,
            },
            depends_on: $deps,
        }
    };
}

/// THE variable table (value reference = position). Start values are those of a fresh
/// [`Controller`] (the generic FMU's) or, in an exported FMU, its modelDescription.xml's.
pub static VARIABLES: [Variable<Controller>; 18] = [
    input!("r", 0, "m", r, "Position reference r[k]"),
    input!("r_dot", 1, "m/s", r_dot, "Its first derivative r_dot[k]"),
    input!("r_ddot", 2, "m/s2", r_ddot, "Its second derivative r_ddot[k]"),
    input!("x", 3, "m", x, "Measured position x[k]"),
    output!(
        "i",
        4,
        "A",
        |c| c.i(),
        &[0, 1, 2, 3],
        "Current command i = C(z)(r - x) + f, from this point's inputs"
    ),
    output!(
        "f",
        5,
        "A",
        |c| c.f(),
        &[0, 1, 2],
        "Feedforward f = theta_1 r_ddot + theta_2 r_dot + theta_3 b_rf"
    ),
    output!("e", 6, "m", |c| c.e(), &[0, 3], "Tracking error e = r - x"),
    param!(
        "theta_1",
        7,
        Some("A.s2/m"),
        theta[0],
        any,
        "Learned J/(R K_T): the inertia's share of the feedforward"
    ),
    param!(
        "theta_2",
        8,
        Some("A.s/m"),
        theta[1],
        any,
        "Learned D/(R K_T): the viscosity's share"
    ),
    param!(
        "theta_3",
        9,
        Some("A"),
        theta[2],
        any,
        "Learned T_c/K_T: the rolling friction's share (0 for conventional P-ILC)"
    ),
    param!(
        "x_mu",
        10,
        Some("m"),
        x_mu,
        check_x_mu,
        "Slope width of the friction basis function b_rf (> 0)"
    ),
    param!(
        "rest_speed",
        11,
        Some("m/s"),
        rest_speed,
        check_rest,
        "|r_dot| at or below this is rest for b_rf (>= 0); pilc's rule: 1e-12 times the motion's peak |r_dot|"
    ),
    param!(
        "ts",
        12,
        Some("s"),
        ts,
        check_ts,
        "Sample time of C(z): every communication step must be this long (> 0)"
    ),
    param!(
        "pid_b0",
        13,
        Some("A/m"),
        b[0],
        any,
        "C(z) = (b0 z^2 + b1 z + b2) / (z^2 + a1 z + a2): b0"
    ),
    param!("pid_b1", 14, Some("A/m"), b[1], any, "C(z): b1"),
    param!("pid_b2", 15, Some("A/m"), b[2], any, "C(z): b2"),
    param!("pid_a1", 16, None, a[0], any, "C(z): a1"),
    param!("pid_a2", 17, None, a[1], any, "C(z): a2"),
];

const fn base(kg: i32, m: i32, s: i32, a: i32) -> BaseUnit {
    BaseUnit {
        kg,
        m,
        s,
        a,
        ..BaseUnit::SI
    }
}

/// The units of the table.
pub static UNITS: [UnitDef; 8] = [
    UnitDef {
        name: "A",
        base: base(0, 0, 0, 1),
        display: &[],
    },
    UnitDef {
        name: "m",
        base: base(0, 1, 0, 0),
        display: &[],
    },
    UnitDef {
        name: "m/s",
        base: base(0, 1, -1, 0),
        display: &[],
    },
    UnitDef {
        name: "m/s2",
        base: base(0, 1, -2, 0),
        display: &[],
    },
    UnitDef {
        name: "s",
        base: base(0, 0, 1, 0),
        display: &[],
    },
    UnitDef {
        name: "A/m",
        base: base(0, -1, 0, 1),
        display: &[],
    },
    UnitDef {
        name: "A.s/m",
        base: base(0, -1, 1, 1),
        display: &[],
    },
    UnitDef {
        name: "A.s2/m",
        base: base(0, -1, 2, 1),
        display: &[],
    },
];

/// Relative slack on the communication step against `ts`.
const STEP_REL_TOL: f64 = 1e-9;

impl Model for Controller {
    const MODEL_IDENTIFIER: &'static str = MODEL_IDENTIFIER;
    const GUID: &'static str = crate::GUID;
    const INFO: ModelInfo = ModelInfo {
        model_name: MODEL_IDENTIFIER,
        description: "Feedback controller C(z) and learned P-ILC feedforward of a ball-screw \
                      axis: i = C(z)(r - x) + theta_1 r_ddot + theta_2 r_dot + theta_3 b_rf",
        author: "ballscrew project",
        version: env!("CARGO_PKG_VERSION"),
        generation_tool: concat!("pilc-controller ", env!("CARGO_PKG_VERSION"), " (Rust)"),
        units: &UNITS,
        enums: &[],
        experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 3.0,
            step_size: 1e-3,
        },
    };
    const SNAPSHOT_LEN: usize = 22;
    type Snapshot = Controller;
    type Error = ControllerError;

    fn new() -> Self {
        Controller {
            params: Params::default(),
            inputs: Inputs::default(),
            s: [0.0; 2],
            brf: BrfState::default(),
        }
    }

    fn variables() -> &'static [Variable<Self>] {
        &VARIABLES
    }

    /// The start values are those of the FMU's modelDescription.xml (a session's, written by
    /// `pilc export --fmu`), whatever the master sets.
    fn instantiate(
        guid: &str,
        resources: Option<&std::path::Path>,
    ) -> Result<Self, InstantiateError> {
        fmu_export::fmi2::starts::model_from_description::<Self>(guid, resources)
            .map_err(|e| InstantiateError::Model(Box::new(e)))
    }

    fn exit_initialization(&mut self) -> Result<(), ControllerError> {
        let p = &self.params;
        check_x_mu(p)?;
        check_ts(p)?;
        check_rest(p)
    }

    fn do_step(&mut self, h: f64) -> Result<(), ControllerError> {
        let ts = self.params.ts;
        if (h - ts).abs() > STEP_REL_TOL * ts {
            return Err(ControllerError::StepLength { h, ts });
        }
        let (e, u) = (self.e(), self.u());
        let (b, a) = (self.params.b, self.params.a);
        self.s = [self.s[1] + b[1] * e - a[0] * u, b[2] * e - a[1] * u];
        self.brf = self.brf_now().1;
        Ok(())
    }

    fn snapshot(&self) -> Controller {
        *self
    }

    fn restore(&mut self, s: &Controller) -> Result<(), ControllerError> {
        *self = *s;
        Ok(())
    }

    fn snapshot_to_f64(c: &Controller, out: &mut [f64]) {
        let p = &c.params;
        let b = &c.brf;
        out[..22].copy_from_slice(&[
            p.theta[0],
            p.theta[1],
            p.theta[2],
            p.x_mu,
            p.rest_speed,
            p.ts,
            p.b[0],
            p.b[1],
            p.b[2],
            p.a[0],
            p.a[1],
            c.inputs.r,
            c.inputs.r_dot,
            c.inputs.r_ddot,
            c.inputs.x,
            c.s[0],
            c.s[1],
            b.origin,
            b.r_prev,
            b.direction,
            f64::from(u8::from(b.reversed)),
            f64::from(u8::from(b.started)),
        ]);
    }

    fn snapshot_from_f64(v: &[f64]) -> Result<Controller, ControllerError> {
        let flag = |x: f64| match x {
            0.0 => Ok(false),
            1.0 => Ok(true),
            _ => Err(ControllerError::Flag(x)),
        };
        if ![-1.0, 0.0, 1.0].contains(&v[19]) {
            return Err(ControllerError::Direction(v[19]));
        }
        let params = Params {
            theta: [v[0], v[1], v[2]],
            x_mu: v[3],
            rest_speed: v[4],
            ts: v[5],
            b: [v[6], v[7], v[8]],
            a: [v[9], v[10]],
        };
        check_x_mu(&params)?;
        check_ts(&params)?;
        check_rest(&params)?;
        Ok(Controller {
            params,
            inputs: Inputs {
                r: v[11],
                r_dot: v[12],
                r_ddot: v[13],
                x: v[14],
            },
            s: [v[15], v[16]],
            brf: BrfState {
                origin: v[17],
                r_prev: v[18],
                direction: v[19],
                reversed: flag(v[20])?,
                started: flag(v[21])?,
            },
        })
    }
}

/// documentation/index.html.
pub fn index_html() -> String {
    let model = r#"<h2>Equations</h2>
<pre>
at each communication point t_k = k ts, from this point's inputs:
  e = r - x
  u = b0 e + s0                                  (C(z), direct form II transposed)
  f = theta_1 r_ddot + theta_2 r_dot + theta_3 b_rf
  i = u + f
fmi2DoStep(t_k, ts) then commits sample k:
  s0 = s1 + b1 e - a1 u,   s1 = b2 e - a2 u,   b_rf's state moves on
</pre>
<p>b_rf (eq. 18 of the paper) = s min(2 x_r / x_mu - 1, 1), with s the sign of r_dot (0 where
|r_dot| &lt;= rest_speed) and x_r the travel since the last reversal (before the first:
x_mu/2 + |r - r(0)|). The outputs depend directly on the inputs (ModelStructure); a master
that runs the stage and this controller in Gauss-Seidel order (stage outputs x at t_k, the
controller's i at t_k, then both step) closes pilc's loop exactly. Every communication step must
be <code>ts</code>.</p>
<p>The generic FMU has no feedforward and no feedback (all zero); <code>pilc export DIR --fmu
OUT.fmu</code> writes a session's controller and learned theta as start values, with a GUID of
their own, and the library takes its start values from that modelDescription.xml at
fmi2Instantiate.</p>"#;
    fmu_export::doc::index_html::<Controller>(model, false)
}
