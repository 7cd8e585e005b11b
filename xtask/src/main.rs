//! `cargo xtask fmu`: builds ballscrew-fmu in release and packages `<target>/fmu/BallScrewStage.fmu`.

use std::env;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use ballscrew_fmu::{documentation_html, model_description_xml, GUID, MODEL_IDENTIFIER};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipArchive, ZipWriter};

type Result<T> = std::result::Result<T, String>;

fn main() -> ExitCode {
    let args: Vec<String> = env::args().skip(1).collect();
    match args
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>()
        .as_slice()
    {
        ["fmu"] => match package_fmu() {
            Ok(path) => {
                println!("{}", path.display());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        },
        _ => {
            eprintln!("usage: cargo xtask fmu\n  builds ballscrew-fmu (release) and writes <target>/fmu/{MODEL_IDENTIFIER}.fmu");
            ExitCode::from(2)
        }
    }
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn cargo() -> String {
    env::var("CARGO").unwrap_or_else(|_| "cargo".into())
}

/// CARGO_TARGET_DIR if set, else the workspace target directory from `cargo metadata`.
fn target_dir() -> Result<PathBuf> {
    if let Some(dir) = env::var_os("CARGO_TARGET_DIR").filter(|d| !d.is_empty()) {
        let dir = PathBuf::from(dir);
        let cwd = env::current_dir().map_err(|e| e.to_string())?;
        return Ok(if dir.is_absolute() {
            dir
        } else {
            cwd.join(dir)
        });
    }
    let out = Command::new(cargo())
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .current_dir(workspace_root())
        .output()
        .ok()
        .filter(|o| o.status.success());
    if let Some(out) = out {
        let meta: serde_json::Value =
            serde_json::from_slice(&out.stdout).map_err(|e| format!("cargo metadata: {e}"))?;
        if let Some(dir) = meta["target_directory"].as_str() {
            return Ok(PathBuf::from(dir));
        }
    }
    Ok(workspace_root().join("target"))
}

/// `(platform folder, cargo's library file name, name inside the FMU)`.
fn platform() -> Result<(&'static str, String, String)> {
    let id = MODEL_IDENTIFIER;
    match (env::consts::OS, env::consts::ARCH) {
        ("linux", "x86_64") => Ok(("linux64", "libballscrew_fmu.so".into(), format!("{id}.so"))),
        ("linux", "x86") => Ok(("linux32", "libballscrew_fmu.so".into(), format!("{id}.so"))),
        ("macos", _) => Ok((
            "darwin64",
            "libballscrew_fmu.dylib".into(),
            format!("{id}.dylib"),
        )),
        ("windows", "x86_64") => Ok(("win64", "ballscrew_fmu.dll".into(), format!("{id}.dll"))),
        (os, arch) => Err(format!("no FMI 2.0 platform folder for {os}/{arch}")),
    }
}

fn contains(haystack: &[u8], needle: &[u8]) -> bool {
    haystack.windows(needle.len()).any(|w| w == needle)
}

fn package_fmu() -> Result<PathBuf> {
    let target = target_dir()?;
    let status = Command::new(cargo())
        .args(["build", "--release", "-p", "ballscrew-fmu"])
        .env("CARGO_TARGET_DIR", &target)
        .current_dir(workspace_root())
        .status()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err(format!(
            "cargo build --release -p ballscrew-fmu failed ({status})"
        ));
    }
    let (folder, built, packaged) = platform()?;
    let lib_path = target.join("release").join(&built);
    let lib = std::fs::read(&lib_path).map_err(|e| format!("read {}: {e}", lib_path.display()))?;

    // The library must be built from the same sources as this xtask's rlib.
    if !contains(&lib, GUID.as_bytes()) {
        return Err(format!(
            "{} does not contain the GUID {GUID} of modelDescription.xml (stale build?)",
            lib_path.display()
        ));
    }
    let missing: Vec<&str> = ballscrew_fmu::fmi2::FUNCTIONS
        .iter()
        .copied()
        .filter(|f| !contains(&lib, format!("{f}\0").as_bytes()))
        .collect();
    if !missing.is_empty() {
        return Err(format!(
            "{} lacks the symbols {missing:?}",
            lib_path.display()
        ));
    }

    let xml = model_description_xml();
    let html = documentation_html();
    let binary = format!("binaries/{folder}/{packaged}");
    let entries: [(&str, &[u8], u32); 3] = [
        ("modelDescription.xml", xml.as_bytes(), 0o644),
        (&binary, &lib, 0o755),
        ("documentation/index.html", html.as_bytes(), 0o644),
    ];

    let out_dir = target.join("fmu");
    std::fs::create_dir_all(&out_dir).map_err(|e| format!("create {}: {e}", out_dir.display()))?;
    let final_path = out_dir.join(format!("{MODEL_IDENTIFIER}.fmu"));
    let tmp_path = out_dir.join(format!(
        ".{MODEL_IDENTIFIER}.fmu.{}.tmp",
        std::process::id()
    ));
    let written = write_zip(&tmp_path, &entries).and_then(|()| verify_zip(&tmp_path, &entries));
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp_path);
        return Err(e);
    }
    std::fs::rename(&tmp_path, &final_path)
        .map_err(|e| format!("rename to {}: {e}", final_path.display()))?;
    eprintln!("GUID {GUID}, {} bytes of library", lib.len());
    Ok(final_path)
}

fn write_zip(path: &Path, entries: &[(&str, &[u8], u32)]) -> Result<()> {
    let err = |e: &dyn std::fmt::Display| format!("write {}: {e}", path.display());
    let file = std::fs::File::create(path).map_err(|e| err(&e))?;
    let mut zip = ZipWriter::new(file);
    for (name, data, mode) in entries {
        let options = SimpleFileOptions::default()
            .compression_method(CompressionMethod::Deflated)
            .unix_permissions(*mode);
        zip.start_file(*name, options).map_err(|e| err(&e))?;
        zip.write_all(data).map_err(|e| err(&e))?;
    }
    let file = zip.finish().map_err(|e| err(&e))?;
    file.sync_all().map_err(|e| err(&e))
}

/// Reads the archive back: every entry present with the same bytes.
fn verify_zip(path: &Path, entries: &[(&str, &[u8], u32)]) -> Result<()> {
    let err = |e: &dyn std::fmt::Display| format!("verify {}: {e}", path.display());
    let file = std::fs::File::open(path).map_err(|e| err(&e))?;
    let mut zip = ZipArchive::new(file).map_err(|e| err(&e))?;
    if zip.len() != entries.len() {
        return Err(err(&format!(
            "{} entries, expected {}",
            zip.len(),
            entries.len()
        )));
    }
    for (name, data, _) in entries {
        let mut f = zip.by_name(name).map_err(|e| err(&e))?;
        let mut back = Vec::new();
        f.read_to_end(&mut back).map_err(|e| err(&e))?;
        if back != *data {
            return Err(err(&format!("{name} differs after writing")));
        }
    }
    Ok(())
}
