//! The files of an `.fmu` beside its library, written by a small binary of each model crate
//! (`fn main() { fmu_export::files::main::<MyModel>(docs, fmi3) }`) for the packager: the packager
//! never links a model crate, so two models never meet in one binary.

use std::path::Path;
use std::process::ExitCode;

use crate::model::Model;

/// Name of the file holding the GUID (for the packager's consistency check).
pub const GUID_FILE: &str = "guid.txt";

/// Where the FMI 3.0 modelDescription.xml goes, for a model that also exports FMI 3.0.
pub const FMI3_MODEL_DESCRIPTION: &str = "fmi3/modelDescription.xml";

/// Writes `dir/modelDescription.xml` (FMI 2.0), `dir/guid.txt`, with `fmi3` also
/// [`FMI3_MODEL_DESCRIPTION`], and, when given, `dir/documentation/index.html`.
pub fn write<M: Model>(dir: &Path, documentation: Option<&str>, fmi3: bool) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    std::fs::write(
        dir.join("modelDescription.xml"),
        crate::fmi2::xml::model_description::<M>(),
    )?;
    if fmi3 {
        let path = dir.join(FMI3_MODEL_DESCRIPTION);
        std::fs::create_dir_all(path.parent().expect("a folder"))?;
        std::fs::write(path, crate::fmi3::xml::model_description::<M>())?;
    }
    std::fs::write(dir.join(GUID_FILE), M::GUID)?;
    if let Some(html) = documentation {
        let docs = dir.join("documentation");
        std::fs::create_dir_all(&docs)?;
        std::fs::write(docs.join("index.html"), html)?;
    }
    Ok(())
}

/// `main` of the files binary: `<bin> DIR`. `fmi3`: the library also exports FMI 3.0
/// ([`crate::export_fmi3!`]).
pub fn main<M: Model>(documentation: Option<String>, fmi3: bool) -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [dir] = args.as_slice() else {
        eprintln!("usage: {} DIR", M::MODEL_IDENTIFIER);
        return ExitCode::from(2);
    };
    match write::<M>(Path::new(dir), documentation.as_deref(), fmi3) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!(
                "error: cannot write the files of {} into {dir}: {e}",
                M::MODEL_IDENTIFIER
            );
            ExitCode::FAILURE
        }
    }
}
