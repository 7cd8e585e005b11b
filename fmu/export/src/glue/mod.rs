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
