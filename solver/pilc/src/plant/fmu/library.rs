//! The FMU's shared library, checked before it is loaded. The dynamic loader maps a library's
//! segments straight from the file: a library cut short (a truncated download, a half-copied
//! FMU) is mapped past its end, and the first touch of such a page kills the whole process with
//! SIGBUS, no error returned and nothing cleaned up. So pilc reads the ELF headers first and
//! refuses a library whose segments do not lie inside the file, that is built for another
//! machine or word size, or that is no shared library at all.

use std::path::Path;

/// Why the library cannot be loaded.
#[derive(Debug, thiserror::Error)]
pub enum LibraryProblem {
    /// No file at the path the FMI standard gives it.
    #[error("the FMU has no such file ({present})")]
    Missing {
        /// The libraries it has, or that it has none.
        present: String,
    },
    /// A folder where the library should be.
    #[error("it is a folder, not a file")]
    Folder,
    /// An empty file.
    #[error("it is empty")]
    Empty,
    /// The file cannot be read.
    #[error("it cannot be read")]
    Read(#[source] std::io::Error),
    /// No ELF file.
    #[error("it is no ELF file ({0})")]
    NotElf(String),
    /// An ELF file that is no shared library.
    #[error("it is an ELF file of type {0}, not a shared library (ET_DYN)")]
    NotShared(u16),
    /// Built for another word size.
    #[error("it is a {found}-bit library and pilc a {want}-bit process")]
    WordSize {
        /// The library's.
        found: u32,
        /// This process's.
        want: u32,
    },
    /// Built for another machine.
    #[error("it is built for ELF machine {found}, not this {arch} machine ({want})")]
    Machine {
        /// The library's `e_machine`.
        found: u16,
        /// This process's `e_machine`.
        want: u16,
        /// This process's architecture.
        arch: &'static str,
    },
    /// A header or segment beyond the end of the file.
    #[error(
        "it is cut short: {what} ends at byte {end}, but the file has {len} bytes (a truncated \
         or half-copied FMU)"
    )]
    Truncated {
        /// What ends beyond the file, e.g. `program header 3 (PT_LOAD)`.
        what: String,
        /// Where it ends.
        end: u64,
        /// The file's size.
        len: u64,
    },
    /// No dynamic segment: nothing a loader could link.
    #[error("it has no dynamic segment (PT_DYNAMIC)")]
    NoDynamic,
}

/// Checks the library at `path` as far as that is cheap, without loading it.
pub fn check(path: &Path) -> Result<(), LibraryProblem> {
    let meta = std::fs::metadata(path).map_err(LibraryProblem::Read)?;
    if meta.is_dir() {
        return Err(LibraryProblem::Folder);
    }
    if meta.len() == 0 {
        return Err(LibraryProblem::Empty);
    }
    #[cfg(target_os = "linux")]
    elf::check(&std::fs::read(path).map_err(LibraryProblem::Read)?)?;
    Ok(())
}

#[cfg(target_os = "linux")]
mod elf {
    use goblin::container::{Container, Ctx};
    use goblin::elf::header::{self, Header};
    use goblin::elf::program_header::{self, ProgramHeader};
    use goblin::elf::Elf;

    use super::LibraryProblem;

    /// This process's `e_machine`, when pilc knows it.
    fn machine() -> Option<u16> {
        match std::env::consts::ARCH {
            "x86_64" => Some(header::EM_X86_64),
            "x86" => Some(header::EM_386),
            "aarch64" => Some(header::EM_AARCH64),
            "arm" => Some(header::EM_ARM),
            "riscv64" => Some(header::EM_RISCV),
            _ => None,
        }
    }

    pub(super) fn check(bytes: &[u8]) -> Result<(), LibraryProblem> {
        let len = bytes.len() as u64;
        let h: Header =
            Elf::parse_header(bytes).map_err(|e| LibraryProblem::NotElf(e.to_string()))?;
        let container = h
            .container()
            .map_err(|e| LibraryProblem::NotElf(e.to_string()))?;
        let endian = h
            .endianness()
            .map_err(|e| LibraryProblem::NotElf(e.to_string()))?;
        let bits = |c: Container| if c.is_big() { 64 } else { 32 };
        let want = usize::BITS;
        if bits(container) != want {
            return Err(LibraryProblem::WordSize {
                found: bits(container),
                want,
            });
        }
        if let Some(want) = machine() {
            if h.e_machine != want {
                return Err(LibraryProblem::Machine {
                    found: h.e_machine,
                    want,
                    arch: std::env::consts::ARCH,
                });
            }
        }
        if h.e_type != header::ET_DYN {
            return Err(LibraryProblem::NotShared(h.e_type));
        }
        let table_end = h
            .e_phoff
            .saturating_add(u64::from(h.e_phnum) * u64::from(h.e_phentsize));
        if table_end > len {
            return Err(LibraryProblem::Truncated {
                what: "the program header table".into(),
                end: table_end,
                len,
            });
        }
        let phs = ProgramHeader::parse(
            bytes,
            h.e_phoff as usize,
            usize::from(h.e_phnum),
            Ctx::new(container, endian),
        )
        .map_err(|e| LibraryProblem::NotElf(e.to_string()))?;
        for (k, ph) in phs.iter().enumerate() {
            let end = ph.p_offset.saturating_add(ph.p_filesz);
            if end > len {
                return Err(LibraryProblem::Truncated {
                    what: format!(
                        "program header {k} ({})",
                        program_header::pt_to_str(ph.p_type)
                    ),
                    end,
                    len,
                });
            }
        }
        if !phs.iter().any(|ph| ph.p_type == program_header::PT_DYNAMIC) {
            return Err(LibraryProblem::NoDynamic);
        }
        Ok(())
    }
}
