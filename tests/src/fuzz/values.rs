//! The get/set calls: expected outcome from the variable table and the shadow, and the
//! values read back checked against what is known.

use std::ffi::{c_char, c_int, CString};
use std::ptr::{null, null_mut};

use super::harness::{Harness, OnError, INSTANCES};
use super::ops::*;
use super::oracle::{set_param, Expect, Fsm, Func, Role, Shadow, Ty};

/// The value references of a get/set call, resolved, and which arrays go as NULL.
struct Vrs {
    vrs: Vec<u32>,
    null_vr: bool,
    null_values: bool,
}

impl Vrs {
    fn ptr(&self) -> *const u32 {
        if self.null_vr {
            null()
        } else {
            self.vrs.as_ptr()
        }
    }
    fn n(&self) -> usize {
        self.vrs.len()
    }
    /// A NULL array with nvr > 0 is an error.
    fn null_error(&self) -> bool {
        self.n() > 0 && (self.null_vr || self.null_values)
    }
}

impl Harness<'_> {
    /// `Vr::Known(k)` is the k-th variable of the table (modulo its length).
    fn vrs(&self, a: &Arrays) -> Vrs {
        let vars = &self.fx.vars;
        Vrs {
            vrs: a
                .vrs
                .iter()
                .map(|v| match *v {
                    Vr::Known(k) => vars[k % vars.len()].vr,
                    Vr::Raw(r) => r,
                })
                .collect(),
            null_vr: a.null_vr,
            null_values: a.null_values,
        }
    }

    /// Index in the variable table of `vr`, if it is of type `ty`.
    fn var_of(&self, vr: u32, ty: Ty) -> Option<usize> {
        self.fx.vars.iter().position(|v| v.vr == vr && v.ty == ty)
    }

    /// fmi2GetReal / fmi2GetInteger.
    pub(super) fn get_values(&mut self, op: &Op) {
        let (Op::GetReal { slot, arrays } | Op::GetInteger { slot, arrays }) = op else {
            unreachable!()
        };
        let fx = self.fx;
        let api = &fx.fmu.api;
        let what = || format!("{op:?}");
        let what = &what;
        let slot = slot % INSTANCES;
        let real = matches!(op, Op::GetReal { .. });
        let ty = if real { Ty::Real } else { Ty::Integer };
        let v = self.vrs(arrays);
        let idx: Vec<Option<usize>> = v.vrs.iter().map(|&r| self.var_of(r, ty)).collect();
        let valid = !v.null_error() && idx.iter().all(Option::is_some);
        let done = self.call(
            slot,
            Func::Get,
            what,
            |_| (Expect::ok_if(valid), OnError::ToError),
            |c| unsafe {
                let mut x = vec![f64::NAN; v.n()];
                let mut n = vec![i32::MIN; v.n()];
                let status = if real {
                    let p = if v.null_values {
                        null_mut()
                    } else {
                        x.as_mut_ptr()
                    };
                    (api.get_real)(c, v.ptr(), v.n(), p)
                } else {
                    let p = if v.null_values {
                        null_mut()
                    } else {
                        n.as_mut_ptr()
                    };
                    (api.get_integer)(c, v.ptr(), v.n(), p)
                };
                if !real {
                    x = n.iter().map(|&n| f64::from(n)).collect();
                }
                (status, x)
            },
        );
        if done.ok() {
            self.learn(slot, &idx, &done.value, what);
        }
    }

    /// fmi2SetReal / fmi2SetInteger.
    pub(super) fn set_values(&mut self, op: &Op) {
        let (Op::SetReal { slot, arrays, .. } | Op::SetInteger { slot, arrays, .. }) = op else {
            unreachable!()
        };
        let fx = self.fx;
        let api = &fx.fmu.api;
        let what = || format!("{op:?}");
        let what = &what;
        let slot = slot % INSTANCES;
        let real = matches!(op, Op::SetReal { .. });
        let ty = if real { Ty::Real } else { Ty::Integer };
        let v = self.vrs(arrays);
        let xs: Vec<f64> = match op {
            Op::SetInteger { values, .. } => (0..v.n())
                .map(|k| f64::from(values.get(k).copied().unwrap_or(1)))
                .collect(),
            Op::SetReal { values, .. } => (0..v.n())
                .map(|k| values.get(k).copied().unwrap_or(0.0))
                .collect(),
            _ => unreachable!(),
        };
        let idx: Vec<Option<usize>> = v.vrs.iter().map(|&r| self.var_of(r, ty)).collect();
        let done = self.call(
            slot,
            Func::Set,
            what,
            |s| {
                (
                    predict_set(fx, s, &idx, &xs, v.null_error()),
                    OnError::ToError,
                )
            },
            |c| unsafe {
                let status = if real {
                    let p = if v.null_values { null() } else { xs.as_ptr() };
                    (api.set_real)(c, v.ptr(), v.n(), p)
                } else {
                    let n: Vec<c_int> = xs.iter().map(|&x| x as c_int).collect();
                    let p = if v.null_values { null() } else { n.as_ptr() };
                    (api.set_integer)(c, v.ptr(), v.n(), p)
                };
                (status, ())
            },
        );
        if done.ok() {
            let s = self.shadow(slot);
            for (i, x) in idx.iter().zip(&xs) {
                let i = i.expect("set of a known variable");
                s.values[i] = Some(*x);
                if fx.vars[i].role == Role::FixedParameter {
                    s.forget_outputs(&fx.vars);
                }
            }
        }
    }

    /// fmi2Get/SetBoolean and fmi2Get/SetString.
    pub(super) fn no_variables(&mut self, op: &Op) {
        let (Op::GetBoolean { slot, arrays }
        | Op::SetBoolean { slot, arrays, .. }
        | Op::GetString { slot, arrays }
        | Op::SetString { slot, arrays, .. }) = op
        else {
            unreachable!()
        };
        let fx = self.fx;
        let ext = &fx.extra;
        let what = || format!("{op:?}");
        let what = &what;
        // The model has no Boolean or String variable: only nvr = 0 succeeds.
        let slot = slot % INSTANCES;
        let v = self.vrs(arrays);
        let func = match op {
            Op::GetBoolean { .. } | Op::GetString { .. } => Func::Get,
            _ => Func::Set,
        };
        let strings: Vec<Option<CString>> = match op {
            Op::SetString { values, .. } => (0..v.n())
                .map(|k| {
                    values
                        .get(k)
                        .cloned()
                        .flatten()
                        .map(|s| CString::new(s.replace('\0', "")).unwrap())
                })
                .collect(),
            _ => Vec::new(),
        };
        self.call(
            slot,
            func,
            what,
            |_| (Expect::ok_if(v.n() == 0), OnError::ToError),
            |c| unsafe {
                let mut b = vec![0 as c_int; v.n()];
                let mut s = vec![null::<c_char>(); v.n()];
                let nul = v.null_values;
                let status = match op {
                    Op::GetBoolean { .. } => {
                        let p = if nul { null_mut() } else { b.as_mut_ptr() };
                        (ext.get_boolean)(c, v.ptr(), v.n(), p)
                    }
                    Op::SetBoolean { values, .. } => {
                        for (k, x) in b.iter_mut().enumerate() {
                            *x = values.get(k).copied().unwrap_or(1);
                        }
                        let p = if nul { null() } else { b.as_ptr() };
                        (ext.set_boolean)(c, v.ptr(), v.n(), p)
                    }
                    Op::GetString { .. } => {
                        let p = if nul { null_mut() } else { s.as_mut_ptr() };
                        (ext.get_string)(c, v.ptr(), v.n(), p)
                    }
                    _ => {
                        for (k, x) in s.iter_mut().enumerate() {
                            *x = strings[k].as_ref().map_or(null(), |s| s.as_ptr());
                        }
                        let p = if nul { null() } else { s.as_ptr() };
                        (ext.set_string)(c, v.ptr(), v.n(), p)
                    }
                };
                (status, ())
            },
        );
    }

    /// Learns (or checks, bitwise, where known) the values a getter returned.
    fn learn(
        &mut self,
        slot: usize,
        idx: &[Option<usize>],
        values: &[f64],
        what: &dyn Fn() -> String,
    ) {
        let fx = self.fx;
        let s = self.shadow(slot);
        for (i, x) in idx.iter().zip(values) {
            let i = i.expect("get of a known variable");
            match s.values[i] {
                Some(known) => assert_eq!(
                    known.to_bits(),
                    x.to_bits(),
                    "FINDING {}: {} read as {x}, but it is {known} (set, read or restored before)",
                    what(),
                    fx.vars[i].name
                ),
                None => s.values[i] = Some(*x),
            }
        }
    }
}

/// Whether fmi2SetReal / fmi2SetInteger of `xs` to the variables `idx` must succeed, must fail,
/// or may do either (a parameter change whose validity the shadow cannot judge).
fn predict_set(
    fx: &super::fixture::Fixture,
    s: &Shadow,
    idx: &[Option<usize>],
    xs: &[f64],
    null_error: bool,
) -> Expect {
    if null_error {
        return Expect::Error;
    }
    let mut params = s.params(&fx.vars);
    for (i, &x) in idx.iter().zip(xs) {
        let Some(i) = *i else { return Expect::Error };
        let var = &fx.vars[i];
        let settable = match var.role {
            Role::Input => true,
            Role::FixedParameter => matches!(s.fsm, Fsm::Instantiated | Fsm::Initialization),
            _ => false,
        };
        if !settable || !x.is_finite() {
            return Expect::Error;
        }
        // The stage's one constrained input: a stream number, a whole number in [0, 2^53].
        if var.name == "noise_stream"
            && !(x.fract() == 0.0 && (0.0..=9007199254740992.0).contains(&x))
        {
            return Expect::Error;
        }
        if var.role == Role::FixedParameter {
            if let Some(p) = params.as_mut() {
                // Each value is applied and validated in turn, on its own: the FMU checks
                // J_m against J and f_res when initialization ends (any order of setting).
                if set_param(p, &var.name, x).is_none() || p.validate_each().is_err() {
                    return Expect::Error;
                }
            } else if var.ty == Ty::Real && x < 0.0 {
                return Expect::Error;
            }
        }
    }
    let touches_params = idx
        .iter()
        .any(|i| i.is_some_and(|i| fx.vars[i].role == Role::FixedParameter));
    if params.is_none() && touches_params {
        Expect::OkOrError
    } else {
        Expect::Ok
    }
}
