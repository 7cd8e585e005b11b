//! Project tasks:
//! - `cargo xtask fmu`: builds ballscrew-stage and pilc-controller in release (for glibc 2.17
//!   with cargo-zigbuild on x86_64 Linux) and packages `<target>/fmu/BallScrewStage.fmu` (FMI
//!   2.0), `<target>/fmu/fmi3/BallScrewStage.fmu` (FMI 3.0) and `<target>/fmu/PilcController.fmu`
//!   (FMI 2.0, the generic controller that `pilc export --fmu` copies).
//!   `--host` links with the host's cargo instead (no zig; the library needs this machine's glibc).
//! - `cargo xtask fixtures`: packages the test-only FMUs into `<target>/fmu/fixtures/`.
//! - `cargo xtask cross-check`: writes the FMI Cross-Check kit under `<target>/cross-check/`.
//! - `cargo xtask modules [--graph]`: fails on a circle between sibling modules of any crate;
//!   `--graph` prints every crate's module graph too.

mod cross_check;
mod fixtures;
mod modules;
mod package;

use std::env;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use package::{FmuSpec, Toolchain};

type Result<T> = std::result::Result<T, String>;

const USAGE: &str = "usage: cargo xtask <task>
  fmu          build ballscrew-stage and pilc-controller (release, glibc 2.17 with cargo-zigbuild:
               bash scripts/zigbuild.sh) and write <target>/fmu/BallScrewStage.fmu (FMI 2.0),
               <target>/fmu/fmi3/BallScrewStage.fmu and <target>/fmu/PilcController.fmu
               (--host: linked by the host's cargo, for this machine's glibc; no zig needed)
  fixtures     package the test-only FMUs into <target>/fmu/fixtures/
  cross-check  write the FMI Cross-Check kit under <target>/cross-check/
  modules      fail on a circle between sibling modules of any workspace crate
               (--graph: print each crate's module graph too)";

/// The FMU users get.
pub fn stage_spec() -> FmuSpec {
    FmuSpec {
        package: "ballscrew-stage",
        lib_stem: "ballscrew_stage",
        files_bin: "ballscrew-stage-files",
        model_identifier: "BallScrewStage",
        out_folder: "fmu",
        extra: &[],
    }
}

/// The generic controller FMU that `pilc export --fmu` copies with a session's start values.
pub fn controller_spec() -> FmuSpec {
    FmuSpec {
        package: "pilc-controller",
        lib_stem: "pilc_controller",
        files_bin: "pilc-controller-files",
        model_identifier: "PilcController",
        out_folder: "fmu",
        extra: &[(
            "resources/README.txt",
            "PilcController takes its start values from ../modelDescription.xml at \
             fmi2Instantiate; `pilc export DIR --fmu OUT.fmu` writes a session's there.\n",
        )],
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
        ("fmu", _) if rest.len() <= 1 && rest.iter().all(|a| a == "--host") => {
            let toolchain = if rest.is_empty() {
                Toolchain::Portable
            } else {
                Toolchain::Host
            };
            print_paths(
                [stage_spec(), controller_spec()]
                    .iter()
                    .map(|spec| package::package(spec, toolchain).map(|p| p.paths()))
                    .collect::<Result<Vec<_>>>()
                    .map(|paths| paths.concat()),
            )
        }
        ("fixtures", true) => print_paths(
            fixtures::specs()
                .iter()
                .map(|spec| package::package(spec, Toolchain::Portable).map(|p| p.paths()))
                .collect::<Result<Vec<_>>>()
                .map(|paths| paths.concat()),
        ),
        ("cross-check", _) => print_paths(cross_check::run(rest)),
        ("modules", _) if rest.iter().all(|a| a == "--graph") => {
            let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
            match modules::run(&root, !rest.is_empty()) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        _ => {
            eprintln!("{USAGE}");
            ExitCode::from(2)
        }
    }
}
