//! The packaged linux64 libraries load on glibc >= 2.17 (the manylinux2014 baseline: RHEL/CentOS
//! 7, Ubuntu 14.04 and everything newer): the newest `GLIBC_x.y` symbol version each one needs
//! (its ELF version-needs section, what `objdump -T` shows) is at most 2.17.

use std::io::Read;
use std::path::{Path, PathBuf};

use cross_tests::{fmu_path, target_dir};

const GLIBC_MAX: (u32, u32) = (2, 17);

/// Every `GLIBC_x.y[.z]` version the ELF file `bytes` needs, as (x, y).
fn glibc_versions(bytes: &[u8]) -> Vec<(u32, u32)> {
    let elf = goblin::elf::Elf::parse(bytes).expect("an ELF file");
    let mut out = Vec::new();
    if let Some(verneed) = &elf.verneed {
        for need in verneed.iter() {
            for aux in need.iter() {
                let name = elf.dynstrtab.get_at(aux.vna_name).unwrap_or("");
                if let Some(v) = name.strip_prefix("GLIBC_") {
                    let mut parts = v.split('.').map(|p| p.parse::<u32>().unwrap_or(0));
                    out.push((parts.next().unwrap_or(0), parts.next().unwrap_or(0)));
                }
            }
        }
    }
    out
}

/// The `binaries/<platform>/*.so` entries of an FMU, with their bytes.
fn libraries(fmu: &Path) -> Vec<(String, Vec<u8>)> {
    let file = std::fs::File::open(fmu).unwrap_or_else(|e| panic!("{}: {e}", fmu.display()));
    let mut zip = zip::ZipArchive::new(file).expect("a zip archive");
    let names: Vec<String> = zip
        .file_names()
        .map(|n| n.expect("an entry name").into_owned())
        .filter(|n| n.starts_with("binaries/") && n.ends_with(".so"))
        .collect();
    names
        .into_iter()
        .map(|name| {
            let mut bytes = Vec::new();
            zip.by_name(&name).unwrap().read_to_end(&mut bytes).unwrap();
            (name, bytes)
        })
        .collect()
}

fn packaged_fmus() -> Vec<PathBuf> {
    let target = target_dir();
    let mut fmus = vec![fmu_path()];
    for rel in [
        "fmu/fmi3/BallScrewStage.fmu",
        "fmu/fixtures/FaultyStage.fmu",
    ] {
        let p = target.join(rel);
        assert!(
            p.is_file(),
            "{} not found: run `cargo xtask fmu` and `cargo xtask fixtures`",
            p.display()
        );
        fmus.push(p);
    }
    fmus
}

#[test]
fn packaged_libraries_need_at_most_glibc_2_17() {
    for fmu in packaged_fmus() {
        let libs = libraries(&fmu);
        assert!(
            !libs.is_empty(),
            "{}: no library under binaries/",
            fmu.display()
        );
        for (name, bytes) in libs {
            let versions = glibc_versions(&bytes);
            assert!(
                !versions.is_empty(),
                "{}: {name} needs no glibc version?",
                fmu.display()
            );
            let newest = versions.iter().copied().max().unwrap();
            assert!(
                newest <= GLIBC_MAX,
                "{}: {name} needs GLIBC_{}.{} (at most {}.{} allowed): package it with \
                 `cargo xtask fmu`, which links with cargo-zigbuild for glibc 2.17",
                fmu.display(),
                newest.0,
                newest.1,
                GLIBC_MAX.0,
                GLIBC_MAX.1
            );
        }
    }
}

/// The reader sees what `objdump -T` sees: this test binary, linked natively, needs the
/// GLIBC_2.2.5 baseline of x86_64 (and on a glibc >= 2.34 machine __libc_start_main@GLIBC_2.34).
#[test]
fn the_reader_finds_the_version_needs_of_a_native_binary() {
    let exe = std::fs::read(std::env::current_exe().unwrap()).unwrap();
    let versions = glibc_versions(&exe);
    assert!(versions.contains(&(2, 2)), "{versions:?}");
}
