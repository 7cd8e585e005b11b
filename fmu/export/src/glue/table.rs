//! Get and set through the variable table: lookup, the checks of a value, and setting several
//! values at once or none.

use super::fail::{Fail, GlueError};
use super::instance::Instance;
use super::version::Version;
use crate::model::vars::{Causality, Kind, Setter, Variability, Variable};
use crate::model::Model;
use crate::snapshot::StateMachine;

/// The row of value reference `vr` (at position `vr` when the table is so ordered).
pub fn lookup<M: Model>(vr: u32) -> Result<&'static Variable<M>, Fail> {
    let vars = M::variables();
    vars.get(vr as usize)
        .filter(|v| v.vr == vr)
        .or_else(|| vars.iter().find(|v| v.vr == vr))
        .ok_or_else(|| GlueError::UnknownValueReference(vr).into())
}

/// A getter or setter of type `wanted` called on `var`.
pub fn wrong_type<M: Model, V: Version>(var: &Variable<M>, wanted: &'static str) -> Fail {
    GlueError::WrongType {
        name: var.name,
        vr: var.vr,
        is: V::type_name(&var.kind),
        wanted,
    }
    .into()
}

/// Whether `var` may be set in state `fsm` (the call's mask already limits `fsm` to setters).
pub fn check_settable<M: Model, V: Version>(var: &Variable<M>, fsm: V::Fsm) -> Result<(), Fail> {
    match (var.causality, var.variability) {
        (Causality::Input, _) | (Causality::Parameter, Variability::Tunable) => Ok(()),
        (Causality::Parameter, Variability::Fixed) => {
            if fsm.code() & V::SETUP != 0 {
                Ok(())
            } else {
                Err(GlueError::FixedAfterInitialization(var.name).into())
            }
        }
        (causality, _) => Err(GlueError::NotSettable {
            name: var.name,
            causality: causality.as_str(),
        }
        .into()),
    }
}

/// The setter of a real row for value `v`: finite and within the row's min and max.
pub fn check_real<M: Model, V: Version>(
    var: &'static Variable<M>,
    v: f64,
    wanted: &'static str,
) -> Result<(Setter<M, f64>, f64), Fail> {
    let Kind::Real { min, max, set, .. } = &var.kind else {
        return Err(wrong_type::<M, V>(var, wanted));
    };
    let name = var.name;
    if !v.is_finite() {
        return Err(GlueError::NotFinite { name, value: v }.into());
    }
    if min.is_some_and(|m| v < m) || max.is_some_and(|m| v > m) {
        return Err(GlueError::OutOfRange {
            name,
            value: v,
            min: min.unwrap_or(f64::NEG_INFINITY),
            max: max.unwrap_or(f64::INFINITY),
        }
        .into());
    }
    let set = set.ok_or(GlueError::NoSetter(name))?;
    Ok((set, v))
}

/// The setter of a switch row for value `v`, which must be one of its items.
pub fn check_switch<M: Model, V: Version>(
    var: &'static Variable<M>,
    v: i64,
    wanted: &'static str,
) -> Result<(Setter<M, i32>, i32), Fail> {
    let Kind::Switch {
        declared_type, set, ..
    } = &var.kind
    else {
        return Err(wrong_type::<M, V>(var, wanted));
    };
    let items = M::INFO.enum_type(declared_type);
    let Some(item) = items.items.iter().find(|item| i64::from(item.value) == v) else {
        return Err(GlueError::NotAnItem {
            name: var.name,
            value: v,
            items: items.listing(),
        }
        .into());
    };
    let set = set.ok_or(GlueError::NoSetter(var.name))?;
    Ok((set, item.value))
}

/// Sets `values` through the table: all checked first (`var_of` finds the row, `check` gives
/// its setter and value), then applied; if the model rejects one, the model is rolled back so
/// that nothing was set. (No allocation: this is on the hot path.)
pub fn set_all<M: Model, V: Version, T: Copy, U>(
    inst: &mut Instance<M, V>,
    vrs: &[u32],
    values: &[T],
    var_of: impl Fn(u32) -> Result<&'static Variable<M>, Fail>,
    check: impl Fn(&'static Variable<M>, T) -> Result<(Setter<M, U>, U), Fail>,
) -> Result<V::Status, Fail> {
    for (&r, &v) in vrs.iter().zip(values) {
        let var = var_of(r)?;
        check_settable::<M, V>(var, inst.fsm)?;
        check(var, v)?;
    }
    let backup = (vrs.len() > 1).then(|| inst.model.snapshot());
    for (&r, &v) in vrs.iter().zip(values) {
        let var = var_of(r)?;
        let (set, value) = check(var, v)?;
        if let Err(e) = set(&mut inst.model, value) {
            if let Some(b) = &backup {
                inst.model.restore(b)?;
            }
            return Err(GlueError::Rejected {
                name: var.name,
                source: Box::new(e),
            }
            .into());
        }
    }
    Ok(V::OK)
}
