//! `pilc-controller-files DIR`: writes the files of PilcController.fmu beside its library
//! (modelDescription.xml, documentation/index.html), for `cargo xtask fmu`.

fn main() -> std::process::ExitCode {
    fmu_export::files::main::<pilc_controller::Controller>(
        Some(pilc_controller::controller::index_html()),
        false,
    )
}
