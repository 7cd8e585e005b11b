//! A stateful fuzzer of the FMI 2.0 C ABI of the packaged FMU (run by `tests/tests/it/fuzz.rs`).
//!
//! A sequence of [`ops::Op`] is run against the real exported functions by a
//! [`harness::Harness`], which keeps a shadow of every instance ([`oracle`]) and checks after
//! every call: a defined status (0..=4, never fmi2Pending nor fmi2Fatal), the status the glue
//! must return where it is certain, the state transition, well-formed log records in the right
//! sink, and after every fmi2Reset a bitwise equal run of a fixed input sequence.

pub mod exec;
pub mod ext;
pub mod fixture;
pub mod harness;
pub mod ops;
pub mod oracle;
pub mod states;
pub mod values;

pub use fixture::Fixture;
pub use harness::{Counts, Harness};
