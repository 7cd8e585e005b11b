//! The FMU the last run opened, kept for the next run of the same file: a notebook runs one FMU
//! again and again, and unpacking and checking it again each time would cost a run more than
//! its trials' share. The same file is the same path, length, modification time and (on Unix)
//! inode and change time; another file, or the same one rewritten, is opened afresh. Python
//! releases it at exit (`release_fmus`, registered with atexit), so its unpacked folder goes.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, PoisonError};
use std::time::SystemTime;

use pilc::plant::{FmuFile, PlantError, PlantOverrides};
use pyo3::prelude::*;

/// What tells one file from another at the same path.
#[derive(PartialEq, Eq)]
struct Identity {
    path: PathBuf,
    len: u64,
    modified: Option<SystemTime>,
    /// Inode and change time (seconds, nanoseconds).
    #[cfg(unix)]
    inode: (u64, i64, i64),
}

impl Identity {
    fn of(path: &Path) -> Option<Self> {
        let meta = std::fs::metadata(path).ok()?;
        Some(Self {
            path: path.to_path_buf(),
            len: meta.len(),
            modified: meta.modified().ok(),
            #[cfg(unix)]
            inode: {
                use std::os::unix::fs::MetadataExt;
                (meta.ino(), meta.ctime(), meta.ctime_nsec())
            },
        })
    }
}

static LAST: Mutex<Option<(Identity, FmuFile)>> = Mutex::new(None);

/// [`FmuFile::open`], reusing the unpacked FMU of the last call when `path` is the same file.
pub fn open(path: &Path, overrides: &PlantOverrides) -> Result<FmuFile, PlantError> {
    let Some(identity) = Identity::of(path) else {
        return FmuFile::open(path, overrides);
    };
    let mut last = LAST.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some((known, file)) = last.as_ref() {
        if *known == identity {
            return file.with_overrides(overrides);
        }
    }
    let file = FmuFile::open(path, overrides)?;
    *last = Some((identity, file.clone()));
    Ok(file)
}

/// Forgets the kept FMU (its unpacked folder goes once no run uses it).
#[pyfunction]
pub fn release_fmus() {
    LAST.lock().unwrap_or_else(PoisonError::into_inner).take();
}
