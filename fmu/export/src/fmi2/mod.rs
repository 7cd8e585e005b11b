//! Generic FMI 2.0 Co-Simulation glue: C types, state machine, argument checks, logging,
//! FMU states, modelDescription.xml. It knows nothing of the model it exports: a binding
//! implements [`Model`] and invokes [`export_fmi2!`](crate::export_fmi2) once.

pub mod api;
pub mod instance;
pub mod model;
pub mod starts;
pub mod state;
pub mod types;
pub mod vars;
pub mod xml;

pub use model::{Discard, Model, StepEnd};

/// Every function of the FMI 2.0 standard (common, co-simulation, model exchange): each is
/// exported, since importers such as fmpy refuse a library that lacks any.
pub const FUNCTIONS: [&str; 44] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// Exports the FMI 2.0 C functions for one [`Model`] type, in a module `exports` (re-exported).
/// Invoke it once, in the model's own `cdylib` crate: a library holds one set of these symbols.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        /// The exported FMI 2.0 functions (also callable from Rust through the rlib).
        #[allow(
            non_snake_case,
            clippy::missing_safety_doc,
            reason = "FMI 2.0 names; the safety contract is the FMI 2.0 standard's"
        )]
        pub mod exports {
            use $crate::fmi2::api;
            use $crate::fmi2::types::*;
            type M = $model;

            fn me(c: fmi2Component, func: &str) -> fmi2Status {
                api::unsupported::<M>(c, func, "this FMU is co-simulation only")
            }

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const fmi2Char {
                api::static_str(api::TYPES_PLATFORM)
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const fmi2Char {
                api::static_str(api::VERSION)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                on: fmi2Boolean,
                n: usize,
                categories: *const fmi2String,
            ) -> fmi2Status {
                api::set_debug_logging::<M>(c, on, n, categories)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: fmi2String,
                fmu_type: fmi2Type,
                guid: fmi2String,
                resources: fmi2String,
                functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging_on: fmi2Boolean,
            ) -> fmi2Component {
                api::instantiate::<M>(
                    name, fmu_type, guid, resources, functions, visible, logging_on,
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                api::free_instance::<M>(c)
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                tolerance_defined: fmi2Boolean,
                tolerance: fmi2Real,
                start_time: fmi2Real,
                stop_time_defined: fmi2Boolean,
                stop_time: fmi2Real,
            ) -> fmi2Status {
                api::setup_experiment::<M>(
                    c,
                    tolerance_defined,
                    tolerance,
                    start_time,
                    stop_time_defined,
                    stop_time,
                )
            }
            #[no_mangle]
            pub extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                api::enter_initialization_mode::<M>(c)
            }
            #[no_mangle]
            pub extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                api::exit_initialization_mode::<M>(c)
            }
            #[no_mangle]
            pub extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                api::terminate::<M>(c)
            }
            #[no_mangle]
            pub extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                api::reset::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                api::get_real::<M>(c, vr, nvr, value)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Integer,
            ) -> fmi2Status {
                api::get_integer::<M>(c, vr, nvr, value)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Boolean,
            ) -> fmi2Status {
                api::get_boolean::<M>(c, vr, nvr, value)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2String,
            ) -> fmi2Status {
                api::get_string::<M>(c, vr, nvr, value)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Real,
            ) -> fmi2Status {
                api::set_real::<M>(c, vr, nvr, value)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Integer,
            ) -> fmi2Status {
                api::set_integer::<M>(c, vr, nvr, value)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Boolean,
            ) -> fmi2Status {
                api::set_boolean::<M>(c, vr, nvr, value)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2String,
            ) -> fmi2Status {
                api::set_string::<M>(c, vr, nvr, value)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: fmi2Component,
                state: *mut fmi2FMUstate,
            ) -> fmi2Status {
                api::get_fmu_state::<M>(c, state)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: fmi2Component,
                state: fmi2FMUstate,
            ) -> fmi2Status {
                api::set_fmu_state::<M>(c, state)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: fmi2Component,
                state: *mut fmi2FMUstate,
            ) -> fmi2Status {
                api::free_fmu_state::<M>(c, state)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                state: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                api::serialized_fmu_state_size::<M>(c, state, size)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                state: fmi2FMUstate,
                bytes: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                api::serialize_fmu_state::<M>(c, state, bytes, size)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                bytes: *const fmi2Byte,
                size: usize,
                state: *mut fmi2FMUstate,
            ) -> fmi2Status {
                api::deserialize_fmu_state::<M>(c, bytes, size, state)
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                _unknown: *const fmi2ValueReference,
                _n_unknown: usize,
                _known: *const fmi2ValueReference,
                _n_known: usize,
                _dv_known: *const fmi2Real,
                _dv_unknown: *mut fmi2Real,
            ) -> fmi2Status {
                api::unsupported::<M>(
                    c,
                    "fmi2GetDirectionalDerivative",
                    "providesDirectionalDerivative is false",
                )
            }

            // Model exchange: not provided (the library must still have the symbols).
            #[no_mangle]
            pub extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
                me(c, "fmi2EnterEventMode")
            }
            #[no_mangle]
            pub extern "C" fn fmi2NewDiscreteStates(
                c: fmi2Component,
                _info: *mut ::std::ffi::c_void,
            ) -> fmi2Status {
                me(c, "fmi2NewDiscreteStates")
            }
            #[no_mangle]
            pub extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
                me(c, "fmi2EnterContinuousTimeMode")
            }
            #[no_mangle]
            pub extern "C" fn fmi2CompletedIntegratorStep(
                c: fmi2Component,
                _no_set_fmu_state_prior: fmi2Boolean,
                _enter_event_mode: *mut fmi2Boolean,
                _terminate_simulation: *mut fmi2Boolean,
            ) -> fmi2Status {
                me(c, "fmi2CompletedIntegratorStep")
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetTime(c: fmi2Component, _time: fmi2Real) -> fmi2Status {
                me(c, "fmi2SetTime")
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetContinuousStates(
                c: fmi2Component,
                _x: *const fmi2Real,
                _nx: usize,
            ) -> fmi2Status {
                me(c, "fmi2SetContinuousStates")
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetDerivatives(
                c: fmi2Component,
                _dx: *mut fmi2Real,
                _nx: usize,
            ) -> fmi2Status {
                me(c, "fmi2GetDerivatives")
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetEventIndicators(
                c: fmi2Component,
                _indicators: *mut fmi2Real,
                _ni: usize,
            ) -> fmi2Status {
                me(c, "fmi2GetEventIndicators")
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetContinuousStates(
                c: fmi2Component,
                _x: *mut fmi2Real,
                _nx: usize,
            ) -> fmi2Status {
                me(c, "fmi2GetContinuousStates")
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetNominalsOfContinuousStates(
                c: fmi2Component,
                _x_nominal: *mut fmi2Real,
                _nx: usize,
            ) -> fmi2Status {
                me(c, "fmi2GetNominalsOfContinuousStates")
            }

            // Co-simulation.
            #[no_mangle]
            pub extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _nvr: usize,
                _order: *const fmi2Integer,
                _value: *const fmi2Real,
            ) -> fmi2Status {
                api::unsupported::<M>(
                    c,
                    "fmi2SetRealInputDerivatives",
                    "canInterpolateInputs is false",
                )
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _nvr: usize,
                _order: *const fmi2Integer,
                _value: *mut fmi2Real,
            ) -> fmi2Status {
                api::unsupported::<M>(
                    c,
                    "fmi2GetRealOutputDerivatives",
                    "maxOutputDerivativeOrder is 0",
                )
            }
            #[no_mangle]
            pub extern "C" fn fmi2DoStep(
                c: fmi2Component,
                t: fmi2Real,
                h: fmi2Real,
                no_set_fmu_state_prior: fmi2Boolean,
            ) -> fmi2Status {
                api::do_step::<M>(c, t, h, no_set_fmu_state_prior)
            }
            #[no_mangle]
            pub extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                api::cancel_step::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Status,
            ) -> fmi2Status {
                api::get_status::<M>(c, kind, value)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                api::get_real_status::<M>(c, kind, value)
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                _kind: fmi2StatusKind,
                _value: *mut fmi2Integer,
            ) -> fmi2Status {
                api::unsupported::<M>(c, "fmi2GetIntegerStatus", "no Integer status kinds")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Boolean,
            ) -> fmi2Status {
                api::get_boolean_status::<M>(c, kind, value)
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                _kind: fmi2StatusKind,
                _value: *mut fmi2String,
            ) -> fmi2Status {
                api::unsupported::<M>(
                    c,
                    "fmi2GetStringStatus",
                    "fmi2DoStep never returns fmi2Pending",
                )
            }
        }
        pub use exports::*;
    };
}
