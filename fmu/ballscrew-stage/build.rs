//! Compiles the GUID into the library: a hash of the plant (`model/src`), the FMI glue
//! (`fmu/export/src`) and this crate (`src`, this file), see [`fmu_export::build`].

use std::path::PathBuf;

fn main() {
    let here = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let guid = fmu_export::build::guid_of_sources(
        "BallScrewStage",
        &[
            ("model/src", here.join("../../model/src")),
            ("fmu/export/src", here.join("../export/src")),
            ("fmu/ballscrew-stage/src", here.join("src")),
        ],
        &[("fmu/ballscrew-stage/build.rs", here.join("build.rs"))],
    );
    println!("cargo:rustc-env=BALLSCREW_STAGE_GUID={guid}");
}
