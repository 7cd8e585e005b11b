//! With the feature `bundled-fmu` (maturin's builds enable it, pyproject.toml), the package
//! carries `python/pilc/BallScrewStage.fmu`: when the file is missing (a fresh clone, where
//! `pip install ./solver/python` builds the wheel), it is packaged here by `cargo xtask fmu
//! --host`, in a target folder of its own below OUT_DIR. scripts/wheel.sh copies in the FMU of
//! `cargo xtask fmu` (linked for glibc 2.17) instead, and then nothing is built here.

use std::env;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Where maturin takes the FMU from (pyproject.toml's `include`).
const BUNDLED: &str = "python/pilc/BallScrewStage.fmu";

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    if env::var_os("CARGO_FEATURE_BUNDLED_FMU").is_none() {
        return;
    }
    let manifest = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let bundled = manifest.join(BUNDLED);
    println!("cargo:rerun-if-changed={}", bundled.display());
    if bundled.is_file() {
        return;
    }
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("OUT_DIR"));
    if let Err(e) = package_fmu(&manifest.join("../.."), &out.join("fmu-target"), &bundled) {
        // A build script reports its failure by panicking; cargo prints the message.
        panic!("cannot bundle BallScrewStage.fmu: {e}");
    }
}

/// Runs `cargo xtask fmu --host` in `workspace` with the target folder `target` and copies its
/// BallScrewStage.fmu to `dest`.
fn package_fmu(workspace: &Path, target: &Path, dest: &Path) -> Result<(), String> {
    let cargo = env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.args([
        "run",
        "--quiet",
        "--package",
        "xtask",
        "--",
        "fmu",
        "--host",
    ])
    .current_dir(workspace)
    .env("CARGO_TARGET_DIR", target)
    // This build's flags are for the extension module, not for the FMU's build.
    .env_remove("CARGO_ENCODED_RUSTFLAGS")
    .env_remove("CARGO_BUILD_TARGET");
    let status = cmd
        .status()
        .map_err(|e| format!("cannot run cargo xtask fmu --host: {e}"))?;
    if !status.success() {
        return Err(format!("cargo xtask fmu --host failed ({status})"));
    }
    let fmu = target.join("fmu").join("BallScrewStage.fmu");
    std::fs::copy(&fmu, dest)
        .map(drop)
        .map_err(|e| format!("copy {} to {}: {e}", fmu.display(), dest.display()))
}
