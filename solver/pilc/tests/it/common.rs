//! Shared by the tests that need a packaged FMU or another build artefact (the CLI's tests
//! include this file too).

use std::path::{Path, PathBuf};

use pilc::config::Method;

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

/// The packaged FMI 3.0 BallScrewStage.fmu.
#[allow(dead_code)] // the CLI's tests include this file too, and not all of them use it
pub fn packaged_fmu3() -> PathBuf {
    artefact(
        "BALLSCREW_FMU3",
        "fmu/fmi3/BallScrewStage.fmu",
        "run `cargo xtask fmu` first",
    )
}

/// A zip archive at `path` with these (name, bytes) entries.
#[allow(dead_code)] // not every test file uses it
pub fn write_zip(path: &Path, entries: &[(String, Vec<u8>)]) {
    use std::io::Write;
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    for (name, bytes) in entries {
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated);
        zip.start_file(name.as_str(), options).unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
}

/// Every entry of the zip archive `path`, as (name, bytes).
#[allow(dead_code)] // not every test file uses it
pub fn read_zip(path: &Path) -> Vec<(String, Vec<u8>)> {
    use std::io::Read;
    let mut zip = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    (0..zip.len())
        .filter_map(|k| {
            let mut e = zip.by_index(k).unwrap();
            if e.is_dir() {
                return None;
            }
            let mut bytes = Vec::new();
            e.read_to_end(&mut bytes).unwrap();
            Some((e.name().unwrap().into_owned(), bytes))
        })
        .collect()
}

/// The packaged FMU copied to `dest` with `change` applied to its entries (the library's
/// `binaries/linux64/BallScrewStage.so` among them).
#[allow(dead_code)] // not every test file uses it
pub fn altered_fmu(dest: &Path, change: impl FnOnce(&mut Vec<(String, Vec<u8>)>)) -> PathBuf {
    let mut entries = read_zip(&packaged_fmu());
    change(&mut entries);
    write_zip(dest, &entries);
    dest.to_path_buf()
}

/// The library entry of the packaged FMU.
#[allow(dead_code)] // not every test file uses it
pub const LIBRARY: &str = "binaries/linux64/BallScrewStage.so";

/// The run folder `dir` of a Case 1 run of four trials cut short in trial 3: `summary.json` says
/// so with an error containing `error`, and the CSVs of trials 1 and 2 of every method are
/// there, none of trial 3.
#[allow(dead_code)] // not every test file uses it
pub fn check_written(dir: &Path, error: &str) {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["completed"], serde_json::Value::Bool(false));
    let e = v["error"].as_str().expect("an error in summary.json");
    assert!(e.contains(error), "summary error {e:?} lacks {error:?}");
    for m in Method::PAPER {
        for j in [1, 2] {
            let p = pilc::run_folder::trial_csv_path(dir, m, j, 4);
            assert!(p.is_file(), "{} is missing", p.display());
        }
        assert!(!pilc::run_folder::trial_csv_path(dir, m, 3, 4).exists());
    }
}
