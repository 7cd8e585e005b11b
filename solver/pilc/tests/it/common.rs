//! Shared by the tests that need a packaged FMU or another build artefact (the CLI's tests
//! include this file too).

use std::path::PathBuf;

/// A build artefact: the path in env var `var` if set, else `<target>/<rel>` (CARGO_TARGET_DIR
/// or the workspace's target). It must exist: a missing artefact fails the test, it is not
/// skipped; `how` says how to make it.
pub fn artefact(var: &str, rel: &str, how: &str) -> PathBuf {
    let p = std::env::var_os(var).map(PathBuf::from).unwrap_or_else(|| {
        std::env::var_os("CARGO_TARGET_DIR")
            .map(PathBuf::from)
            .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target"))
            .join(rel)
    });
    assert!(
        p.is_file(),
        "{} is missing: {how} (or set {var})",
        p.display()
    );
    p
}

/// The packaged BallScrewStage.fmu.
#[allow(dead_code)] // the CLI's tests include this file too, and not all of them use it
pub fn packaged_fmu() -> PathBuf {
    artefact(
        "BALLSCREW_FMU",
        "fmu/BallScrewStage.fmu",
        "run `cargo xtask fmu` first",
    )
}
