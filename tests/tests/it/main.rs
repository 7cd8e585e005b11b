//! The cross-tool tests of the packaged FMU, one test binary (`cargo test -p cross-tests`):
//! its raw C ABI, the C ABI under the fuzzer, the `fmi` crate as importer, and the glibc
//! baseline of its libraries.

mod c_abi;
mod fmi_importer;
mod fuzz;
mod glibc;
