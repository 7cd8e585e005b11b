//! What the FMI 2.0 and the FMI 3.0 glue share: the instance behind a C handle, the rules every
//! call follows (`catch_unwind`, the state machine, logging), the argument checks, the
//! table-driven setters, the step checks and the FMU-state functions. Each version names its
//! C types, states and logger in a [`Version`] and keeps only what differs in its own `api`.
//!
//! Rules: every body runs inside `catch_unwind` (a panic returns the Fatal status and never
//! unwinds into the master). A call in a state that does not allow it logs "illegal call
//! sequence". An Error puts the instance in the error state (only getters, the FMU-state
//! functions, Reset and FreeInstance work then: a master may restart from a stored state, which
//! puts the instance back into the state the snapshot was taken in), except for rejected queries
//! of unsupported functions ([`Fail::Reject`]), which leave it as it was. Every error is logged,
//! with the instance name and environment.

pub mod args;
pub mod call;
pub mod fail;
pub mod instance;
pub mod modes;
pub mod state;
pub mod table;
pub mod version;

pub use call::{call, free_instance, log_event, unsupported, ANY};
pub use fail::{Fail, GlueError};
pub use instance::Instance;
pub use version::Version;

/// The functions this FMU does not support, inside an export macro that defines
/// `fn unsupported(c, func, why) -> Status`: `name(_arg: Type, ...) => "why";` gives an
/// `extern "C"` function that logs `name: not supported: why` and returns the Error status,
/// the instance unchanged.
#[doc(hidden)]
#[macro_export]
macro_rules! __unsupported {
    ($handle:ty => $status:ty; $($name:ident($($arg:ident: $ty:ty),* $(,)?) => $why:expr;)*) => {
        $(
            #[no_mangle]
            pub extern "C" fn $name(c: $handle, $($arg: $ty),*) -> $status {
                unsupported(c, stringify!($name), $why)
            }
        )*
    };
}

/// The six FMU-state functions inside an export macro (with `M` and `V` in scope), on
/// [`state`]: `Handle => Status, State, Byte; GetFMUstate, SetFMUstate, FreeFMUstate,
/// SerializedFMUstateSize, SerializeFMUstate, DeSerializeFMUstate` (the names of the version).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmu_state_functions {
    ($handle:ty => $status:ty, $state:ty, $byte:ty;
     $get:ident, $set:ident, $free:ident, $size:ident, $serialize:ident, $deserialize:ident) => {
        #[no_mangle]
        pub unsafe extern "C" fn $get(c: $handle, s: *mut $state) -> $status {
            $crate::glue::state::get_fmu_state::<M, V>(c, stringify!($get), s)
        }
        #[no_mangle]
        pub unsafe extern "C" fn $set(c: $handle, s: $state) -> $status {
            $crate::glue::state::set_fmu_state::<M, V>(c, stringify!($set), s)
        }
        #[no_mangle]
        pub unsafe extern "C" fn $free(c: $handle, s: *mut $state) -> $status {
            $crate::glue::state::free_fmu_state::<M, V>(c, stringify!($free), s)
        }
        #[no_mangle]
        pub unsafe extern "C" fn $size(c: $handle, s: $state, size: *mut usize) -> $status {
            $crate::glue::state::serialized_size::<M, V>(c, stringify!($size), s, size)
        }
        #[no_mangle]
        pub unsafe extern "C" fn $serialize(
            c: $handle,
            s: $state,
            bytes: *mut $byte,
            size: usize,
        ) -> $status {
            let bytes = bytes as *mut u8;
            $crate::glue::state::serialize::<M, V>(c, stringify!($serialize), s, bytes, size)
        }
        #[no_mangle]
        pub unsafe extern "C" fn $deserialize(
            c: $handle,
            bytes: *const $byte,
            size: usize,
            s: *mut $state,
        ) -> $status {
            let bytes = bytes as *const u8;
            $crate::glue::state::deserialize::<M, V>(c, stringify!($deserialize), bytes, size, s)
        }
    };
}
