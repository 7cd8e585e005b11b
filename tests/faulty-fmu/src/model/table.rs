//! The variable table: every row of the stage's table lifted to [`FaultyStage`] (same name, value
//! reference and attributes; outputs read NaN while a `nan` fault is on), then the fault
//! parameters.

use crate::stage::{FRICTION_TYPE, VARIABLES as STAGE};
use fmu_export::model::vars::Causality::{Output, Parameter};
use fmu_export::model::vars::Variability::Fixed;
use fmu_export::model::vars::*;

use super::{FaultError, FaultKind, FaultyStage};

const N: usize = STAGE.len();
const _: () = assert!(
    N == 23,
    "the stage's table changed: lift each of its rows below"
);
const _: () = assert!(
    FRICTION_TYPE.len() == 1,
    "the stage's types changed: copy them"
);

fn real_get<const K: usize>(m: &FaultyStage) -> f64 {
    match &STAGE[K].kind {
        Kind::Real { .. } if STAGE[K].causality == Output && m.nan_out() => f64::NAN,
        Kind::Real { get, .. } => get(&m.stage),
        Kind::Switch { .. } => f64::NAN, // never: `lift` picks the accessor by kind
    }
}

fn real_set<const K: usize>(m: &mut FaultyStage, v: f64) -> Result<(), FaultError> {
    match &STAGE[K].kind {
        Kind::Real { set: Some(set), .. } => Ok(set(&mut m.stage, v)?),
        _ => Err(FaultError::NoSetter(STAGE[K].name)),
    }
}

fn enum_get<const K: usize>(m: &FaultyStage) -> i32 {
    match &STAGE[K].kind {
        Kind::Switch { get, .. } => get(&m.stage),
        Kind::Real { .. } => 0, // never: `lift` picks the accessor by kind
    }
}

fn enum_set<const K: usize>(m: &mut FaultyStage, v: i32) -> Result<(), FaultError> {
    match &STAGE[K].kind {
        Kind::Switch { set: Some(set), .. } => Ok(set(&mut m.stage, v)?),
        _ => Err(FaultError::NoSetter(STAGE[K].name)),
    }
}

/// Row `K` of the stage's table, accessing the wrapped stage.
const fn lift<const K: usize>() -> Variable<FaultyStage> {
    let v = &STAGE[K];
    let kind = match &v.kind {
        Kind::Real {
            unit,
            display_unit,
            min,
            max,
            set,
            ..
        } => Kind::Real {
            unit: *unit,
            display_unit: *display_unit,
            min: *min,
            max: *max,
            get: real_get::<K>,
            set: if set.is_some() {
                Some(real_set::<K> as Setter<FaultyStage, f64>)
            } else {
                None
            },
        },
        Kind::Switch {
            declared_type, set, ..
        } => Kind::Switch {
            declared_type,
            get: enum_get::<K>,
            set: if set.is_some() {
                Some(enum_set::<K> as Setter<FaultyStage, i32>)
            } else {
                None
            },
        },
    };
    Variable {
        name: v.name,
        vr: v.vr,
        description: v.description,
        causality: v.causality,
        variability: v.variability,
        initial: v.initial,
        kind,
        depends_on: v.depends_on,
    }
}

/// The stage's rows (value references 0..N), then fault_time, fault_kind, fault_run.
pub static VARIABLES: [Variable<FaultyStage>; N + 3] = [
    lift::<0>(),
    lift::<1>(),
    lift::<2>(),
    lift::<3>(),
    lift::<4>(),
    lift::<5>(),
    lift::<6>(),
    lift::<7>(),
    lift::<8>(),
    lift::<9>(),
    lift::<10>(),
    lift::<11>(),
    lift::<12>(),
    lift::<13>(),
    lift::<14>(),
    lift::<15>(),
    lift::<16>(),
    lift::<17>(),
    lift::<18>(),
    lift::<19>(),
    lift::<20>(),
    lift::<21>(),
    lift::<22>(),
    Variable {
        name: "fault_time",
        vr: N as u32,
        description: "Fault from the first communication point >= fault_time on (>= 0)",
        causality: Parameter,
        variability: Fixed,
        initial: Some(Initial::Exact),
        kind: Kind::Real {
            unit: Some("s"),
            display_unit: None,
            min: Some(0.0),
            max: None,
            get: |m| m.fault_time,
            set: Some(|m, v| {
                m.fault_time = v;
                Ok(())
            }),
        },
        depends_on: &[],
    },
    Variable {
        name: "fault_kind",
        vr: N as u32 + 1,
        description: "What goes wrong from fault_time on",
        causality: Parameter,
        variability: Fixed,
        initial: Some(Initial::Exact),
        kind: Kind::Switch {
            declared_type: "FaultKind",
            get: |m| m.fault_kind as i32,
            set: Some(|m, v| {
                m.fault_kind =
                    FaultKind::from_index(i64::from(v)).ok_or(FaultError::FaultKind(v))?;
                Ok(())
            }),
        },
        depends_on: &[],
    },
    Variable {
        name: "fault_run",
        vr: N as u32 + 2,
        description: "Which run reaching fault_time faults (1, 2, ...; FMU-state restores \
                      do not rewind the count)",
        causality: Parameter,
        variability: Fixed,
        initial: Some(Initial::Exact),
        kind: Kind::Real {
            unit: None,
            display_unit: None,
            min: Some(1.0),
            max: None,
            get: |m| m.fault_run,
            set: Some(|m, v| m.set_fault_run(v)),
        },
        depends_on: &[],
    },
];

/// The stage's friction law and the fault kinds.
pub static ENUMS: [EnumType; 2] = [
    EnumType {
        name: FRICTION_TYPE[0].name,
        description: FRICTION_TYPE[0].description,
        items: FRICTION_TYPE[0].items,
    },
    EnumType {
        name: "FaultKind",
        description: "Fault injected from fault_time on",
        items: &[
            EnumItem {
                name: "none",
                value: FaultKind::None as i32,
                description: "No fault: the stage itself",
            },
            EnumItem {
                name: "error",
                value: FaultKind::Error as i32,
                description: "fmi2DoStep returns fmi2Error",
            },
            EnumItem {
                name: "discard",
                value: FaultKind::Discard as i32,
                description: "fmi2DoStep integrates half the step, then returns fmi2Discard",
            },
            EnumItem {
                name: "nan",
                value: FaultKind::Nan as i32,
                description: "Every output reads NaN",
            },
        ],
    },
];

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_export::fmi2::Fmi2;
    use fmu_export::glue::Version;
    use fmu_export::model::Model;

    #[test]
    fn the_stage_rows_are_lifted_unchanged() {
        let (m, s) = (FaultyStage::new(), crate::stage::Stage::new());
        for (a, b) in VARIABLES.iter().zip(&STAGE) {
            assert_eq!(
                (a.name, a.vr, a.causality, a.initial),
                (b.name, b.vr, b.causality, b.initial)
            );
            assert_eq!(Fmi2::type_name(&a.kind), Fmi2::type_name(&b.kind));
            match (&a.kind, &b.kind) {
                (
                    Kind::Real {
                        get: ga, set: sa, ..
                    },
                    Kind::Real {
                        get: gb, set: sb, ..
                    },
                ) => {
                    assert_eq!(ga(&m).to_bits(), gb(&s).to_bits(), "{}", a.name);
                    assert_eq!(sa.is_some(), sb.is_some(), "{}", a.name);
                }
                (Kind::Switch { get: ga, .. }, Kind::Switch { get: gb, .. }) => {
                    assert_eq!(ga(&m), gb(&s), "{}", a.name);
                }
                _ => panic!("{}: kind differs", a.name),
            }
        }
        assert!(VARIABLES
            .iter()
            .enumerate()
            .all(|(k, v)| v.vr as usize == k));
    }
}
