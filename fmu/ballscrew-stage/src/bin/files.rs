//! `ballscrew-stage-files DIR`: writes the files of BallScrewStage.fmu beside its library
//! (modelDescription.xml, documentation/index.html), for `cargo xtask fmu`.

fn main() -> std::process::ExitCode {
    fmu_export::files::main::<ballscrew_stage::Stage>(Some(ballscrew_stage::doc::index_html()))
}
