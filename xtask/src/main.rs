//! Project tasks:
//! - `cargo xtask fmu`: builds ballscrew-stage in release (for glibc 2.17 with cargo-zigbuild on
//!   x86_64 Linux) and packages `<target>/fmu/BallScrewStage.fmu` (FMI 2.0) and
//!   `<target>/fmu/fmi3/BallScrewStage.fmu` (FMI 3.0) around the one library.
//! - `cargo xtask fixtures`: packages the test-only FMUs into `<target>/fmu/fixtures/`.
//! - `cargo xtask cross-check`: writes the FMI Cross-Check kit under `<target>/cross-check/`.

mod cross_check;
mod fixtures;
mod package;

use std::env;
use std::path::PathBuf;
use std::process::ExitCode;

use package::FmuSpec;

type Result<T> = std::result::Result<T, String>;

const USAGE: &str = "usage: cargo xtask <task>
  fmu          build ballscrew-stage (release, glibc 2.17 with cargo-zigbuild: bash scripts/zigbuild.sh)
               and write <target>/fmu/BallScrewStage.fmu (FMI 2.0) and <target>/fmu/fmi3/BallScrewStage.fmu
  fixtures     package the test-only FMUs into <target>/fmu/fixtures/
  cross-check  write the FMI Cross-Check kit under <target>/cross-check/";

/// The FMU users get.
pub fn stage_spec() -> FmuSpec {
    FmuSpec {
        package: "ballscrew-stage",
        lib_stem: "ballscrew_stage",
        files_bin: "ballscrew-stage-files",
        model_identifier: "BallScrewStage",
        out_folder: "fmu",
    }
}

fn print_paths(result: Result<Vec<PathBuf>>) -> ExitCode {
    match result {
        Ok(paths) => {
            for p in paths {
                println!("{}", p.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = env::args().skip(1).collect();
    let Some((task, rest)) = args.split_first() else {
        eprintln!("{USAGE}");
        return ExitCode::from(2);
    };
    match (task.as_str(), rest.is_empty()) {
        ("fmu", true) => print_paths(package::package(&stage_spec()).map(|p| p.paths())),
        ("fixtures", true) => print_paths(
            fixtures::specs()
                .iter()
                .map(|spec| package::package(spec).map(|p| p.paths()))
                .collect::<Result<Vec<_>>>()
                .map(|paths| paths.concat()),
        ),
        ("cross-check", _) => print_paths(cross_check::run(rest)),
        _ => {
            eprintln!("{USAGE}");
            ExitCode::from(2)
        }
    }
}
