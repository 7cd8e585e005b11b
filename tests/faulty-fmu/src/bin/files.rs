//! `faulty-stage-files DIR`: writes modelDescription.xml of FaultyStage.fmu, for
//! `cargo xtask fixtures`.

fn main() -> std::process::ExitCode {
    fmu_export::files::main::<faulty_fmu::FaultyStage>(None, false)
}
