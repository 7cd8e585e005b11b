//! Compiles the GUID into the library: a hash of the FMI glue (`fmu/export/src`) and this crate
//! (`src`, this file), see [`fmu_export::build`]. It is the GUID of the generic FMU; an FMU with
//! other start values (`pilc export --fmu`) has one derived from it and them.

use std::path::PathBuf;

fn main() {
    let here = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let guid = fmu_export::build::guid_of_sources(
        "PilcController",
        &[
            ("fmu/export/src", here.join("../export/src")),
            ("fmu/pilc-controller/src", here.join("src")),
        ],
        &[("fmu/pilc-controller/build.rs", here.join("build.rs"))],
    );
    println!("cargo:rustc-env=PILC_CONTROLLER_GUID={guid}");
}
