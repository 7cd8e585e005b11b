//! [`Harness::apply`]: one operation, its expected outcome and its effect on the shadows (the
//! get/set calls are in `values.rs`, the FMU-state calls that create states in `states.rs`).

use std::ffi::{c_char, c_int, CString};
use std::ptr::{null, null_mut};

use super::harness::{Harness, Live, OnError, INSTANCES, STATES};
use super::ops::*;
use super::oracle::{setup_valid, step_arguments_valid, Expect, Fsm, Func, Shadow};
use crate::capi::{
    CallbackFunctions, FmuState, LogSink, Status, CO_SIMULATION, DISCARD, ERROR, OK,
};

/// Most internal sub-steps the fuzzer lets one fmi2DoStep take: a legal but longer step is
/// shortened to this many (the FMU allows 1e9, which takes minutes, not a finding).
const MAX_WORK: f64 = 2000.0;

impl Harness<'_> {
    /// Runs `op`, checking it with [`Harness::check`] and updating the shadows.
    pub fn apply(&mut self, op: &Op) {
        self.counts.ops += 1;
        self.kind = op.kind();
        let fx = self.fx;
        let (api, ext) = (&fx.fmu.api, &fx.extra);
        let what = || format!("{op:?}");
        let what = &what;
        let err = (Expect::Error, OnError::ToError);
        let ok = (Expect::Ok, OnError::ToError);
        match op {
            Op::Instantiate { .. } => self.instantiate(op),
            Op::FreeInstance { slot } => self.free_instance(slot % INSTANCES),
            Op::SetDebugLogging {
                slot,
                on,
                categories,
                null_array,
            } => {
                let slot = slot % INSTANCES;
                let names: Vec<Option<CString>> = categories
                    .iter()
                    .map(|c| match c {
                        Category::Known(k) => Some(
                            CString::new(fx.categories[k % fx.categories.len()].clone()).unwrap(),
                        ),
                        Category::Unknown(s) => Some(CString::new(s.replace('\0', "")).unwrap()),
                        Category::Null => None,
                    })
                    .collect();
                let valid = names.iter().all(|n| {
                    n.as_ref()
                        .is_some_and(|n| fx.categories.iter().any(|c| c.as_bytes() == n.as_bytes()))
                });
                let ptrs: Vec<*const c_char> = names
                    .iter()
                    .map(|n| n.as_ref().map_or(null(), |n| n.as_ptr()))
                    .collect();
                let null_arr = *null_array && !ptrs.is_empty();
                // The glue switches logging on before it checks the names.
                if let Some(live) = self.insts[slot].as_mut() {
                    live.verbose |= *on;
                }
                self.call(
                    slot,
                    Func::Any,
                    what,
                    |_| (Expect::ok_if(valid && !null_arr), OnError::Unchanged),
                    |c| unsafe {
                        let p = if null_arr { null() } else { ptrs.as_ptr() };
                        ((api.set_debug_logging)(c, *on as c_int, ptrs.len(), p), ())
                    },
                );
            }
            Op::Setup {
                slot,
                tolerance,
                start,
                stop,
            } => {
                let slot = slot % INSTANCES;
                let done = self.call(
                    slot,
                    Func::Setup,
                    what,
                    |_| (Expect::ok_if(setup_valid(*start, *stop)), OnError::ToError),
                    |c| unsafe {
                        let status = (api.setup_experiment)(
                            c,
                            tolerance.is_some() as c_int,
                            tolerance.unwrap_or(0.0),
                            *start,
                            stop.is_some() as c_int,
                            stop.unwrap_or(0.0),
                        );
                        (status, ())
                    },
                );
                if done.ok() {
                    let s = self.shadow(slot);
                    s.time = *start;
                    s.stop = *stop;
                }
            }
            Op::EnterInit { slot } => {
                let slot = slot % INSTANCES;
                let done = self.call(
                    slot,
                    Func::Setup,
                    what,
                    |_| ok,
                    |c| unsafe { ((api.enter_initialization_mode)(c), ()) },
                );
                if done.ok() {
                    self.shadow(slot).fsm = Fsm::Initialization;
                }
            }
            Op::ExitInit { slot } => {
                let slot = slot % INSTANCES;
                // Each parameter is validated when set and when restored; what ties J_m to J
                // and f_res is checked here, so this fails exactly when the set is inconsistent.
                let params = self.insts[slot]
                    .as_ref()
                    .map(|live| live.shadow.params(&fx.vars));
                let expect = match params {
                    None => ok, // no live instance: the call is not made
                    Some(Some(p)) if p.validate().is_ok() => ok,
                    Some(Some(_)) => err,
                    Some(None) => (Expect::OkOrError, OnError::ToError),
                };
                let done = self.call(
                    slot,
                    Func::Exit,
                    what,
                    move |_| expect,
                    |c| unsafe { ((api.exit_initialization_mode)(c), ()) },
                );
                if done.ok() {
                    let s = self.shadow(slot);
                    s.fsm = Fsm::StepComplete;
                    s.forget_outputs(&fx.vars);
                }
            }
            Op::Terminate { slot } => {
                let slot = slot % INSTANCES;
                let done = self.call(
                    slot,
                    Func::Terminate,
                    what,
                    |_| ok,
                    |c| unsafe { ((api.terminate)(c), ()) },
                );
                if done.ok() {
                    self.shadow(slot).fsm = Fsm::Terminated;
                }
            }
            Op::Reset { slot } => {
                let slot = slot % INSTANCES;
                let done = self.call(
                    slot,
                    Func::Any,
                    what,
                    |_| ok,
                    |c| unsafe { ((api.reset)(c), ()) },
                );
                if done.ok() {
                    *self.shadow(slot) = Shadow::fresh(&fx.fresh);
                    self.reset_check(slot);
                }
            }
            Op::GetReal { .. } | Op::GetInteger { .. } => self.get_values(op),
            Op::SetReal { .. } | Op::SetInteger { .. } => self.set_values(op),
            Op::GetBoolean { .. }
            | Op::SetBoolean { .. }
            | Op::GetString { .. }
            | Op::SetString { .. } => self.no_variables(op),
            Op::DoStep {
                slot,
                t,
                h,
                no_set_prior,
            } => self.do_step(slot % INSTANCES, *t, *h, *no_set_prior, what),
            Op::Status {
                slot,
                which,
                kind,
                null_value,
            } => {
                let slot = slot % INSTANCES;
                // fmi2GetStatus/RealStatus/BooleanStatus: a value that is no fmi2StatusKind is
                // rejected, a NULL value an error, a kind of another type fmi2Discard.
                let typed = match which {
                    StatusFn::Status => Some(None),
                    StatusFn::Real => Some(Some(2)),
                    StatusFn::Boolean => Some(Some(3)),
                    StatusFn::Integer | StatusFn::String => None,
                };
                let func = if typed.is_some() {
                    Func::Status
                } else {
                    Func::Any
                };
                let predict = |_: &Shadow| match typed {
                    None => (Expect::Error, OnError::Unchanged),
                    Some(_) if !(0..=3).contains(kind) => (Expect::Error, OnError::Unchanged),
                    Some(_) if *null_value => err,
                    Some(Some(k)) if k == *kind => ok,
                    Some(_) => (Expect::Discard, OnError::Unchanged),
                };
                let done = self.call(slot, func, what, predict, |c| unsafe {
                    let (mut r, mut n, mut s) = (f64::NAN, -7 as c_int, null::<c_char>());
                    let mut st: Status = -1;
                    let nul = *null_value;
                    let status = match which {
                        StatusFn::Status => {
                            (api.get_status)(c, *kind, if nul { null_mut() } else { &mut st })
                        }
                        StatusFn::Real => {
                            (ext.get_real_status)(c, *kind, if nul { null_mut() } else { &mut r })
                        }
                        StatusFn::Integer => (ext.get_integer_status)(
                            c,
                            *kind,
                            if nul { null_mut() } else { &mut n },
                        ),
                        StatusFn::Boolean => (ext.get_boolean_status)(
                            c,
                            *kind,
                            if nul { null_mut() } else { &mut n },
                        ),
                        StatusFn::String => {
                            (ext.get_string_status)(c, *kind, if nul { null_mut() } else { &mut s })
                        }
                    };
                    (status, (r, n))
                });
                if done.ok() {
                    let s = self.shadow(slot);
                    match which {
                        StatusFn::Real => assert_eq!(
                            done.value.0.to_bits(),
                            s.time.to_bits(),
                            "FINDING {}: lastSuccessfulTime {} but the last step ended at {}",
                            what(),
                            done.value.0,
                            s.time
                        ),
                        _ => {
                            let flag = done.value.1;
                            assert!(
                                flag == 0 || flag == 1,
                                "FINDING {}: fmi2Boolean {flag}",
                                what()
                            );
                            match s.terminate {
                                Some(t) => {
                                    assert_eq!(flag == 1, t, "FINDING {}: fmi2Terminated", what())
                                }
                                None => s.terminate = Some(flag == 1),
                            }
                        }
                    }
                }
            }
            Op::Unsupported { slot, which } => {
                let slot = slot % INSTANCES;
                self.call(
                    slot,
                    Func::Any,
                    what,
                    |_| (Expect::Error, OnError::Unchanged),
                    |c| unsafe {
                        let status = match which {
                            Unsupported::CancelStep => (api.cancel_step)(c),
                            Unsupported::DirectionalDerivative => (ext.get_directional_derivative)(
                                c,
                                null(),
                                1,
                                null(),
                                1,
                                null(),
                                null_mut(),
                            ),
                            Unsupported::SetRealInputDerivatives => {
                                (ext.set_real_input_derivatives)(c, null(), 1, null(), null())
                            }
                            Unsupported::GetRealOutputDerivatives => {
                                (ext.get_real_output_derivatives)(c, null(), 1, null(), null_mut())
                            }
                            Unsupported::SetTime => (ext.set_time)(c, 0.0),
                            Unsupported::EnterEventMode => (ext.enter_event_mode)(c),
                            Unsupported::GetDerivatives => (ext.get_derivatives)(c, null_mut(), 1),
                        };
                        (status, ())
                    },
                );
            }
            Op::GetState { slot, into } => self.get_state(slot % INSTANCES, *into, what),
            Op::SetState { slot, state } => {
                let slot = slot % INSTANCES;
                let saved = self.states[state % STATES]
                    .as_ref()
                    .map(|s| (s.handle, s.shadow.clone()));
                let handle = saved.as_ref().map_or(null_mut(), |s| s.0);
                let done = self.call(
                    slot,
                    Func::Any,
                    what,
                    |_| if saved.is_some() { ok } else { err },
                    |c| (unsafe { (api.set_fmu_state)(c, handle) }, ()),
                );
                if done.ok() {
                    let s = self.shadow(slot);
                    *s = saved.expect("restored a live state").1;
                    s.terminate = Some(false); // describes the last fmi2DoStep only
                }
            }
            Op::FreeState { slot, state } => {
                let slot = slot % INSTANCES;
                let k = match state {
                    Into::Existing(k) if self.states[k % STATES].is_some() => Some(k % STATES),
                    _ => None,
                };
                let mut handle: FmuState =
                    k.map_or(null_mut(), |k| self.states[k].as_ref().unwrap().handle);
                let before = handle;
                let null_ptr = matches!(state, Into::NullPointer);
                let done = self.call(
                    slot,
                    Func::Any,
                    what,
                    |_| if null_ptr { err } else { ok },
                    |c| unsafe {
                        let p = if null_ptr {
                            null_mut()
                        } else {
                            &mut handle as *mut FmuState
                        };
                        ((api.free_fmu_state)(c, p), ())
                    },
                );
                if done.ok() {
                    assert!(
                        handle.is_null(),
                        "FINDING {}: fmi2OK but *FMUstate not set to NULL",
                        what()
                    );
                    if let Some(k) = k {
                        self.states[k] = None;
                    }
                } else {
                    assert_eq!(
                        handle,
                        before,
                        "FINDING {}: failed, but changed *FMUstate",
                        what()
                    );
                }
            }
            Op::StateSize {
                slot,
                state,
                null_size,
            } => {
                let slot = slot % INSTANCES;
                let handle = self.states[state % STATES].as_ref().map(|s| s.handle);
                let done = self.call(
                    slot,
                    Func::Any,
                    what,
                    |_| {
                        if handle.is_some() && !null_size {
                            ok
                        } else {
                            err
                        }
                    },
                    |c| unsafe {
                        let mut size = usize::MAX;
                        let p = if *null_size {
                            null_mut()
                        } else {
                            &mut size as *mut usize
                        };
                        (
                            (api.serialized_fmu_state_size)(c, handle.unwrap_or(null_mut()), p),
                            size,
                        )
                    },
                );
                if done.ok() {
                    assert_eq!(
                        done.value,
                        fx.state_size,
                        "FINDING {}: serialized size",
                        what()
                    );
                }
            }
            Op::Serialize {
                slot,
                state,
                size,
                null_buffer,
            } => self.serialize(slot % INSTANCES, *state % STATES, *size, *null_buffer, what),
            Op::Deserialize { slot, bytes, into } => {
                self.deserialize(slot % INSTANCES, bytes, *into, what)
            }
        }
    }

    /// fmi2Instantiate into `slot` (freeing what was there): must succeed exactly for a
    /// non-empty name, fmi2CoSimulation, the right GUID and a logger; a refusal is logged.
    fn instantiate(&mut self, op: &Op) {
        let Op::Instantiate {
            slot,
            name,
            fmu_type,
            guid,
            null_resources,
            callbacks,
            visible,
            logging_on,
        } = op
        else {
            unreachable!()
        };
        let slot = slot % INSTANCES;
        if self.insts[slot].is_some() {
            self.free_instance(slot);
        }
        let fx = self.fx;
        let right = fx.fmu.guid.to_str().expect("ASCII GUID").to_owned();
        let name_bytes: Option<Vec<u8>> = match name {
            Name::Null => None,
            Name::Empty => Some(Vec::new()),
            Name::Bytes(b) => Some(b.iter().copied().filter(|&b| b != 0).collect()),
        };
        let guid_text: Option<String> = match guid {
            Guid::Null => None,
            Guid::Empty => Some(String::new()),
            Guid::Right => Some(right.clone()),
            Guid::Suffixed(s) => Some(format!("{right}{s}")),
            Guid::Changed(k) => {
                let mut g: Vec<char> = right.chars().collect();
                let k = k % g.len();
                g[k] = if g[k] == 'f' { '0' } else { 'f' };
                Some(g.into_iter().collect())
            }
            Guid::Other(s) => Some(s.clone()),
        }
        .map(|g| g.replace('\0', ""));
        let cname = name_bytes.clone().map(|b| CString::new(b).unwrap());
        let cguid = guid_text.clone().map(|g| CString::new(g).unwrap());
        let sink = Box::<LogSink>::default();
        let full = crate::capi::callbacks(&sink);
        let cbs: Option<Box<CallbackFunctions>> = match callbacks {
            Callbacks::Null => None,
            Callbacks::Full => Some(full),
            Callbacks::NoLogger => Some(Box::new(CallbackFunctions {
                logger: None,
                ..*full
            })),
            Callbacks::LoggerOnly => Some(Box::new(CallbackFunctions {
                allocate_memory: None,
                free_memory: None,
                ..*full
            })),
        };
        let has_logger = cbs.as_ref().is_some_and(|c| c.logger.is_some());
        let valid = name_bytes.as_ref().is_some_and(|n| !n.is_empty())
            && *fmu_type == CO_SIMULATION
            && guid_text.as_deref() == Some(right.as_str())
            && has_logger;
        let c = unsafe {
            (fx.fmu.api.instantiate)(
                cname.as_ref().map_or(null(), |n| n.as_ptr()),
                *fmu_type,
                cguid.as_ref().map_or(null(), |g| g.as_ptr()),
                if *null_resources {
                    null()
                } else {
                    fx.fmu.resource_uri.as_ptr()
                },
                cbs.as_deref()
                    .map_or(null(), |c| c as *const CallbackFunctions),
                *visible as c_int,
                *logging_on as c_int,
            )
        };
        self.counts.calls += 1;
        let column = if c.is_null() { 2 } else { 0 };
        self.counts.by_kind.entry("Instantiate").or_default()[column] += 1;
        let records = std::mem::take(&mut *sink.0.lock().unwrap());
        let shown = String::from_utf8_lossy(name_bytes.as_deref().unwrap_or_default()).into_owned();
        let what = || format!("{op:?}");
        for r in &records {
            super::harness::check_record(r, &shown, &fx.categories, *logging_on, &what);
        }
        if c.is_null() {
            assert!(
                !valid,
                "FINDING {}: fmi2Instantiate returned NULL; log: {records:?}",
                what()
            );
            self.counts.errors += 1;
            if has_logger {
                assert!(
                    records.iter().any(|r| r.status == ERROR),
                    "FINDING {}: NULL without an error record",
                    what()
                );
            }
            return;
        }
        if !valid {
            unsafe { (fx.fmu.api.free_instance)(c) };
            panic!(
                "FINDING {}: fmi2Instantiate accepted invalid arguments",
                what()
            );
        }
        assert!(
            records.iter().all(|r| r.status == OK),
            "FINDING {}: {records:?}",
            what()
        );
        let id = self.next_id();
        self.insts[slot] = Some(Live {
            c,
            id,
            name: name_bytes.unwrap_or_default(),
            sink,
            callbacks: cbs.expect("callbacks of a live instance"),
            shadow: Shadow::fresh(&fx.fresh),
            verbose: *logging_on,
        });
    }

    /// fmi2DoStep from a communication point relative to the shadow's time. Certain errors: the
    /// glue's argument checks, and more than 1e9 sub-steps (the plant's limit, plant.rs).
    fn do_step(
        &mut self,
        slot: usize,
        t: Time,
        h: f64,
        no_set_prior: bool,
        what: &dyn Fn() -> String,
    ) {
        let fx = self.fx;
        let Some(live) = self.insts[slot].as_ref() else {
            let status = unsafe { (fx.fmu.api.do_step)(null_mut(), 0.0, h, no_set_prior as c_int) };
            self.check(None, what, status, Expect::Error);
            return;
        };
        let s = &live.shadow;
        let t = match t {
            Time::Continue => s.time,
            Time::Offset(d) => s.time + d,
            Time::Relative(r) => s.time * (1.0 + r),
            Time::Raw(x) => x,
        };
        let mut h = h;
        let mut work = None;
        let ms = fx.vars.iter().position(|v| v.name == "max_substep");
        if let Some(ms) = ms.and_then(|i| s.values[i]) {
            if h > 0.0 && h.is_finite() {
                // As the plant counts its sub-steps.
                let n = (h / ms - 1e-9).ceil().max(1.0);
                if n > MAX_WORK && n <= 1e9 {
                    h = ms * MAX_WORK * 0.5;
                }
                work = Some((h / ms - 1e-9).ceil().max(1.0));
            }
        } else if s.fsm == Fsm::StepComplete && h > 0.0 && h.is_finite() {
            // Unknown after restoring a mutated state: take no chance of a long step.
            h = h.min(1e-3);
        }
        let shadow = s.clone();
        let what = || format!("{} with t = {t:e}, h = {h:e}", what());
        let done = self.call(
            slot,
            Func::DoStep,
            &what,
            |s| {
                let e = if !step_arguments_valid(s, t, h) || work.is_some_and(|n| n > 1e9) {
                    Expect::Error
                } else {
                    // The plant may diverge (huge inputs or parameters) or the model discard.
                    Expect::Step
                };
                (e, OnError::ToError)
            },
            |c| {
                (
                    unsafe { (fx.fmu.api.do_step)(c, t, h, no_set_prior as c_int) },
                    (),
                )
            },
        );
        if done.ok() {
            assert!(
                (t + h).is_finite(),
                "FINDING {}: fmi2OK for a step that ends at {} (the FMU's time is not finite now)",
                what(),
                t + h
            );
            let s = self.shadow(slot);
            s.time = t + h;
            s.terminate = Some(false);
            s.forget_outputs(&fx.vars);
            self.counts.steps_ok += 1;
        } else if done.ran && done.status == DISCARD {
            // Step failed: where the model stopped is for fmi2LastSuccessfulTime to say.
            let s = self.shadow(slot);
            s.fsm = Fsm::StepFailed;
            s.terminate = None;
            s.forget_outputs(&fx.vars);
            self.counts.discarded += 1;
            let what = || format!("lastSuccessfulTime after {}", what());
            let done = self.call(
                slot,
                Func::Status,
                &what,
                |_| (Expect::Ok, OnError::ToError),
                |c| unsafe {
                    let mut time = f64::NAN;
                    ((fx.extra.get_real_status)(c, 2, &mut time), time)
                },
            );
            let end = done.value;
            assert!(
                end >= shadow.time.min(t) && end <= t + h,
                "FINDING {}: a discarded step from {t} by {h} ended at {end}",
                what()
            );
            self.shadow(slot).time = end;
        }
    }
}
