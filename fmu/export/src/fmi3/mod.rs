//! The FMI 3.0 Co-Simulation glue on the same [`Model`] and variable table as the FMI 2.0 one:
//! its C types, states and logger ([`instance::Fmi3`] for the shared [`crate::glue`]), the
//! bodies only FMI 3.0 has ([`api`]) and its modelDescription.xml ([`xml`]). A binding invokes
//! [`export_fmi3!`](crate::export_fmi3) once, beside `export_fmi2!`: one library then serves
//! both FMUs.

pub mod api;
pub mod instance;
pub mod types;
pub mod xml;

pub use instance::Fmi3;

use crate::model::Model;

/// The value reference of the independent variable `time`: one past the table's largest.
pub fn time_vr<M: Model>() -> u32 {
    M::variables()
        .iter()
        .map(|v| v.vr)
        .max()
        .map_or(0, |m| m + 1)
}

/// Every function of the FMI 3.0 standard: each is exported, since importers such as fmpy bind
/// them all when they load the library.
pub const FUNCTIONS: [&str; 75] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

/// The getters and setters of the types the model has no variable of, inside
/// [`export_fmi3!`](crate::export_fmi3): `fmi3GetInt8(*mut fmi3Int8) get "Int8";`, with
/// `[sizes: *mut usize]` before the values for Binary, and `@clock` for a Clock (no `nValues`).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_none_of_type {
    (@fn $name:ident $([$sizes:ident: $sizes_ty:ty])? ($values:ty) $dir:ident $ty:literal) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            $($sizes: $sizes_ty,)?
            values: $values,
            n_values: usize,
        ) -> fmi3Status {
            let setter = stringify!($dir) == "set";
            let values = values as *const ();
            let n = Some(n_values);
            api::none_of_type::<M>(c, stringify!($name), setter, $ty, vr, nvr, values, n)
        }
    };
    (@clock $name:ident($values:ty) $dir:ident) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            values: $values,
        ) -> fmi3Status {
            let setter = stringify!($dir) == "set";
            let values = values as *const ();
            api::none_of_type::<M>(c, stringify!($name), setter, "Clock", vr, nvr, values, None)
        }
    };
    ($($name:ident $([$sizes:ident: $sizes_ty:ty])? ($values:ty) $dir:ident $ty:literal;)*) => {
        $($crate::__fmi3_none_of_type!(@fn $name $([$sizes: $sizes_ty])? ($values) $dir $ty);)*
    };
}

/// Exports the FMI 3.0 C functions for one [`Model`] type, in a module `exports3`
/// (re-exported). Invoke it once, in the model's own `cdylib` crate, beside
/// [`export_fmi2!`](crate::export_fmi2): the names do not clash, so one library serves the
/// FMI 2.0 and the FMI 3.0 FMU.
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        /// The exported FMI 3.0 functions (also callable from Rust through the rlib).
        #[allow(
            non_snake_case,
            missing_docs,
            clippy::missing_safety_doc,
            clippy::too_many_arguments,
            reason = "the functions of the FMI 3.0 standard, documented, named and typed there; the safety contract is the standard's"
        )]
        pub mod exports3 {
            use $crate::fmi3::api;
            use $crate::fmi3::types::*;
            use $crate::glue::modes;
            type M = $model;
            type V = $crate::fmi3::Fmi3;

            fn unsupported(c: fmi3Instance, func: &str, why: &'static str) -> fmi3Status {
                $crate::glue::unsupported::<M, V>(c, func, why)
            }

            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const fmi3Char {
                api::static_str(api::VERSION)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetDebugLogging(
                c: fmi3Instance,
                on: fmi3Boolean,
                n: usize,
                categories: *const fmi3String,
            ) -> fmi3Status {
                let func = "fmi3SetDebugLogging";
                modes::set_debug_logging::<M, V>(c, func, on != 0, n, categories, false)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                name: fmi3String,
                _token: fmi3String,
                _resources: fmi3String,
                _visible: fmi3Boolean,
                _logging_on: fmi3Boolean,
                env: fmi3InstanceEnvironment,
                logger: fmi3LogMessageCallback,
            ) -> fmi3Instance {
                api::instantiate_other::<M>("fmi3InstantiateModelExchange", name, env, logger)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                name: fmi3String,
                token: fmi3String,
                resources: fmi3String,
                visible: fmi3Boolean,
                logging_on: fmi3Boolean,
                event_mode_used: fmi3Boolean,
                early_return_allowed: fmi3Boolean,
                required: *const fmi3ValueReference,
                n_required: usize,
                env: fmi3InstanceEnvironment,
                logger: fmi3LogMessageCallback,
                intermediate: fmi3IntermediateUpdateCallback,
            ) -> fmi3Instance {
                api::instantiate_co_simulation::<M>(
                    name,
                    token,
                    resources,
                    visible,
                    logging_on,
                    event_mode_used,
                    early_return_allowed,
                    required,
                    n_required,
                    env,
                    logger,
                    intermediate,
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                name: fmi3String,
                _token: fmi3String,
                _resources: fmi3String,
                _visible: fmi3Boolean,
                _logging_on: fmi3Boolean,
                env: fmi3InstanceEnvironment,
                logger: fmi3LogMessageCallback,
                _clock_update: fmi3ClockUpdateCallback,
                _lock: fmi3LockPreemptionCallback,
                _unlock: fmi3UnlockPreemptionCallback,
            ) -> fmi3Instance {
                api::instantiate_other::<M>("fmi3InstantiateScheduledExecution", name, env, logger)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeInstance(c: fmi3Instance) {
                $crate::glue::free_instance::<M, V>(c, "fmi3FreeInstance")
            }
            #[no_mangle]
            pub extern "C" fn fmi3EnterInitializationMode(
                c: fmi3Instance,
                tolerance_defined: fmi3Boolean,
                tolerance: fmi3Float64,
                start_time: fmi3Float64,
                stop_time_defined: fmi3Boolean,
                stop_time: fmi3Float64,
            ) -> fmi3Status {
                api::enter_initialization_mode::<M>(
                    c,
                    tolerance_defined,
                    tolerance,
                    start_time,
                    stop_time_defined,
                    stop_time,
                )
            }
            #[no_mangle]
            pub extern "C" fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status {
                api::exit_initialization_mode::<M>(c)
            }
            #[no_mangle]
            pub extern "C" fn fmi3Terminate(c: fmi3Instance) -> fmi3Status {
                api::terminate::<M>(c)
            }
            #[no_mangle]
            pub extern "C" fn fmi3Reset(c: fmi3Instance) -> fmi3Status {
                api::reset::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *mut fmi3Float64,
                n_values: usize,
            ) -> fmi3Status {
                api::get_float64::<M>(c, vr, nvr, values, n_values)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *mut fmi3Int64,
                n_values: usize,
            ) -> fmi3Status {
                api::get_int64::<M>(c, vr, nvr, values, n_values)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *const fmi3Float64,
                n_values: usize,
            ) -> fmi3Status {
                api::set_float64::<M>(c, vr, nvr, values, n_values)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *const fmi3Int64,
                n_values: usize,
            ) -> fmi3Status {
                api::set_int64::<M>(c, vr, nvr, values, n_values)
            }
            $crate::__fmi3_none_of_type! {
                fmi3GetFloat32(*mut fmi3Float32) get "Float32";
                fmi3SetFloat32(*const fmi3Float32) set "Float32";
                fmi3GetInt8(*mut fmi3Int8) get "Int8";
                fmi3SetInt8(*const fmi3Int8) set "Int8";
                fmi3GetUInt8(*mut fmi3UInt8) get "UInt8";
                fmi3SetUInt8(*const fmi3UInt8) set "UInt8";
                fmi3GetInt16(*mut fmi3Int16) get "Int16";
                fmi3SetInt16(*const fmi3Int16) set "Int16";
                fmi3GetUInt16(*mut fmi3UInt16) get "UInt16";
                fmi3SetUInt16(*const fmi3UInt16) set "UInt16";
                fmi3GetInt32(*mut fmi3Int32) get "Int32";
                fmi3SetInt32(*const fmi3Int32) set "Int32";
                fmi3GetUInt32(*mut fmi3UInt32) get "UInt32";
                fmi3SetUInt32(*const fmi3UInt32) set "UInt32";
                fmi3GetUInt64(*mut fmi3UInt64) get "UInt64";
                fmi3SetUInt64(*const fmi3UInt64) set "UInt64";
                fmi3GetBoolean(*mut fmi3Boolean) get "Boolean";
                fmi3SetBoolean(*const fmi3Boolean) set "Boolean";
                fmi3GetString(*mut fmi3String) get "String";
                fmi3SetString(*const fmi3String) set "String";
                fmi3GetBinary[_value_sizes: *mut usize](*mut fmi3Binary) get "Binary";
                fmi3SetBinary[_sizes: *const usize](*const fmi3Binary) set "Binary";
            }
            $crate::__fmi3_none_of_type!(@clock fmi3GetClock(*mut fmi3Clock) get);
            $crate::__fmi3_none_of_type!(@clock fmi3SetClock(*const fmi3Clock) set);
            $crate::__fmu_state_functions! {
                fmi3Instance => fmi3Status, fmi3FMUState, fmi3Byte;
                fmi3GetFMUState,
                fmi3SetFMUState,
                fmi3FreeFMUState,
                fmi3SerializedFMUStateSize,
                fmi3SerializeFMUState,
                fmi3DeserializeFMUState
            }
            #[no_mangle]
            pub extern "C" fn fmi3EnterStepMode(c: fmi3Instance) -> fmi3Status {
                api::enter_step_mode::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DoStep(
                c: fmi3Instance,
                t: fmi3Float64,
                h: fmi3Float64,
                no_set_prior: fmi3Boolean,
                event_handling_needed: *mut fmi3Boolean,
                terminate_simulation: *mut fmi3Boolean,
                early_return: *mut fmi3Boolean,
                last_successful_time: *mut fmi3Float64,
            ) -> fmi3Status {
                api::do_step::<M>(
                    c,
                    t,
                    h,
                    no_set_prior,
                    event_handling_needed,
                    terminate_simulation,
                    early_return,
                    last_successful_time,
                )
            }

            const ME: &str = "this FMU is co-simulation only";
            const CLOCKS: &str = "this FMU has no clocks";
            const NO_EVENT_MODE: &str = "hasEventMode is false";
            const NO_STRUCTURAL: &str = "this FMU has no structural parameters";
            const NO_DEPENDENCIES: &str = "providesPerElementDependencies is false";
            $crate::__unsupported! {
                fmi3Instance => fmi3Status;
                fmi3EnterEventMode() => NO_EVENT_MODE;
                fmi3GetNumberOfVariableDependencies(
                    _vr: fmi3ValueReference,
                    _n: *mut usize,
                ) => NO_DEPENDENCIES;
                fmi3GetVariableDependencies(
                    _dependent: fmi3ValueReference,
                    _element_indices_of_dependent: *mut usize,
                    _independents: *mut fmi3ValueReference,
                    _element_indices_of_independents: *mut usize,
                    _kinds: *mut fmi3DependencyKind,
                    _n: usize,
                ) => NO_DEPENDENCIES;
                fmi3GetDirectionalDerivative(
                    _unknowns: *const fmi3ValueReference,
                    _n_unknowns: usize,
                    _knowns: *const fmi3ValueReference,
                    _n_knowns: usize,
                    _seed: *const fmi3Float64,
                    _n_seed: usize,
                    _sensitivity: *mut fmi3Float64,
                    _n_sensitivity: usize,
                ) => "providesDirectionalDerivatives is false";
                fmi3GetAdjointDerivative(
                    _unknowns: *const fmi3ValueReference,
                    _n_unknowns: usize,
                    _knowns: *const fmi3ValueReference,
                    _n_knowns: usize,
                    _seed: *const fmi3Float64,
                    _n_seed: usize,
                    _sensitivity: *mut fmi3Float64,
                    _n_sensitivity: usize,
                ) => "providesAdjointDerivatives is false";
                fmi3EnterConfigurationMode() => NO_STRUCTURAL;
                fmi3ExitConfigurationMode() => NO_STRUCTURAL;
                fmi3GetIntervalDecimal(
                    _vr: *const fmi3ValueReference,
                    _nvr: usize,
                    _intervals: *mut fmi3Float64,
                    _qualifiers: *mut fmi3IntervalQualifier,
                ) => CLOCKS;
                fmi3GetIntervalFraction(
                    _vr: *const fmi3ValueReference,
                    _nvr: usize,
                    _counters: *mut fmi3UInt64,
                    _resolutions: *mut fmi3UInt64,
                    _qualifiers: *mut fmi3IntervalQualifier,
                ) => CLOCKS;
                fmi3GetShiftDecimal(
                    _vr: *const fmi3ValueReference,
                    _nvr: usize,
                    _shifts: *mut fmi3Float64,
                ) => CLOCKS;
                fmi3GetShiftFraction(
                    _vr: *const fmi3ValueReference,
                    _nvr: usize,
                    _counters: *mut fmi3UInt64,
                    _resolutions: *mut fmi3UInt64,
                ) => CLOCKS;
                fmi3SetIntervalDecimal(
                    _vr: *const fmi3ValueReference,
                    _nvr: usize,
                    _intervals: *const fmi3Float64,
                ) => CLOCKS;
                fmi3SetIntervalFraction(
                    _vr: *const fmi3ValueReference,
                    _nvr: usize,
                    _counters: *const fmi3UInt64,
                    _resolutions: *const fmi3UInt64,
                ) => CLOCKS;
                fmi3SetShiftDecimal(
                    _vr: *const fmi3ValueReference,
                    _nvr: usize,
                    _shifts: *const fmi3Float64,
                ) => CLOCKS;
                fmi3SetShiftFraction(
                    _vr: *const fmi3ValueReference,
                    _nvr: usize,
                    _counters: *const fmi3UInt64,
                    _resolutions: *const fmi3UInt64,
                ) => CLOCKS;
                fmi3EvaluateDiscreteStates() => "providesEvaluateDiscreteStates is false";
                fmi3UpdateDiscreteStates(
                    _discrete_states_need_update: *mut fmi3Boolean,
                    _terminate_simulation: *mut fmi3Boolean,
                    _nominals_changed: *mut fmi3Boolean,
                    _values_changed: *mut fmi3Boolean,
                    _next_event_time_defined: *mut fmi3Boolean,
                    _next_event_time: *mut fmi3Float64,
                ) => NO_EVENT_MODE;
                // Model exchange: not provided (the library must still have the symbols).
                fmi3EnterContinuousTimeMode() => ME;
                fmi3CompletedIntegratorStep(
                    _no_set_prior: fmi3Boolean,
                    _enter_event_mode: *mut fmi3Boolean,
                    _terminate_simulation: *mut fmi3Boolean,
                ) => ME;
                fmi3SetTime(_time: fmi3Float64) => ME;
                fmi3SetContinuousStates(_x: *const fmi3Float64, _nx: usize) => ME;
                fmi3GetContinuousStateDerivatives(_dx: *mut fmi3Float64, _nx: usize) => ME;
                fmi3GetEventIndicators(_indicators: *mut fmi3Float64, _n: usize) => ME;
                fmi3GetContinuousStates(_x: *mut fmi3Float64, _nx: usize) => ME;
                fmi3GetNominalsOfContinuousStates(_nominals: *mut fmi3Float64, _nx: usize) => ME;
                fmi3GetNumberOfEventIndicators(_n: *mut usize) => ME;
                fmi3GetNumberOfContinuousStates(_n: *mut usize) => ME;
                // Co-simulation.
                fmi3GetOutputDerivatives(
                    _vr: *const fmi3ValueReference,
                    _nvr: usize,
                    _orders: *const fmi3Int32,
                    _values: *mut fmi3Float64,
                    _n_values: usize,
                ) => "maxOutputDerivativeOrder is 0";
                fmi3ActivateModelPartition(_clock: fmi3ValueReference, _time: fmi3Float64) => ME;
            }
        }
        pub use exports3::*;
    };
}
