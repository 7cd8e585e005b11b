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
    /// For a model that also exports FMI 3.0.
    fmi3_model_description: Option<Vec<u8>>,
    documentation: Option<Vec<u8>>,
}

/// Which toolchain links the FMU's library.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Toolchain {
    /// On x86_64 Linux cargo-zigbuild for [`LINUX64_TARGET`] (loads on glibc >= 2.17), else the
    /// host's cargo.
    Portable,
    /// The host's cargo everywhere: the library needs this machine's glibc (no zig needed).
    Host,
}

/// The FMUs made from one library.
pub struct Packaged {
    pub fmi2: PathBuf,
    /// `<folder>/fmi3/<id>.fmu`, for a model that also exports FMI 3.0.
    pub fmi3: Option<PathBuf>,
}

impl Packaged {
    pub fn paths(self) -> Vec<PathBuf> {
        std::iter::once(self.fmi2).chain(self.fmi3).collect()
    }
}

fn model_files(spec: &FmuSpec, target: &Path, out: &Path) -> Result<ModelFiles> {
    let bin = out.join(spec.files_bin);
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
                fmi3_model_description: read(fmu_export::files::FMI3_MODEL_DESCRIPTION).ok(),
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

/// The FMI 3.0 platform tuple of this machine (`x86_64-linux`, ...).
pub fn fmi3_platform_folder() -> Result<&'static str> {
    match (env::consts::OS, env::consts::ARCH) {
        ("linux", "x86_64") => Ok("x86_64-linux"),
        ("linux", "aarch64") => Ok("aarch64-linux"),
        ("macos", "x86_64") => Ok("x86_64-darwin"),
        ("macos", "aarch64") => Ok("aarch64-darwin"),
        ("windows", "x86_64") => Ok("x86_64-windows"),
        (os, arch) => Err(format!("no FMI 3.0 platform tuple for {os}/{arch}")),
    }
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

/// The Rust target the FMU's library is built for: the host's, but on x86_64 Linux with glibc
/// 2.17 (the manylinux2014 baseline) as the newest glibc it may need, so the library loads on
/// any Linux from RHEL/CentOS 7 on. cargo-zigbuild links it with zig against glibc 2.17's
/// symbol versions; the Rust std is the host's.
pub const LINUX64_TARGET: &str = "x86_64-unknown-linux-gnu.2.17";

/// The install script of cargo-zigbuild and zig.
const ZIGBUILD_SCRIPT: &str = "bash scripts/zigbuild.sh";

/// A program: the path in `var` if set (an error if it is no file), else `installed` if it
/// exists, else `name` on PATH. Ok(None) if none of them is there.
fn find_tool(var: &str, installed: &Path, name: &str) -> Result<Option<PathBuf>> {
    if let Some(p) = env::var_os(var).filter(|p| !p.is_empty()) {
        let p = PathBuf::from(p);
        return if p.is_file() {
            Ok(Some(p))
        } else {
            Err(format!("{var}={} is not a file", p.display()))
        };
    }
    if installed.is_file() {
        return Ok(Some(installed.to_path_buf()));
    }
    Ok(env::var_os("PATH").and_then(|paths| {
        env::split_paths(&paths)
            .map(|dir| dir.join(name))
            .find(|p| p.is_file())
    }))
}

/// `cargo zigbuild` for [`LINUX64_TARGET`], with the zig that scripts/zigbuild.sh installed.
fn zigbuild_command(target: &Path) -> Result<Command> {
    let tools = target.join("tools");
    let missing = |what: &str, var: &str, path: &Path| {
        format!(
            "{what} not found (not in {var}, not at {}, not on PATH): install it with \
             `{ZIGBUILD_SCRIPT}` (cargo-zigbuild and zig from PyPI, into {})",
            path.display(),
            tools.display()
        )
    };
    let zigbuild_at = tools.join("bin").join("cargo-zigbuild");
    let zigbuild = find_tool("CARGO_ZIGBUILD", &zigbuild_at, "cargo-zigbuild")?
        .ok_or_else(|| missing("cargo-zigbuild", "CARGO_ZIGBUILD", &zigbuild_at))?;
    let zig_at = tools.join("ziglang").join("ziglang").join("zig");
    let zig = find_tool("ZIG", &zig_at, "zig")?.ok_or_else(|| missing("zig", "ZIG", &zig_at))?;
    let mut cmd = Command::new(zigbuild);
    // cargo-zigbuild tries `python3 -m ziglang` before CARGO_ZIGBUILD_ZIG_PATH: point both at
    // the same zig (the wheel's folder on PYTHONPATH when it is the installed one).
    cmd.arg("zigbuild").env("CARGO_ZIGBUILD_ZIG_PATH", &zig);
    if zig == zig_at {
        cmd.env("PYTHONPATH", tools.join("ziglang"));
    }
    Ok(cmd)
}

/// Builds `spec`'s crate in release (the library and its files binary): with cargo-zigbuild for
/// [`LINUX64_TARGET`] on x86_64 Linux unless `toolchain` is [`Toolchain::Host`], natively
/// elsewhere. Returns the folder of the outputs.
fn build(spec: &FmuSpec, target: &Path, toolchain: Toolchain) -> Result<PathBuf> {
    let linux64 = toolchain == Toolchain::Portable && platform_folder()? == "linux64";
    let (mut cmd, out) = if linux64 {
        let triple = LINUX64_TARGET.split('.').next().expect("a triple");
        let mut cmd = zigbuild_command(target)?;
        cmd.args(["--target", LINUX64_TARGET]);
        (cmd, target.join(triple).join("release"))
    } else {
        let mut cmd = Command::new(cargo());
        cmd.arg("build");
        (cmd, target.join("release"))
    };
    let status = cmd
        .args(["--release", "-p", spec.package])
        .env("CARGO_TARGET_DIR", target)
        .current_dir(workspace_root())
        .status()
        .map_err(|e| format!("cannot run {:?}: {e}", cmd.get_program()))?;
    if !status.success() {
        let how = if linux64 {
            format!("cargo zigbuild --target {LINUX64_TARGET}")
        } else {
            "cargo build".into()
        };
        return Err(format!(
            "{how} --release -p {} failed ({status})",
            spec.package
        ));
    }
    Ok(out)
}

/// The names of `functions` that `lib` does not hold.
fn missing_symbols(lib: &[u8], functions: &[&'static str]) -> Vec<&'static str> {
    functions
        .iter()
        .copied()
        .filter(|f| !contains(lib, format!("{f}\0").as_bytes()))
        .collect()
}

/// Writes `path` atomically (a temporary file, verified, then renamed).
fn write_fmu(path: &Path, entries: &[(&str, &[u8], u32)]) -> Result<()> {
    let dir = path.parent().expect("a folder");
    std::fs::create_dir_all(dir).map_err(|e| format!("create {}: {e}", dir.display()))?;
    let name = path.file_name().expect("a file name").to_string_lossy();
    let tmp_path = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let written = write_zip(&tmp_path, entries).and_then(|()| verify_zip(&tmp_path, entries));
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp_path);
        return Err(e);
    }
    std::fs::rename(&tmp_path, path).map_err(|e| format!("rename to {}: {e}", path.display()))
}

/// Builds and packages `spec`: `<target>/<folder>/<id>.fmu` (FMI 2.0) and, when the model also
/// exports FMI 3.0, `<target>/<folder>/fmi3/<id>.fmu`, both around the same library, linked by
/// `toolchain`.
pub fn package(spec: &FmuSpec, toolchain: Toolchain) -> Result<Packaged> {
    let target = target_dir()?;
    let out = build(spec, &target, toolchain)?;
    let (built, packaged) = library_names(spec);
    let lib_path = out.join(&built);
    let lib = std::fs::read(&lib_path).map_err(|e| format!("read {}: {e}", lib_path.display()))?;
    let files = model_files(spec, &target, &out)?;
    let guid = files.guid.as_str();

    // The library must be built from the same sources as the files binary.
    let fmi3_token = files
        .fmi3_model_description
        .as_ref()
        .map(|md| contains(md, format!("instantiationToken=\"{guid}\"").as_bytes()));
    if !contains(&lib, guid.as_bytes())
        || !contains(
            &files.model_description,
            format!("guid=\"{guid}\"").as_bytes(),
        )
        || fmi3_token == Some(false)
    {
        return Err(format!(
            "{} and its modelDescription.xml do not both hold the GUID {guid} (stale build?)",
            lib_path.display(),
        ));
    }
    let mut wanted: Vec<&'static str> = fmu_export::fmi2::FUNCTIONS.to_vec();
    if files.fmi3_model_description.is_some() {
        wanted.extend(fmu_export::fmi3::FUNCTIONS);
    }
    let missing = missing_symbols(&lib, &wanted);
    if !missing.is_empty() {
        return Err(format!(
            "{} lacks the symbols {missing:?}",
            lib_path.display()
        ));
    }

    let id = spec.model_identifier;
    let out_dir = target.join(spec.out_folder);
    let with_library = |md: &'static str, platform: &str, xml: &[u8]| {
        let binary = format!("binaries/{platform}/{packaged}");
        let mut entries: Vec<(String, Vec<u8>, u32)> = vec![
            (md.to_string(), xml.to_vec(), 0o644),
            (binary, lib.clone(), 0o755),
        ];
        if let Some(html) = &files.documentation {
            entries.push(("documentation/index.html".into(), html.clone(), 0o644));
        }
        for (name, text) in spec.extra {
            entries.push((name.to_string(), text.as_bytes().to_vec(), 0o644));
        }
        entries
    };
    let write = |path: &Path, entries: Vec<(String, Vec<u8>, u32)>| {
        let refs: Vec<(&str, &[u8], u32)> = entries
            .iter()
            .map(|(n, d, m)| (n.as_str(), d.as_slice(), *m))
            .collect();
        write_fmu(path, &refs)
    };
    let fmi2 = out_dir.join(format!("{id}.fmu"));
    write(
        &fmi2,
        with_library(
            "modelDescription.xml",
            platform_folder()?,
            &files.model_description,
        ),
    )?;
    let fmi3 = match &files.fmi3_model_description {
        Some(xml) => {
            let path = out_dir.join("fmi3").join(format!("{id}.fmu"));
            write(
                &path,
                with_library("modelDescription.xml", fmi3_platform_folder()?, xml),
            )?;
            Some(path)
        }
        None => None,
    };
    eprintln!("{id}: GUID {guid}, {} bytes of library", lib.len());
    Ok(Packaged { fmi2, fmi3 })
}

fn write_zip(path: &Path, entries: &[(&str, &[u8], u32)]) -> Result<()> {
    let err = |e: &dyn std::fmt::Display| format!("write {}: {e}", path.display());
    let file = std::fs::File::create(path).map_err(|e| err(&e))?;
    let mut zip = ZipWriter::new(file);
    for (name, data, mode) in entries {
        // The library is stored, not deflated (FMI allows both): every importer unpacks it
        // before each load, and inflating it was half of `pilc run`'s FMU opening (2 ms of
        // 4); the FMU grows from 0.29 to 0.62 MB.
        let method = if name.starts_with("binaries/") {
            CompressionMethod::Stored
        } else {
            CompressionMethod::Deflated
        };
        let options = SimpleFileOptions::default()
            .compression_method(method)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A missing tool is reported, never guessed: an env var naming no file is an error, and
    /// with nothing installed and nothing on PATH the answer is None (the caller then says how
    /// to install it).
    #[test]
    fn find_tool_reports_what_is_missing() {
        let nowhere = Path::new("/nonexistent/tools/bin/cargo-zigbuild");
        let none = find_tool("XTASK_TEST_UNSET_VARIABLE", nowhere, "no-such-program-7f3a");
        assert_eq!(none, Ok(None));
        std::env::set_var("XTASK_TEST_TOOL", "/nonexistent/zig");
        let err = find_tool("XTASK_TEST_TOOL", nowhere, "sh").unwrap_err();
        assert!(
            err.contains("XTASK_TEST_TOOL=/nonexistent/zig is not a file"),
            "{err}"
        );
        std::env::remove_var("XTASK_TEST_TOOL");
        let sh = find_tool("XTASK_TEST_UNSET_VARIABLE", nowhere, "sh").unwrap();
        assert!(sh.is_some_and(|p| p.is_file()), "sh on PATH");
    }
}
