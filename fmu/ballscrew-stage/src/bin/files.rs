//! `ballscrew-stage-files DIR`: writes the files of BallScrewStage.fmu (FMI 2.0 and FMI 3.0)
//! beside its library (both modelDescription.xml, documentation/index.html), for
//! `cargo xtask fmu`.

fn main() -> std::process::ExitCode {
    fmu_export::files::main::<ballscrew_stage::Stage>(
        Some(ballscrew_stage::doc::index_html()),
        true,
    )
}
