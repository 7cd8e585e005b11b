//! Packaging one FMU: build its model crate in release (the cdylib and its files binary), let the
//! binary write modelDescription.xml and the documentation, check the library against them, and
//! write `<target>/<folder>/<MODEL_IDENTIFIER>.fmu` atomically. The packager links no model
//! crate: it only runs what the model crate built.

use std::env;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::Command;

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipArchive, ZipWriter};

use crate::Result;

/// Which model crate makes one .fmu.
pub struct FmuSpec {
    /// Cargo package of the model crate (`ballscrew-stage`).
    pub package: &'static str,
    /// Library name as cargo writes it, without prefix or extension (`ballscrew_stage`).
    pub lib_stem: &'static str,
    /// Its binary that writes the FMU's other files (`fmu_export::files::main`).
    pub files_bin: &'static str,
    pub model_identifier: &'static str,
    /// Folder under the target directory (`fmu`).
    pub out_folder: &'static str,
    /// Further files of the archive: (path inside the FMU, contents).
    pub extra: &'static [(&'static str, &'static str)],
}

/// What the files binary wrote.
struct ModelFiles {
    guid: String,
    model_description: Vec<u8>,
    documentation: Option<Vec<u8>>,
}

fn model_files(spec: &FmuSpec, target: &Path) -> Result<ModelFiles> {
    let bin = target.join("release").join(spec.files_bin);
    let dir = target.join("fmu").join(format!(
        ".files-{}-{}",
        spec.model_identifier,
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let status = Command::new(&bin)
        .arg(&dir)
        .status()
        .map_err(|e| format!("cannot run {}: {e}", bin.display()))?;
    let read = |rel: &str| std::fs::read(dir.join(rel));
    let files = if status.success() {
        (|| {
            Ok::<_, std::io::Error>(ModelFiles {
                guid: String::from_utf8_lossy(&read("guid.txt")?).into_owned(),
                model_description: read("modelDescription.xml")?,
                documentation: read("documentation/index.html").ok(),
            })
        })()
        .map_err(|e| format!("{} wrote no complete set of files: {e}", bin.display()))
    } else {
        Err(format!("{} failed ({status})", bin.display()))
    };
    let _ = std::fs::remove_dir_all(&dir);
    files
}

pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

pub fn cargo() -> String {
    env::var("CARGO").unwrap_or_else(|_| "cargo".into())
}

/// CARGO_TARGET_DIR if set, else the workspace target directory from `cargo metadata`.
pub fn target_dir() -> Result<PathBuf> {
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

/// The FMI 2.0 platform folder of this machine (`linux64`, ...).
pub fn platform_folder() -> Result<&'static str> {
    match (env::consts::OS, env::consts::ARCH) {
        ("linux", "x86_64") => Ok("linux64"),
        ("linux", "x86") => Ok("linux32"),
        ("macos", _) => Ok("darwin64"),
        ("windows", "x86_64") => Ok("win64"),
        (os, arch) => Err(format!("no FMI 2.0 platform folder for {os}/{arch}")),
    }
}

/// `(cargo's library file name, name inside the FMU)`.
fn library_names(spec: &FmuSpec) -> (String, String) {
    let (stem, id) = (spec.lib_stem, spec.model_identifier);
    match env::consts::OS {
        "macos" => (format!("lib{stem}.dylib"), format!("{id}.dylib")),
        "windows" => (format!("{stem}.dll"), format!("{id}.dll")),
        _ => (format!("lib{stem}.so"), format!("{id}.so")),
    }
}

fn contains(haystack: &[u8], needle: &[u8]) -> bool {
    haystack.windows(needle.len()).any(|w| w == needle)
}

/// Builds and packages `spec`; returns the path of the .fmu.
pub fn package(spec: &FmuSpec) -> Result<PathBuf> {
    let target = target_dir()?;
    let status = Command::new(cargo())
        .args(["build", "--release", "-p", spec.package])
        .env("CARGO_TARGET_DIR", &target)
        .current_dir(workspace_root())
        .status()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err(format!(
            "cargo build --release -p {} failed ({status})",
            spec.package
        ));
    }
    let folder = platform_folder()?;
    let (built, packaged) = library_names(spec);
    let lib_path = target.join("release").join(&built);
    let lib = std::fs::read(&lib_path).map_err(|e| format!("read {}: {e}", lib_path.display()))?;
    let files = model_files(spec, &target)?;
    let guid = files.guid.as_str();

    // The library must be built from the same sources as the files binary.
    if !contains(&lib, guid.as_bytes())
        || !contains(
            &files.model_description,
            format!("guid=\"{guid}\"").as_bytes(),
        )
    {
        return Err(format!(
            "{} and its modelDescription.xml do not both hold the GUID {guid} (stale build?)",
            lib_path.display(),
        ));
    }
    let missing: Vec<&str> = fmu_export::fmi2::FUNCTIONS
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

    let binary = format!("binaries/{folder}/{packaged}");
    let mut entries: Vec<(&str, &[u8], u32)> = vec![
        ("modelDescription.xml", &files.model_description, 0o644),
        (&binary, &lib, 0o755),
    ];
    if let Some(html) = &files.documentation {
        entries.push(("documentation/index.html", html, 0o644));
    }
    for (name, text) in spec.extra {
        entries.push((name, text.as_bytes(), 0o644));
    }

    let out_dir = target.join(spec.out_folder);
    std::fs::create_dir_all(&out_dir).map_err(|e| format!("create {}: {e}", out_dir.display()))?;
    let id = spec.model_identifier;
    let final_path = out_dir.join(format!("{id}.fmu"));
    let tmp_path = out_dir.join(format!(".{id}.fmu.{}.tmp", std::process::id()));
    let written = write_zip(&tmp_path, &entries).and_then(|()| verify_zip(&tmp_path, &entries));
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp_path);
        return Err(e);
    }
    std::fs::rename(&tmp_path, &final_path)
        .map_err(|e| format!("rename to {}: {e}", final_path.display()))?;
    eprintln!("{id}: GUID {guid}, {} bytes of library", lib.len());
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
