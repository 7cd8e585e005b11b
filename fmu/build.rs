//! Compiles the model GUID into the library: a hash of every Rust source file of the plant
//! (`../model/src`) and of this crate (`src`, this file), so that any change of the model or of
//! the variable table gives a new GUID (masters cache unpacked FMUs by GUID).
//!
//! Only `*.rs` files that are not hidden count: what rustc compiles. Editor swap, backup and
//! temporary files (`.lib.rs.swp`, `lib.rs~`, `4913`, atomic-save temporaries) must not change
//! the GUID, or the debug build that `cargo xtask fmu` links (for modelDescription.xml) and the
//! release library it packages, whose build scripts run at different moments, get different
//! GUIDs from the same sources ("does not contain the GUID ... (stale build?)"). The GUID is
//! also written to `$OUT_DIR/guid.txt`.

use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

fn collect(dir: &Path, out: &mut Vec<PathBuf>) {
    let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("read {}: {e}", dir.display()));
    for entry in entries {
        let path = entry.expect("directory entry").path();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
        let hidden = name.as_deref().is_none_or(|n| n.starts_with('.'));
        if hidden {
            continue;
        }
        if path.is_dir() {
            collect(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let roots = [
        ("model/src", manifest.join("../model/src")),
        ("fmu/src", manifest.join("src")),
    ];
    let mut hasher = Sha256::new();
    for (label, root) in &roots {
        println!("cargo:rerun-if-changed={}", root.display());
        let mut files = Vec::new();
        collect(root, &mut files);
        let mut named: Vec<(String, PathBuf)> = files
            .into_iter()
            .map(|p| {
                let rel = p.strip_prefix(root).expect("under root").to_string_lossy();
                (format!("{label}/{}", rel.replace('\\', "/")), p)
            })
            .collect();
        named.sort();
        for (name, path) in named {
            println!("cargo:rerun-if-changed={}", path.display());
            let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("read {name}: {e}"));
            hasher.update((name.len() as u64).to_le_bytes());
            hasher.update(name.as_bytes());
            hasher.update((bytes.len() as u64).to_le_bytes());
            hasher.update(&bytes);
        }
    }
    println!("cargo:rerun-if-changed=build.rs");
    hasher.update(std::fs::read(manifest.join("build.rs")).expect("read build.rs"));
    let digest = hasher.finalize();
    let mut b = [0u8; 16];
    b.copy_from_slice(&digest[..16]);
    b[6] = (b[6] & 0x0f) | 0x80; // UUID version 8 (custom, name-based on SHA-256)
    b[8] = (b[8] & 0x3f) | 0x80; // RFC 4122 variant
    let hex: String = b.iter().map(|x| format!("{x:02x}")).collect();
    let guid = format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    );
    println!("cargo:rustc-env=BALLSCREW_FMU_GUID={guid}");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR")).join("guid.txt");
    std::fs::write(&out, &guid).unwrap_or_else(|e| panic!("write {}: {e}", out.display()));
}
