//! The FMI 2.0 C ABI of the packaged shared library, declared here by hand (independent of the
//! exporter's own code), loaded with `libloading` from the unzipped FMU.
//!
//! `fmi2CallbackLogger` is variadic in C. Stable Rust cannot define a variadic function, so the
//! logger is declared with the five fixed arguments only: on x86_64 System V a variadic caller
//! passes the fixed arguments exactly as for a non-variadic callee (it only sets `%al`, which a
//! non-variadic callee ignores), so reading them is sound there. The message may still contain
//! `printf` sequences, which the tests never expand.

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::sync::Mutex;

use fmi::fmi2::import::Fmi2Import;
use fmi::traits::FmiImport;

use crate::{Drive, Sample, Vrs, H};

pub type Component = *mut c_void;
pub type FmuState = *mut c_void;
pub type Status = c_int;

pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;
pub const PENDING: Status = 5;

pub const MODEL_EXCHANGE: c_int = 0;
pub const CO_SIMULATION: c_int = 1;

pub const TRUE: c_int = 1;
pub const FALSE: c_int = 0;

/// `fmi2CallbackLogger` without its variadic tail (see the module documentation).
pub type Logger = unsafe extern "C" fn(
    env: *mut c_void,
    instance_name: *const c_char,
    status: Status,
    category: *const c_char,
    message: *const c_char,
);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Option<Logger>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    pub component_environment: *mut c_void,
}

extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

/// One call of the logger callback.
#[derive(Clone, Debug)]
pub struct LogRecord {
    pub instance: String,
    pub status: Status,
    pub category: String,
    pub message: String,
}

/// What `componentEnvironment` points to: the records of one instance.
#[derive(Default)]
pub struct LogSink(pub Mutex<Vec<LogRecord>>);

unsafe fn lossy(p: *const c_char) -> String {
    if p.is_null() {
        "<NULL>".to_owned()
    } else {
        // SAFETY: the FMU passes NUL-terminated strings.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// The test logger: records every call in the [`LogSink`] that `env` points to. Never panics
/// (a panic cannot cross the C boundary).
///
/// # Safety
/// `env` is NULL or points to a live [`LogSink`]; the strings are NULL or NUL-terminated.
pub unsafe extern "C" fn record_log(
    env: *mut c_void,
    instance_name: *const c_char,
    status: Status,
    category: *const c_char,
    message: *const c_char,
) {
    if env.is_null() {
        return;
    }
    // SAFETY: every env the tests pass is a live `LogSink`.
    let sink = unsafe { &*(env as *const LogSink) };
    let record = unsafe {
        LogRecord {
            instance: lossy(instance_name),
            status,
            category: lossy(category),
            message: lossy(message),
        }
    };
    if let Ok(mut records) = sink.0.lock() {
        records.push(record);
    }
}

/// Callbacks with the recording logger and the C allocator, `env` the given sink.
pub fn callbacks(sink: &LogSink) -> Box<CallbackFunctions> {
    Box::new(CallbackFunctions {
        logger: Some(record_log),
        allocate_memory: Some(calloc),
        free_memory: Some(free),
        step_finished: None,
        component_environment: sink as *const LogSink as *mut c_void,
    })
}

macro_rules! api {
    ($($field:ident: $sym:literal => fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {
        /// The FMI 2.0 functions the tests call, resolved from the shared library.
        pub struct Api {
            $(pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
            _lib: libloading::Library,
        }
        impl Api {
            /// # Safety
            /// Loads and runs the initialisers of the library at `path`.
            pub unsafe fn load(path: &std::path::Path) -> Result<Self, String> {
                let lib = unsafe { libloading::Library::new(path) }
                    .map_err(|e| format!("cannot load {}: {e}", path.display()))?;
                $(
                    let $field = unsafe {
                        *lib.get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>($sym)
                            .map_err(|e| format!("missing symbol {}: {e}", $sym))?
                    };
                )*
                Ok(Api { $($field,)* _lib: lib })
            }
        }
    };
}

api! {
    get_version: "fmi2GetVersion" => fn() -> *const c_char;
    get_types_platform: "fmi2GetTypesPlatform" => fn() -> *const c_char;
    instantiate: "fmi2Instantiate" => fn(
        *const c_char, c_int, *const c_char, *const c_char, *const CallbackFunctions, c_int, c_int
    ) -> Component;
    free_instance: "fmi2FreeInstance" => fn(Component);
    set_debug_logging: "fmi2SetDebugLogging" => fn(Component, c_int, usize, *const *const c_char) -> Status;
    setup_experiment: "fmi2SetupExperiment" => fn(Component, c_int, f64, f64, c_int, f64) -> Status;
    enter_initialization_mode: "fmi2EnterInitializationMode" => fn(Component) -> Status;
    exit_initialization_mode: "fmi2ExitInitializationMode" => fn(Component) -> Status;
    terminate: "fmi2Terminate" => fn(Component) -> Status;
    reset: "fmi2Reset" => fn(Component) -> Status;
    get_real: "fmi2GetReal" => fn(Component, *const u32, usize, *mut f64) -> Status;
    get_integer: "fmi2GetInteger" => fn(Component, *const u32, usize, *mut c_int) -> Status;
    set_real: "fmi2SetReal" => fn(Component, *const u32, usize, *const f64) -> Status;
    set_integer: "fmi2SetInteger" => fn(Component, *const u32, usize, *const c_int) -> Status;
    get_fmu_state: "fmi2GetFMUstate" => fn(Component, *mut FmuState) -> Status;
    set_fmu_state: "fmi2SetFMUstate" => fn(Component, FmuState) -> Status;
    free_fmu_state: "fmi2FreeFMUstate" => fn(Component, *mut FmuState) -> Status;
    serialized_fmu_state_size: "fmi2SerializedFMUstateSize" => fn(Component, FmuState, *mut usize) -> Status;
    serialize_fmu_state: "fmi2SerializeFMUstate" => fn(Component, FmuState, *mut c_char, usize) -> Status;
    de_serialize_fmu_state: "fmi2DeSerializeFMUstate" => fn(Component, *const c_char, usize, *mut FmuState) -> Status;
    do_step: "fmi2DoStep" => fn(Component, f64, f64, c_int) -> Status;
    cancel_step: "fmi2CancelStep" => fn(Component) -> Status;
    get_status: "fmi2GetStatus" => fn(Component, c_int, *mut Status) -> Status;
}

/// Every function of the FMI 2.0 common and co-simulation interfaces (fmpy binds them all when
/// it loads the library: a single missing one and the FMU does not load there).
pub const ALL_CS_SYMBOLS: &[&str] = &[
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

/// The packaged FMU, unzipped (by the `fmi` crate's importer), its library loaded by hand.
pub struct Loaded {
    pub import: Fmi2Import,
    pub api: Api,
    pub vrs: Vrs,
    pub guid: CString,
    pub resource_uri: CString,
    pub lib_path: std::path::PathBuf,
}

impl Loaded {
    pub fn new() -> Self {
        let import = crate::import_fmu();
        let md = fmi::traits::FmiImport::model_description(&import);
        let vrs = Vrs::from_md(md);
        let guid = CString::new(md.guid.clone()).unwrap();
        let lib_path = import
            .archive_path()
            .join("binaries")
            .join("linux64")
            .join("BallScrewStage.so");
        assert!(
            lib_path.is_file(),
            "binaries/linux64/BallScrewStage.so missing from the FMU"
        );
        // SAFETY: the library is the FMU under test.
        let api = unsafe { Api::load(&lib_path) }.unwrap_or_else(|e| panic!("{e}"));
        let resource_uri = CString::new(import.canonical_resource_path_string()).unwrap();
        Loaded {
            import,
            api,
            vrs,
            guid,
            resource_uri,
            lib_path,
        }
    }

    /// A co-simulation instance with the recording logger; panics if instantiation fails.
    pub fn instance(&self, name: &str, logging_on: bool) -> Instance<'_> {
        Instance::new(self, name, logging_on).expect("fmi2Instantiate returned NULL")
    }
}

impl Default for Loaded {
    fn default() -> Self {
        Self::new()
    }
}

/// One FMU instance, freed on drop, with its own log sink.
pub struct Instance<'a> {
    pub fmu: &'a Loaded,
    pub c: Component,
    pub name: String,
    sink: Box<LogSink>,
    _callbacks: Box<CallbackFunctions>,
}

impl<'a> Instance<'a> {
    pub fn new(fmu: &'a Loaded, name: &str, logging_on: bool) -> Option<Self> {
        let sink = Box::<LogSink>::default();
        let callbacks = callbacks(&sink);
        let cname = CString::new(name).unwrap();
        // SAFETY: valid strings and callbacks that outlive the instance.
        let c = unsafe {
            (fmu.api.instantiate)(
                cname.as_ptr(),
                CO_SIMULATION,
                fmu.guid.as_ptr(),
                fmu.resource_uri.as_ptr(),
                &*callbacks,
                FALSE,
                logging_on as c_int,
            )
        };
        if c.is_null() {
            return None;
        }
        Some(Instance {
            fmu,
            c,
            name: name.to_owned(),
            sink,
            _callbacks: callbacks,
        })
    }

    pub fn api(&self) -> &'a Api {
        &self.fmu.api
    }

    pub fn vrs(&self) -> Vrs {
        self.fmu.vrs
    }

    /// Removes and returns what was logged so far.
    pub fn take_logs(&self) -> Vec<LogRecord> {
        std::mem::take(&mut *self.sink.0.lock().unwrap())
    }

    /// Asserts `status` is fmi2Error and that the FMU logged an error carrying this instance's
    /// name through the callback since the last call; clears the log.
    pub fn expect_error(&self, status: Status, what: &str) {
        let logs = self.take_logs();
        assert_eq!(
            status, ERROR,
            "{what}: expected fmi2Error (3), got {status}; log: {logs:?}"
        );
        assert!(
            logs.iter()
                .any(|r| r.status == ERROR && r.instance == self.name && !r.message.is_empty()),
            "{what}: no fmi2Error message carrying the instance name `{}` was logged; log: {logs:?}",
            self.name
        );
    }

    pub fn setup(&self) -> Status {
        unsafe { (self.api().setup_experiment)(self.c, FALSE, 0.0, 0.0, TRUE, 3.0) }
    }
    pub fn enter_init(&self) -> Status {
        unsafe { (self.api().enter_initialization_mode)(self.c) }
    }
    pub fn exit_init(&self) -> Status {
        unsafe { (self.api().exit_initialization_mode)(self.c) }
    }
    pub fn reset(&self) -> Status {
        unsafe { (self.api().reset)(self.c) }
    }
    pub fn terminate(&self) -> Status {
        unsafe { (self.api().terminate)(self.c) }
    }

    /// setupExperiment(0, stop 3 s), enter and exit initialization: all must return fmi2OK.
    pub fn init(&self) {
        assert_eq!(self.setup(), OK, "fmi2SetupExperiment");
        assert_eq!(self.enter_init(), OK, "fmi2EnterInitializationMode");
        assert_eq!(self.exit_init(), OK, "fmi2ExitInitializationMode");
    }

    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> Status {
        assert_eq!(vrs.len(), values.len());
        unsafe { (self.api().set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    pub fn set_integer(&self, vrs: &[u32], values: &[c_int]) -> Status {
        assert_eq!(vrs.len(), values.len());
        unsafe { (self.api().set_integer)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    pub fn get_real(&self, vrs: &[u32]) -> (Status, Vec<f64>) {
        let mut values = vec![f64::NAN; vrs.len()];
        let status =
            unsafe { (self.api().get_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        (status, values)
    }
    pub fn get_integer(&self, vrs: &[u32]) -> (Status, Vec<c_int>) {
        let mut values = vec![-12345; vrs.len()];
        let status = unsafe {
            (self.api().get_integer)(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        };
        (status, values)
    }
    pub fn do_step(&self, t: f64, h: f64) -> Status {
        unsafe { (self.api().do_step)(self.c, t, h, TRUE) }
    }

    /// The outputs x, v, T_f (asserting fmi2OK).
    pub fn outputs(&self) -> Sample {
        let (status, v) = self.get_real(&self.vrs().outputs());
        assert_eq!(status, OK, "fmi2GetReal of the outputs");
        Sample::from_array([v[0], v[1], v[2]])
    }

    /// Steps k0..k1 at the protocol's communication points (t = k Ts) with the inputs of
    /// `drive`, returning the outputs after each step.
    pub fn run(&self, drive: Drive, k0: usize, k1: usize) -> Vec<Sample> {
        let vrs = self.vrs();
        (k0..k1)
            .map(|k| {
                let status = self.set_real(&[vrs.i, vrs.t_ext], &[drive.i(k), drive.t_ext(k)]);
                assert_eq!(status, OK, "fmi2SetReal of the inputs at step {k}");
                let status = self.do_step(crate::t_k(k), H);
                assert_eq!(status, OK, "fmi2DoStep at step {k}");
                self.outputs()
            })
            .collect()
    }

    /// The outputs now, then [`Instance::run`] over 0..n: samples 0..=n, as [`crate::reference`].
    pub fn trajectory(&self, drive: Drive, n: usize) -> Vec<Sample> {
        let mut out = vec![self.outputs()];
        out.extend(self.run(drive, 0, n));
        out
    }

    pub fn get_state(&self) -> FmuState {
        let mut s: FmuState = std::ptr::null_mut();
        let status = unsafe { (self.api().get_fmu_state)(self.c, &mut s) };
        assert_eq!(status, OK, "fmi2GetFMUstate");
        assert!(!s.is_null(), "fmi2GetFMUstate gave a NULL state");
        s
    }

    // `s` is an opaque handle of the FMU, passed back to it, never dereferenced here.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn serialize(&self, s: FmuState) -> Vec<u8> {
        let mut size = 0usize;
        let status = unsafe { (self.api().serialized_fmu_state_size)(self.c, s, &mut size) };
        assert_eq!(status, OK, "fmi2SerializedFMUstateSize");
        assert!(size > 0, "serialized size 0");
        let mut bytes = vec![0u8; size];
        let status = unsafe {
            (self.api().serialize_fmu_state)(self.c, s, bytes.as_mut_ptr() as *mut c_char, size)
        };
        assert_eq!(status, OK, "fmi2SerializeFMUstate");
        bytes
    }

    /// fmi2DeSerializeFMUstate of `bytes`: the status and the state (NULL unless OK).
    pub fn deserialize(&self, bytes: &[u8]) -> (Status, FmuState) {
        let mut s: FmuState = std::ptr::null_mut();
        let status = unsafe {
            (self.api().de_serialize_fmu_state)(
                self.c,
                bytes.as_ptr() as *const c_char,
                bytes.len(),
                &mut s,
            )
        };
        (status, s)
    }

    pub fn free_state(&self, mut s: FmuState) {
        let status = unsafe { (self.api().free_fmu_state)(self.c, &mut s) };
        assert_eq!(status, OK, "fmi2FreeFMUstate");
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        // SAFETY: `c` came from fmi2Instantiate and is freed once.
        unsafe { (self.fmu.api.free_instance)(self.c) }
    }
}
