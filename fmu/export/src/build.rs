//! For a model crate's `build.rs`: a GUID that is a hash of the sources the FMU is built from,
//! so that any change of them gives a new GUID (masters cache unpacked FMUs by GUID).
//!
//! Only `*.rs` files that are not hidden count: what rustc compiles. Editor swap, backup and
//! temporary files (`.lib.rs.swp`, `lib.rs~`, `4913`, atomic-save temporaries) must not change
//! the GUID, or two builds of the same sources (the cdylib and the files binary) could disagree.

use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

fn collect(dir: &Path, out: &mut Vec<PathBuf>) {
    let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("read {}: {e}", dir.display()));
    for path in entries.map(|e| e.expect("directory entry").path()) {
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
        if name.as_deref().is_none_or(|n| n.starts_with('.')) {
            continue;
        }
        if path.is_dir() {
            collect(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// A UUID (version 8, name-based on SHA-256) of `seed` and of every source file under the
/// folders `(label, path)` (labels, not machine paths, are hashed with the files' relative
/// names) plus single `files`. Prints the `cargo:rerun-if-changed` lines for all of them.
pub fn guid_of_sources(
    seed: &str,
    folders: &[(&str, PathBuf)],
    files: &[(&str, PathBuf)],
) -> String {
    let mut named: Vec<(String, PathBuf)> = files
        .iter()
        .map(|(label, p)| (label.to_string(), p.clone()))
        .collect();
    for (label, root) in folders {
        println!("cargo:rerun-if-changed={}", root.display());
        let mut found = Vec::new();
        collect(root, &mut found);
        for p in found {
            let rel = p.strip_prefix(root).expect("under root").to_string_lossy();
            named.push((format!("{label}/{}", rel.replace('\\', "/")), p));
        }
    }
    named.sort();
    let mut hasher = Sha256::new();
    hasher.update(seed.as_bytes());
    for (name, path) in named {
        println!("cargo:rerun-if-changed={}", path.display());
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("read {name}: {e}"));
        for part in [name.as_bytes(), &bytes] {
            hasher.update((part.len() as u64).to_le_bytes());
            hasher.update(part);
        }
    }
    uuid_v8(&hasher.finalize())
}

/// `{xxxxxxxx-xxxx-8xxx-yxxx-xxxxxxxxxxxx}`: a UUID (version 8, RFC 4122 variant) of the first
/// 16 bytes of a SHA-256 digest.
pub fn uuid_v8(digest: &[u8]) -> String {
    let mut b = [0u8; 16];
    b.copy_from_slice(&digest[..16]);
    b[6] = (b[6] & 0x0f) | 0x80; // UUID version 8 (custom, name-based on SHA-256)
    b[8] = (b[8] & 0x3f) | 0x80; // RFC 4122 variant
    let h: String = b.iter().map(|x| format!("{x:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &h[0..8],
        &h[8..12],
        &h[12..16],
        &h[16..20],
        &h[20..32]
    )
}
