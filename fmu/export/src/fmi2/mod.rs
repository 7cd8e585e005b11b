//! The FMI 2.0 Co-Simulation glue: its C types, states and logger ([`instance::Fmi2`] for the
//! shared [`crate::glue`]), the bodies only FMI 2.0 has ([`api`]), its modelDescription.xml
//! ([`xml`]) and FMUs that share one library and differ in their start values ([`starts`]). A
//! binding implements [`crate::model::Model`] and invokes [`export_fmi2!`](crate::export_fmi2)
//! once.

pub mod api;
pub mod instance;
pub mod starts;
pub mod types;
pub mod xml;

pub use instance::Fmi2;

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

/// The getters and setters of the types the model has no variable of, inside
/// [`export_fmi2!`](crate::export_fmi2): `fmi2GetBoolean(*mut fmi2Boolean) get "Boolean";`.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_none_of_type {
    ($($name:ident($value:ty) $dir:ident $type_name:literal;)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: $value,
            ) -> fmi2Status {
                let setter = stringify!($dir) == "set";
                let value = value as *const ();
                api::none_of_type::<M>(c, stringify!($name), setter, $type_name, vr, nvr, value)
            }
        )*
    };
}

/// Exports the FMI 2.0 C functions for one [`Model`](crate::model::Model) type, in a module
/// `exports` (re-exported). Invoke it once, in the model's own `cdylib` crate: a library holds
/// one set of these symbols.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        /// The exported FMI 2.0 functions (also callable from Rust through the rlib).
        #[allow(
            non_snake_case,
            missing_docs,
            clippy::missing_safety_doc,
            reason = "the functions of the FMI 2.0 standard, documented and named there; the safety contract is the standard's"
        )]
        pub mod exports {
            use $crate::fmi2::api;
            use $crate::fmi2::types::*;
            use $crate::glue::modes;
            type M = $model;
            type V = $crate::fmi2::Fmi2;

            fn unsupported(c: fmi2Component, func: &str, why: &'static str) -> fmi2Status {
                $crate::glue::unsupported::<M, V>(c, func, why)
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
                let func = "fmi2SetDebugLogging";
                modes::set_debug_logging::<M, V>(c, func, on != 0, n, categories, true)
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
                $crate::glue::free_instance::<M, V>(c, "fmi2FreeInstance")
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
            $crate::__fmi2_none_of_type! {
                fmi2GetBoolean(*mut fmi2Boolean) get "Boolean";
                fmi2GetString(*mut fmi2String) get "String";
                fmi2SetBoolean(*const fmi2Boolean) set "Boolean";
                fmi2SetString(*const fmi2String) set "String";
            }
            $crate::__fmu_state_functions! {
                fmi2Component => fmi2Status, fmi2FMUstate, fmi2Byte;
                fmi2GetFMUstate,
                fmi2SetFMUstate,
                fmi2FreeFMUstate,
                fmi2SerializedFMUstateSize,
                fmi2SerializeFMUstate,
                fmi2DeSerializeFMUstate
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
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Boolean,
            ) -> fmi2Status {
                api::get_boolean_status::<M>(c, kind, value)
            }

            const ME: &str = "this FMU is co-simulation only";
            const PENDING: &str = "fmi2DoStep never returns fmi2Pending";
            $crate::__unsupported! {
                fmi2Component => fmi2Status;
                fmi2GetDirectionalDerivative(
                    _unknown: *const fmi2ValueReference,
                    _n_unknown: usize,
                    _known: *const fmi2ValueReference,
                    _n_known: usize,
                    _dv_known: *const fmi2Real,
                    _dv_unknown: *mut fmi2Real,
                ) => "providesDirectionalDerivative is false";
                // Model exchange: not provided (the library must still have the symbols).
                fmi2EnterEventMode() => ME;
                fmi2NewDiscreteStates(_info: *mut ::std::ffi::c_void) => ME;
                fmi2EnterContinuousTimeMode() => ME;
                fmi2CompletedIntegratorStep(
                    _no_set_fmu_state_prior: fmi2Boolean,
                    _enter_event_mode: *mut fmi2Boolean,
                    _terminate_simulation: *mut fmi2Boolean,
                ) => ME;
                fmi2SetTime(_time: fmi2Real) => ME;
                fmi2SetContinuousStates(_x: *const fmi2Real, _nx: usize) => ME;
                fmi2GetDerivatives(_dx: *mut fmi2Real, _nx: usize) => ME;
                fmi2GetEventIndicators(_indicators: *mut fmi2Real, _ni: usize) => ME;
                fmi2GetContinuousStates(_x: *mut fmi2Real, _nx: usize) => ME;
                fmi2GetNominalsOfContinuousStates(_x_nominal: *mut fmi2Real, _nx: usize) => ME;
                // Co-simulation.
                fmi2SetRealInputDerivatives(
                    _vr: *const fmi2ValueReference,
                    _nvr: usize,
                    _order: *const fmi2Integer,
                    _value: *const fmi2Real,
                ) => "canInterpolateInputs is false";
                fmi2GetRealOutputDerivatives(
                    _vr: *const fmi2ValueReference,
                    _nvr: usize,
                    _order: *const fmi2Integer,
                    _value: *mut fmi2Real,
                ) => "maxOutputDerivativeOrder is 0";
                fmi2CancelStep() => PENDING;
                fmi2GetIntegerStatus(_kind: fmi2StatusKind, _value: *mut fmi2Integer)
                    => "no Integer status kinds";
                fmi2GetStringStatus(_kind: fmi2StatusKind, _value: *mut fmi2String) => PENDING;
            }
        }
        pub use exports::*;
    };
}
