//! The integration tests of the `pilc` crate, one binary (`cargo test -p pilc --test it`), a
//! module per subject. Tests that need a packaged FMU or a fixture find it through [`common`].

mod common;

mod bases;
mod claims;
mod config_examples;
mod experiment;
mod faults;
mod fmu_faults;
mod fmu_load;
mod fmu_plant;
mod golden;
mod hybrid_goals;
mod identify;
mod least_squares;
mod measured_convergence;
mod own_axis;
mod parallel;
mod run_folder;
mod session;
mod summary_schema;
mod sweep;
