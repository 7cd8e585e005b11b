//! Generic FMI 3.0 Co-Simulation glue on the same [`crate::fmi2::Model`] and variable table as
//! the FMI 2.0 glue: C types, state machine, argument checks, logging, FMU states,
//! modelDescription.xml. A binding invokes [`export_fmi3!`](crate::export_fmi3) once, beside
//! `export_fmi2!`: one library then serves both FMUs.

pub mod api;
pub mod instance;
pub mod types;
pub mod xml;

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

/// Exports the FMI 3.0 C functions for one [`Model`](crate::fmi2::Model) type, in a module
/// `exports3` (re-exported). Invoke it once, in the model's own `cdylib` crate, beside
/// [`export_fmi2!`](crate::export_fmi2): the names do not clash, so one library serves the
/// FMI 2.0 and the FMI 3.0 FMU.
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        /// The exported FMI 3.0 functions (also callable from Rust through the rlib).
        #[allow(
            non_snake_case,
            clippy::missing_safety_doc,
            clippy::too_many_arguments,
            reason = "FMI 3.0 names and signatures; the safety contract is the FMI 3.0 standard's"
        )]
        pub mod exports3 {
            use $crate::fmi3::api;
            use $crate::fmi3::types::*;
            type M = $model;

            fn me(c: fmi3Instance, func: &str) -> fmi3Status {
                api::unsupported::<M>(c, func, "this FMU is co-simulation only")
            }
            fn clocks(c: fmi3Instance, func: &str) -> fmi3Status {
                api::unsupported::<M>(c, func, "this FMU has no clocks")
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
                api::set_debug_logging::<M>(c, on, n, categories)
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
                api::free_instance::<M>(c)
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
            pub extern "C" fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status {
                api::unsupported::<M>(c, "fmi3EnterEventMode", "hasEventMode is false")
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
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat32(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *mut fmi3Float32,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3Float32>(
                    c,
                    "fmi3GetFloat32",
                    false,
                    "Float32",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat32(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *const fmi3Float32,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3Float32>(
                    c,
                    "fmi3SetFloat32",
                    true,
                    "Float32",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt8(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *mut fmi3Int8,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3Int8>(
                    c,
                    "fmi3GetInt8",
                    false,
                    "Int8",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt8(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *const fmi3Int8,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3Int8>(
                    c,
                    "fmi3SetInt8",
                    true,
                    "Int8",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt8(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *mut fmi3UInt8,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3UInt8>(
                    c,
                    "fmi3GetUInt8",
                    false,
                    "UInt8",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt8(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *const fmi3UInt8,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3UInt8>(
                    c,
                    "fmi3SetUInt8",
                    true,
                    "UInt8",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt16(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *mut fmi3Int16,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3Int16>(
                    c,
                    "fmi3GetInt16",
                    false,
                    "Int16",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt16(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *const fmi3Int16,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3Int16>(
                    c,
                    "fmi3SetInt16",
                    true,
                    "Int16",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt16(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *mut fmi3UInt16,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3UInt16>(
                    c,
                    "fmi3GetUInt16",
                    false,
                    "UInt16",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt16(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *const fmi3UInt16,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3UInt16>(
                    c,
                    "fmi3SetUInt16",
                    true,
                    "UInt16",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt32(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *mut fmi3Int32,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3Int32>(
                    c,
                    "fmi3GetInt32",
                    false,
                    "Int32",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt32(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *const fmi3Int32,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3Int32>(
                    c,
                    "fmi3SetInt32",
                    true,
                    "Int32",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt32(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *mut fmi3UInt32,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3UInt32>(
                    c,
                    "fmi3GetUInt32",
                    false,
                    "UInt32",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt32(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *const fmi3UInt32,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3UInt32>(
                    c,
                    "fmi3SetUInt32",
                    true,
                    "UInt32",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *mut fmi3UInt64,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3UInt64>(
                    c,
                    "fmi3GetUInt64",
                    false,
                    "UInt64",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *const fmi3UInt64,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3UInt64>(
                    c,
                    "fmi3SetUInt64",
                    true,
                    "UInt64",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBoolean(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *mut fmi3Boolean,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3Boolean>(
                    c,
                    "fmi3GetBoolean",
                    false,
                    "Boolean",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBoolean(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *const fmi3Boolean,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3Boolean>(
                    c,
                    "fmi3SetBoolean",
                    true,
                    "Boolean",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetString(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *mut fmi3String,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3String>(
                    c,
                    "fmi3GetString",
                    false,
                    "String",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetString(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *const fmi3String,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3String>(
                    c,
                    "fmi3SetString",
                    true,
                    "String",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBinary(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _sizes: *mut usize,
                values: *mut fmi3Binary,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3Binary>(
                    c,
                    "fmi3GetBinary",
                    false,
                    "Binary",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBinary(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _sizes: *const usize,
                values: *const fmi3Binary,
                n_values: usize,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3Binary>(
                    c,
                    "fmi3SetBinary",
                    true,
                    "Binary",
                    vr,
                    nvr,
                    values,
                    Some(n_values),
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetClock(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *mut fmi3Clock,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3Clock>(
                    c,
                    "fmi3GetClock",
                    false,
                    "Clock",
                    vr,
                    nvr,
                    values,
                    None,
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetClock(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *const fmi3Clock,
            ) -> fmi3Status {
                api::none_of_type::<M, fmi3Clock>(
                    c,
                    "fmi3SetClock",
                    true,
                    "Clock",
                    vr,
                    nvr,
                    values,
                    None,
                )
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetNumberOfVariableDependencies(
                c: fmi3Instance,
                _vr: fmi3ValueReference,
                _n: *mut usize,
            ) -> fmi3Status {
                api::unsupported::<M>(
                    c,
                    "fmi3GetNumberOfVariableDependencies",
                    "providesPerElementDependencies is false",
                )
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetVariableDependencies(
                c: fmi3Instance,
                _dependent: fmi3ValueReference,
                _element_indices_of_dependent: *mut usize,
                _independents: *mut fmi3ValueReference,
                _element_indices_of_independents: *mut usize,
                _kinds: *mut fmi3DependencyKind,
                _n: usize,
            ) -> fmi3Status {
                api::unsupported::<M>(
                    c,
                    "fmi3GetVariableDependencies",
                    "providesPerElementDependencies is false",
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFMUState(
                c: fmi3Instance,
                state: *mut fmi3FMUState,
            ) -> fmi3Status {
                api::get_fmu_state::<M>(c, state)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFMUState(
                c: fmi3Instance,
                state: fmi3FMUState,
            ) -> fmi3Status {
                api::set_fmu_state::<M>(c, state)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeFMUState(
                c: fmi3Instance,
                state: *mut fmi3FMUState,
            ) -> fmi3Status {
                api::free_fmu_state::<M>(c, state)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
                c: fmi3Instance,
                state: fmi3FMUState,
                size: *mut usize,
            ) -> fmi3Status {
                api::serialized_fmu_state_size::<M>(c, state, size)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializeFMUState(
                c: fmi3Instance,
                state: fmi3FMUState,
                bytes: *mut fmi3Byte,
                size: usize,
            ) -> fmi3Status {
                api::serialize_fmu_state::<M>(c, state, bytes, size)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(
                c: fmi3Instance,
                bytes: *const fmi3Byte,
                size: usize,
                state: *mut fmi3FMUState,
            ) -> fmi3Status {
                api::deserialize_fmu_state::<M>(c, bytes, size, state)
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetDirectionalDerivative(
                c: fmi3Instance,
                _unknowns: *const fmi3ValueReference,
                _n_unknowns: usize,
                _knowns: *const fmi3ValueReference,
                _n_knowns: usize,
                _seed: *const fmi3Float64,
                _n_seed: usize,
                _sensitivity: *mut fmi3Float64,
                _n_sensitivity: usize,
            ) -> fmi3Status {
                api::unsupported::<M>(
                    c,
                    "fmi3GetDirectionalDerivative",
                    "providesDirectionalDerivatives is false",
                )
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetAdjointDerivative(
                c: fmi3Instance,
                _unknowns: *const fmi3ValueReference,
                _n_unknowns: usize,
                _knowns: *const fmi3ValueReference,
                _n_knowns: usize,
                _seed: *const fmi3Float64,
                _n_seed: usize,
                _sensitivity: *mut fmi3Float64,
                _n_sensitivity: usize,
            ) -> fmi3Status {
                api::unsupported::<M>(
                    c,
                    "fmi3GetAdjointDerivative",
                    "providesAdjointDerivatives is false",
                )
            }
            #[no_mangle]
            pub extern "C" fn fmi3EnterConfigurationMode(c: fmi3Instance) -> fmi3Status {
                api::unsupported::<M>(
                    c,
                    "fmi3EnterConfigurationMode",
                    "this FMU has no structural parameters",
                )
            }
            #[no_mangle]
            pub extern "C" fn fmi3ExitConfigurationMode(c: fmi3Instance) -> fmi3Status {
                api::unsupported::<M>(
                    c,
                    "fmi3ExitConfigurationMode",
                    "this FMU has no structural parameters",
                )
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetIntervalDecimal(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _intervals: *mut fmi3Float64,
                _qualifiers: *mut fmi3IntervalQualifier,
            ) -> fmi3Status {
                clocks(c, "fmi3GetIntervalDecimal")
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetIntervalFraction(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _counters: *mut fmi3UInt64,
                _resolutions: *mut fmi3UInt64,
                _qualifiers: *mut fmi3IntervalQualifier,
            ) -> fmi3Status {
                clocks(c, "fmi3GetIntervalFraction")
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetShiftDecimal(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _shifts: *mut fmi3Float64,
            ) -> fmi3Status {
                clocks(c, "fmi3GetShiftDecimal")
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetShiftFraction(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _counters: *mut fmi3UInt64,
                _resolutions: *mut fmi3UInt64,
            ) -> fmi3Status {
                clocks(c, "fmi3GetShiftFraction")
            }
            #[no_mangle]
            pub extern "C" fn fmi3SetIntervalDecimal(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _intervals: *const fmi3Float64,
            ) -> fmi3Status {
                clocks(c, "fmi3SetIntervalDecimal")
            }
            #[no_mangle]
            pub extern "C" fn fmi3SetIntervalFraction(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _counters: *const fmi3UInt64,
                _resolutions: *const fmi3UInt64,
            ) -> fmi3Status {
                clocks(c, "fmi3SetIntervalFraction")
            }
            #[no_mangle]
            pub extern "C" fn fmi3SetShiftDecimal(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _shifts: *const fmi3Float64,
            ) -> fmi3Status {
                clocks(c, "fmi3SetShiftDecimal")
            }
            #[no_mangle]
            pub extern "C" fn fmi3SetShiftFraction(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _counters: *const fmi3UInt64,
                _resolutions: *const fmi3UInt64,
            ) -> fmi3Status {
                clocks(c, "fmi3SetShiftFraction")
            }
            #[no_mangle]
            pub extern "C" fn fmi3EvaluateDiscreteStates(c: fmi3Instance) -> fmi3Status {
                api::unsupported::<M>(
                    c,
                    "fmi3EvaluateDiscreteStates",
                    "providesEvaluateDiscreteStates is false",
                )
            }
            #[no_mangle]
            pub extern "C" fn fmi3UpdateDiscreteStates(
                c: fmi3Instance,
                _discrete_states_need_update: *mut fmi3Boolean,
                _terminate_simulation: *mut fmi3Boolean,
                _nominals_changed: *mut fmi3Boolean,
                _values_changed: *mut fmi3Boolean,
                _next_event_time_defined: *mut fmi3Boolean,
                _next_event_time: *mut fmi3Float64,
            ) -> fmi3Status {
                api::unsupported::<M>(c, "fmi3UpdateDiscreteStates", "hasEventMode is false")
            }

            // Model exchange: not provided (the library must still have the symbols).
            #[no_mangle]
            pub extern "C" fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status {
                me(c, "fmi3EnterContinuousTimeMode")
            }
            #[no_mangle]
            pub extern "C" fn fmi3CompletedIntegratorStep(
                c: fmi3Instance,
                _no_set_prior: fmi3Boolean,
                _enter_event_mode: *mut fmi3Boolean,
                _terminate_simulation: *mut fmi3Boolean,
            ) -> fmi3Status {
                me(c, "fmi3CompletedIntegratorStep")
            }
            #[no_mangle]
            pub extern "C" fn fmi3SetTime(c: fmi3Instance, _time: fmi3Float64) -> fmi3Status {
                me(c, "fmi3SetTime")
            }
            #[no_mangle]
            pub extern "C" fn fmi3SetContinuousStates(
                c: fmi3Instance,
                _x: *const fmi3Float64,
                _nx: usize,
            ) -> fmi3Status {
                me(c, "fmi3SetContinuousStates")
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetContinuousStateDerivatives(
                c: fmi3Instance,
                _dx: *mut fmi3Float64,
                _nx: usize,
            ) -> fmi3Status {
                me(c, "fmi3GetContinuousStateDerivatives")
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetEventIndicators(
                c: fmi3Instance,
                _indicators: *mut fmi3Float64,
                _n: usize,
            ) -> fmi3Status {
                me(c, "fmi3GetEventIndicators")
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetContinuousStates(
                c: fmi3Instance,
                _x: *mut fmi3Float64,
                _nx: usize,
            ) -> fmi3Status {
                me(c, "fmi3GetContinuousStates")
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetNominalsOfContinuousStates(
                c: fmi3Instance,
                _nominals: *mut fmi3Float64,
                _nx: usize,
            ) -> fmi3Status {
                me(c, "fmi3GetNominalsOfContinuousStates")
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetNumberOfEventIndicators(
                c: fmi3Instance,
                _n: *mut usize,
            ) -> fmi3Status {
                me(c, "fmi3GetNumberOfEventIndicators")
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetNumberOfContinuousStates(
                c: fmi3Instance,
                _n: *mut usize,
            ) -> fmi3Status {
                me(c, "fmi3GetNumberOfContinuousStates")
            }

            // Co-simulation.
            #[no_mangle]
            pub extern "C" fn fmi3EnterStepMode(c: fmi3Instance) -> fmi3Status {
                api::enter_step_mode::<M>(c)
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetOutputDerivatives(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _orders: *const fmi3Int32,
                _values: *mut fmi3Float64,
                _n_values: usize,
            ) -> fmi3Status {
                api::unsupported::<M>(
                    c,
                    "fmi3GetOutputDerivatives",
                    "maxOutputDerivativeOrder is 0",
                )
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
            #[no_mangle]
            pub extern "C" fn fmi3ActivateModelPartition(
                c: fmi3Instance,
                _clock: fmi3ValueReference,
                _time: fmi3Float64,
            ) -> fmi3Status {
                api::unsupported::<M>(
                    c,
                    "fmi3ActivateModelPartition",
                    "this FMU is co-simulation only",
                )
            }
        }
        pub use exports3::*;
    };
}
