//! The ball-screw stage bound to the FMI glue: THE variable table and the model adapter.
//!
//! The table below is the single source of the value references, of get/set dispatch, of
//! modelDescription.xml ([`fmu_export::fmi2::xml::model_description`],
//! [`fmu_export::fmi3::xml::model_description`]) and of documentation/index.html.

use crate::error::StageError;
use ballscrew_model::{FrictionModel, Params, Plant, State, STATE_LEN};
use fmu_export::model::vars::Causality::{Input, Output, Parameter};
use fmu_export::model::vars::Variability::{Continuous, Discrete, Fixed};
use fmu_export::model::vars::*;
use fmu_export::model::Model;

/// Model identifier: name of the library in `binaries/<platform>/` and of the .fmu.
pub const MODEL_IDENTIFIER: &str = "BallScrewStage";

/// Model data of one FMU instance.
pub struct Stage {
    params: Params,
    i: f64,
    t_ext: f64,
    plant: Plant,
}

/// A complete copy of a [`Stage`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StageSnapshot {
    /// The parameters.
    pub params: Params,
    /// The motor current input.
    pub i: f64,
    /// The external load torque input.
    pub t_ext: f64,
    /// The noise stream input.
    pub noise_stream: u64,
    /// The plant state.
    pub state: State,
}

impl Stage {
    /// Changes one parameter; rejected (nothing changed) unless each value stays valid. Only
    /// called before initialization ends, when the plant is at its initial state. J_m against
    /// J and f_res is checked when initialization ends (any order of setting must work); until
    /// the set is consistent the plant keeps its last valid parameters.
    fn set_param(&mut self, change: impl FnOnce(&mut Params)) -> Result<(), StageError> {
        let mut params = self.params;
        change(&mut params);
        params.validate_each().map_err(StageError::Param)?;
        if let Ok(mut plant) = Plant::new(params) {
            plant.set_noise_stream(self.plant.noise_stream());
            self.plant = plant;
        }
        self.params = params;
        Ok(())
    }
}

const NO_DEPS: &[u32] = &[];

/// The model's unit of parameter `name`; a parameter without one does not compile.
const fn unit_of(name: &str) -> &'static str {
    match ballscrew_model::real_unit(name) {
        Some(unit) => unit,
        None => panic!("the model crate gives this parameter no unit"),
    }
}

macro_rules! param {
    ($name:literal, $vr:literal, $field:ident, $display:expr, $desc:literal) => {
        Variable {
            name: $name,
            vr: $vr,
            description: $desc,
            causality: Parameter,
            variability: Fixed,
            initial: Some(Initial::Exact),
            kind: Kind::Real {
                unit: Some(unit_of($name)),
                display_unit: $display,
                min: Some(0.0),
                max: None,
                get: |s| s.params.$field,
                set: Some(|s, v| s.set_param(|p| p.$field = v)),
            },
            depends_on: NO_DEPS,
        }
    };
}

macro_rules! output {
    ($name:literal, $vr:literal, $unit:literal, $display:expr, $get:expr, $desc:literal) => {
        Variable {
            name: $name,
            vr: $vr,
            description: $desc,
            causality: Output,
            variability: Continuous,
            initial: Some(Initial::Calculated),
            kind: Kind::Real {
                unit: Some($unit),
                display_unit: $display,
                min: None,
                max: None,
                get: $get,
                set: None,
            },
            depends_on: NO_DEPS, // no direct feedthrough: outputs are functions of the state
        }
    };
}

/// A Real parameter without unit (a ratio).
macro_rules! ratio {
    ($name:literal, $vr:literal, $field:ident, $desc:literal) => {
        Variable {
            name: $name,
            vr: $vr,
            description: $desc,
            causality: Parameter,
            variability: Fixed,
            initial: Some(Initial::Exact),
            kind: Kind::Real {
                unit: None,
                display_unit: None,
                min: Some(0.0),
                max: None,
                get: |s| s.params.$field,
                set: Some(|s, v| s.set_param(|p| p.$field = v)),
            },
            depends_on: NO_DEPS,
        }
    };
}

/// THE variable table (value reference = position). Start values are those of a fresh
/// [`Stage`], i.e. `Params::default()` (every experiment-like effect off) and zero inputs.
pub static VARIABLES: [Variable<Stage>; 23] = [
    Variable {
        name: "i",
        vr: 0,
        description: "Motor current, held constant over each communication step",
        causality: Input,
        variability: Continuous,
        initial: None,
        kind: Kind::Real {
            unit: Some("A"),
            display_unit: None,
            min: None,
            max: None,
            get: |s| s.i,
            set: Some(|s, v| {
                s.i = v;
                Ok(())
            }),
        },
        depends_on: NO_DEPS,
    },
    Variable {
        name: "T_ext",
        vr: 1,
        description: "External load torque on the screw (on the table side of a flexible drive train), held over each step",
        causality: Input,
        variability: Continuous,
        initial: None,
        kind: Kind::Real {
            unit: Some("N.m"),
            display_unit: None,
            min: None,
            max: None,
            get: |s| s.t_ext,
            set: Some(|s, v| {
                s.t_ext = v;
                Ok(())
            }),
        },
        depends_on: NO_DEPS,
    },
    output!(
        "x",
        2,
        "m",
        Some("mm"),
        |s| s.plant.x(),
        "Stage position x = R*th as the encoder reads it (a multiple of q_enc when q_enc > 0)"
    ),
    output!(
        "v",
        3,
        "m/s",
        Some("mm/s"),
        |s| s.plant.v(),
        "Stage speed v = R*w (table side)"
    ),
    output!(
        "T_f",
        4,
        "N.m",
        None,
        |s| s.plant.friction_torque(),
        "Rolling-friction torque"
    ),
    param!(
        "J",
        5,
        j,
        None,
        "Inertia of motor, screw and table (> 0)"
    ),
    param!(
        "D",
        6,
        d,
        None,
        "Viscous friction coefficient (>= 0)"
    ),
    param!("K_T", 7, k_t, None, "Motor torque constant (> 0)"),
    param!(
        "R",
        8,
        r,
        Some("mm/rad"),
        "Screw lead per radian (> 0)"
    ),
    param!(
        "T_c",
        9,
        t_c,
        None,
        "Coulomb friction torque (>= 0; 0: no friction whatever the law)"
    ),
    param!(
        "x_region",
        10,
        x_region,
        Some("um"),
        "Dahl: stage travel after a reversal to within 5 % of +-T_c (> 0)"
    ),
    param!(
        "x_mu",
        11,
        x_mu,
        Some("um"),
        "approx: slope width of the elasto-plastic element (> 0)"
    ),
    param!(
        "max_substep",
        12,
        max_substep,
        Some("ms"),
        "Largest internal integration step (> 0)"
    ),
    Variable {
        name: "friction_model",
        vr: 13,
        description: "Rolling-friction law",
        causality: Parameter,
        variability: Fixed,
        initial: Some(Initial::Exact),
        kind: Kind::Switch {
            declared_type: "FrictionModel",
            get: |s| s.params.friction as i32,
            set: Some(|s, v| {
                let model = FrictionModel::from_index(i64::from(v))
                    .ok_or(StageError::FrictionModel(v))?;
                s.set_param(|p| p.friction = model)
            }),
        },
        depends_on: NO_DEPS,
    },
    param!(
        "J_m",
        14,
        j_m,
        None,
        "Motor-side inertia of the two-inertia drive train (0 < J_m < J when f_res > 0; the table side is J - J_m)"
    ),
    param!(
        "f_res",
        15,
        f_res,
        None,
        "Drive-train resonance frequency (>= 0; 0: rigid drive train)"
    ),
    ratio!(
        "zeta_res",
        16,
        zeta_res,
        "Damping ratio of the drive-train resonance (>= 0)"
    ),
    param!(
        "q_enc",
        17,
        q_enc,
        Some("um"),
        "Encoder quantum of the output x (>= 0; 0: no quantisation)"
    ),
    param!(
        "noise_std",
        18,
        noise_std,
        None,
        "Standard deviation of the white current noise, one sample per communication step (>= 0; 0: none)"
    ),
    Variable {
        name: "noise_seed",
        vr: 19,
        description: "Seed of the current noise: a whole number in [0, 2147483647] (a Real, \
                      since the FMI layer of this FMU has no plain Integer variables)",
        causality: Parameter,
        variability: Fixed,
        initial: Some(Initial::Exact),
        kind: Kind::Real {
            unit: None,
            display_unit: None,
            min: Some(0.0),
            max: Some(i32::MAX as f64),
            get: |s| f64::from(s.params.noise_seed),
            set: Some(|s, v| {
                let seed = seed_of(v)?;
                s.set_param(|p| p.noise_seed = seed)
            }),
        },
        depends_on: NO_DEPS,
    },
    ratio!(
        "ripple_amplitude",
        20,
        ripple_amplitude,
        "Relative amplitude a of the Coulomb ripple T_f (1 + a sin(2 pi x / ripple_wavelength)) (0 <= a < 1; 0: none)"
    ),
    param!(
        "ripple_wavelength",
        21,
        ripple_wavelength,
        Some("mm"),
        "Wavelength of the Coulomb ripple (> 0)"
    ),
    Variable {
        name: "noise_stream",
        vr: 22,
        description: "Which of the seed's independent noise sequences the current noise is drawn \
                      from: a whole number in [0, 2^53] (0 by default). A master that restarts \
                      the stage for every trial sets it per trial (pilc: the trial number - 1)",
        causality: Input,
        variability: Discrete,
        initial: None,
        kind: Kind::Real {
            unit: None,
            display_unit: None,
            min: Some(0.0),
            max: Some(MAX_STREAM),
            get: |s| s.plant.noise_stream() as f64,
            set: Some(|s, v| {
                let stream = stream_of(v)?;
                s.plant.set_noise_stream(stream);
                Ok(())
            }),
        },
        depends_on: NO_DEPS,
    },
];

/// The stream a Real `noise_stream` holds: a whole number in [0, 2^53] (exact as a double).
fn stream_of(v: f64) -> Result<u64, StageError> {
    if v.fract() == 0.0 && (0.0..=MAX_STREAM).contains(&v) {
        Ok(v as u64)
    } else {
        Err(StageError::NoiseStream(v))
    }
}

/// Largest `noise_stream`: doubles hold every integer up to 2^53.
const MAX_STREAM: f64 = 9007199254740992.0;

/// The seed a Real `noise_seed` holds: a whole number in [0, i32::MAX].
fn seed_of(v: f64) -> Result<i32, StageError> {
    if v.fract() == 0.0 && (0.0..=f64::from(i32::MAX)).contains(&v) {
        Ok(v as i32)
    } else {
        Err(StageError::NoiseSeed(v))
    }
}

const fn base(kg: i32, m: i32, s: i32, a: i32, rad: i32) -> BaseUnit {
    BaseUnit {
        kg,
        m,
        s,
        a,
        rad,
        ..BaseUnit::SI
    }
}

const fn du(name: &'static str, factor: f64) -> DisplayUnit {
    DisplayUnit { name, factor }
}

/// The units of the table.
pub static UNITS: [UnitDef; 10] = [
    UnitDef {
        name: "A",
        base: base(0, 0, 0, 1, 0),
        display: &[],
    },
    UnitDef {
        name: "N.m",
        base: base(1, 2, -2, 0, 0),
        display: &[],
    },
    UnitDef {
        name: "m",
        base: base(0, 1, 0, 0, 0),
        display: &[du("mm", 1e3), du("um", 1e6)],
    },
    UnitDef {
        name: "m/s",
        base: base(0, 1, -1, 0, 0),
        display: &[du("mm/s", 1e3)],
    },
    UnitDef {
        name: "kg.m2",
        base: base(1, 2, 0, 0, 0),
        display: &[],
    },
    UnitDef {
        name: "N.m.s/rad",
        base: base(1, 2, -1, 0, -1),
        display: &[],
    },
    UnitDef {
        name: "N.m/A",
        base: base(1, 2, -2, -1, 0),
        display: &[],
    },
    UnitDef {
        name: "m/rad",
        base: base(0, 1, 0, 0, -1),
        display: &[du("mm/rad", 1e3)],
    },
    UnitDef {
        name: "s",
        base: base(0, 0, 1, 0, 0),
        display: &[du("ms", 1e3)],
    },
    UnitDef {
        name: "Hz",
        base: base(0, 0, -1, 0, 0),
        display: &[],
    },
];

/// The enumeration type of `friction_model`.
pub static FRICTION_TYPE: [EnumType; 1] = [EnumType {
    name: "FrictionModel",
    description: "Rolling-friction law of the plant",
    items: &[
        EnumItem {
            name: "none",
            value: 0,
            description: "No friction",
        },
        EnumItem {
            name: "dahl",
            value: 1,
            description: "Dahl model in the screw angle, exponent 1 (default truth)",
        },
        EnumItem {
            name: "approx",
            value: 2,
            description: "Elasto-plastic element equal to the paper's approximation (17)",
        },
    ],
}];

/// Values of a snapshot before the plant state: the parameters, `i`, `T_ext` and
/// `noise_stream`.
const PARAMS_LEN: usize = 20;

impl Model for Stage {
    const MODEL_IDENTIFIER: &'static str = MODEL_IDENTIFIER;
    const GUID: &'static str = crate::GUID;
    const INFO: ModelInfo = ModelInfo {
        model_name: MODEL_IDENTIFIER,
        description: "Ball-screw-driven positioning stage with rolling friction (J dw/dt = \
                      K_T i - D w - T_f - T_ext, x = R th), with optional experiment-like \
                      effects: two-inertia drive train, encoder quantisation, current noise, \
                      Coulomb ripple",
        author: "ballscrew project",
        version: env!("CARGO_PKG_VERSION"),
        generation_tool: concat!("ballscrew-stage ", env!("CARGO_PKG_VERSION"), " (Rust)"),
        units: &UNITS,
        enums: &FRICTION_TYPE,
        experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 3.0,
            step_size: 1e-3,
        },
    };
    const SNAPSHOT_LEN: usize = PARAMS_LEN + STATE_LEN;
    type Snapshot = StageSnapshot;
    type Error = StageError;

    fn new() -> Self {
        let params = Params::default();
        let plant = Plant::new(params).expect("the default parameters are valid");
        Stage {
            params,
            i: 0.0,
            t_ext: 0.0,
            plant,
        }
    }

    fn variables() -> &'static [Variable<Self>] {
        &VARIABLES
    }

    fn exit_initialization(&mut self) -> Result<(), StageError> {
        self.params.validate().map_err(StageError::Params)?;
        let stream = self.plant.noise_stream();
        self.plant = Plant::new(self.params).map_err(StageError::Plant)?;
        self.plant.set_noise_stream(stream);
        Ok(())
    }

    #[inline]
    fn do_step(&mut self, h: f64) -> Result<(), StageError> {
        self.plant
            .advance(self.i, self.t_ext, h)
            .map_err(StageError::Step)
    }

    fn snapshot(&self) -> StageSnapshot {
        StageSnapshot {
            params: self.params,
            i: self.i,
            t_ext: self.t_ext,
            noise_stream: self.plant.noise_stream(),
            state: *self.plant.state(),
        }
    }

    fn restore(&mut self, s: &StageSnapshot) -> Result<(), StageError> {
        let mut plant = Plant::new(s.params).map_err(StageError::Plant)?;
        plant.set_noise_stream(s.noise_stream);
        plant.set_state(s.state);
        *self = Stage {
            params: s.params,
            i: s.i,
            t_ext: s.t_ext,
            plant,
        };
        Ok(())
    }

    fn snapshot_to_f64(s: &StageSnapshot, out: &mut [f64]) {
        let p = &s.params;
        out[..PARAMS_LEN].copy_from_slice(&[
            p.j,
            p.d,
            p.k_t,
            p.r,
            p.t_c,
            p.x_region,
            p.x_mu,
            f64::from(p.friction as i32),
            p.max_substep,
            s.i,
            s.t_ext,
            p.j_m,
            p.f_res,
            p.zeta_res,
            p.q_enc,
            p.noise_std,
            f64::from(p.noise_seed),
            p.ripple_amplitude,
            p.ripple_wavelength,
            s.noise_stream as f64,
        ]);
        out[PARAMS_LEN..PARAMS_LEN + STATE_LEN].copy_from_slice(&s.state.to_array());
    }

    fn snapshot_from_f64(a: &[f64]) -> Result<StageSnapshot, StageError> {
        let friction = Some(a[7])
            .filter(|f| f.fract() == 0.0 && f.abs() < 1e6)
            .and_then(|f| FrictionModel::from_index(f as i64))
            .ok_or(StageError::SnapshotFriction(a[7]))?;
        let params = Params {
            j: a[0],
            d: a[1],
            k_t: a[2],
            r: a[3],
            t_c: a[4],
            x_region: a[5],
            x_mu: a[6],
            friction,
            max_substep: a[8],
            j_m: a[11],
            f_res: a[12],
            zeta_res: a[13],
            q_enc: a[14],
            noise_std: a[15],
            noise_seed: seed_of(a[16])?,
            ripple_amplitude: a[17],
            ripple_wavelength: a[18],
        };
        params.validate().map_err(StageError::Params)?;
        let mut state = [0.0; STATE_LEN];
        state.copy_from_slice(&a[PARAMS_LEN..]);
        let state = State::from_array(&state).map_err(StageError::State)?;
        Ok(StageSnapshot {
            params,
            i: a[9],
            t_ext: a[10],
            noise_stream: stream_of(a[19])?,
            state,
        })
    }
}
