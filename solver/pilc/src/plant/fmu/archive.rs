//! The FMU's zip archive: its `modelDescription.xml` read in place, its entries listed, and
//! the whole archive unpacked into a folder pilc owns, refusing any entry whose name would
//! land outside that folder (an absolute path or a `..`: "zip slip") and any symbolic link.

use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};

use zip::ZipArchive;

/// Why the archive cannot be read or unpacked.
#[derive(Debug, thiserror::Error)]
pub enum ArchiveError {
    /// No zip archive, or a damaged one.
    #[error("it is no readable zip archive")]
    Zip(#[source] zip::result::ZipError),
    /// No `modelDescription.xml` at its top.
    #[error("it has no modelDescription.xml at the top of its archive")]
    NoModelDescription,
    /// `modelDescription.xml` cannot be read (or is no UTF-8 text).
    #[error("its modelDescription.xml cannot be read")]
    ReadModelDescription(#[source] std::io::Error),
    /// An entry that would be written outside the folder it is unpacked into.
    #[error("its archive entry {0:?} points outside the FMU's folder (an absolute path or `..`): pilc does not unpack such an FMU")]
    UnsafeEntry(String),
    /// A symbolic link.
    #[error("its archive entry {0:?} is a symbolic link, which pilc does not unpack")]
    Link(String),
    /// Writing the unpacked files failed.
    #[error("unpacking it into {} failed", .0.display())]
    Unpack(PathBuf, #[source] std::io::Error),
}

/// An open FMU archive.
pub struct Archive {
    zip: ZipArchive<File>,
}

/// `name` as a relative path inside the folder, or None when it would leave it.
fn enclosed(name: &str) -> Option<PathBuf> {
    if name.starts_with(['/', '\\']) || name.contains('\0') {
        return None;
    }
    let parts: Vec<&str> = name.split(['/', '\\']).collect();
    if parts.contains(&"..") || parts.first().is_some_and(|p| p.ends_with(':')) {
        return None;
    }
    Some(
        parts
            .into_iter()
            .filter(|p| !p.is_empty() && *p != ".")
            .collect(),
    )
}

impl Archive {
    /// Opens the archive `path`.
    pub fn open(path: &Path) -> Result<Self, ArchiveError> {
        let file = File::open(path).map_err(|e| ArchiveError::Zip(e.into()))?;
        Ok(Self {
            zip: ZipArchive::new(file).map_err(ArchiveError::Zip)?,
        })
    }

    /// The text of its `modelDescription.xml`.
    pub fn model_description(&mut self) -> Result<String, ArchiveError> {
        let mut entry = match self.zip.by_name("modelDescription.xml") {
            Ok(e) => e,
            Err(zip::result::ZipError::FileNotFound) => {
                return Err(ArchiveError::NoModelDescription)
            }
            Err(e) => return Err(ArchiveError::Zip(e)),
        };
        let mut text = String::new();
        entry
            .read_to_string(&mut text)
            .map_err(ArchiveError::ReadModelDescription)?;
        Ok(text)
    }

    /// The names of its entries under `folder` (e.g. `binaries/`), for messages.
    pub fn names_under(&self, folder: &str) -> Vec<String> {
        self.zip
            .file_names()
            .flatten()
            .filter(|n| n.starts_with(folder) && !n.ends_with('/'))
            .map(|n| n.into_owned())
            .collect()
    }

    /// Writes every entry into `dir` (which exists).
    pub fn unpack(&mut self, dir: &Path) -> Result<(), ArchiveError> {
        let io = |e| ArchiveError::Unpack(dir.to_path_buf(), e);
        for k in 0..self.zip.len() {
            let mut entry = self.zip.by_index(k).map_err(ArchiveError::Zip)?;
            let name = entry.name().map_err(ArchiveError::Zip)?.into_owned();
            let Some(relative) = enclosed(&name) else {
                return Err(ArchiveError::UnsafeEntry(name));
            };
            if entry.is_symlink() {
                return Err(ArchiveError::Link(name));
            }
            let target = dir.join(&relative);
            if entry.is_dir() {
                std::fs::create_dir_all(&target).map_err(io)?;
                continue;
            }
            if let Some(parent) = target.parent() {
                std::fs::create_dir_all(parent).map_err(io)?;
            }
            let mut out = File::create(&target).map_err(io)?;
            std::io::copy(&mut entry, &mut out).map_err(io)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::enclosed;
    use std::path::PathBuf;

    #[test]
    fn names_outside_the_folder_are_refused() {
        assert_eq!(
            enclosed("binaries/linux64/M.so"),
            Some(PathBuf::from("binaries/linux64/M.so"))
        );
        assert_eq!(enclosed("./a//b"), Some(PathBuf::from("a/b")));
        for bad in [
            "../x",
            "a/../../x",
            "/etc/x",
            "\\x",
            "a\\..\\x",
            "C:/x",
            "a\0b",
        ] {
            assert_eq!(enclosed(bad), None, "{bad}");
        }
    }
}
