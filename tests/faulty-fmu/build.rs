//! Compiles the GUID of FaultyStage into the library: a hash of this crate's sources and of the
//! stage it wraps (plant, glue, binding), see [`fmu_export::build`].

use std::path::PathBuf;

fn main() {
    let here = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let root = here.join("../..");
    let folders: Vec<(&str, PathBuf)> = [
        "tests/faulty-fmu/src",
        "model/src",
        "fmu/export/src",
        "fmu/ballscrew-stage/src",
    ]
    .into_iter()
    .map(|dir| (dir, root.join(dir)))
    .collect();
    let guid = fmu_export::build::guid_of_sources(
        "FaultyStage",
        &folders,
        &[("tests/faulty-fmu/build.rs", here.join("build.rs"))],
    );
    println!("cargo:rustc-env=FAULTY_FMU_GUID={guid}");
}
