//! Test-only FMUs built on the same FMI glue (packaged by `cargo xtask fixtures`).

use crate::package::FmuSpec;

/// Every fixture FMU.
pub fn specs() -> Vec<FmuSpec> {
    vec![faulty_stage()]
}

/// `FaultyStage.fmu`: the stage with an injected fault (tests/faulty-fmu), for the learner's
/// fault tests (solver/pilc/tests/it/fmu_faults.rs).
fn faulty_stage() -> FmuSpec {
    FmuSpec {
        package: "faulty-fmu",
        lib_stem: "faulty_fmu",
        files_bin: "faulty-stage-files",
        model_identifier: "FaultyStage",
        out_folder: "fmu/fixtures",
        extra: &[],
    }
}
