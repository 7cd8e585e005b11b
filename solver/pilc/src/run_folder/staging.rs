//! A run folder is always one whole run: it is written into a fresh hidden folder beside its
//! destination and renamed into place when complete, under a lock that keeps a second run from
//! writing the same destination. Dropping an uncommitted [`Staging`] removes what it wrote.

use std::fs::{File, TryLockError};
use std::path::{Path, PathBuf};

use super::{RunFolderError, Unwritable};

/// Every file of a run folder is written while this is held for reading (see
/// [`super::write_atomic`]; writers in parallel share it); whoever must stop the process with no
/// file half-written (a second Ctrl-C) takes it for writing and never gives it back. Never take
/// it twice on one thread: a waiting writer would block the second read.
pub static WRITE_GATE: std::sync::RwLock<()> = std::sync::RwLock::new(());

/// A run folder being written.
#[derive(Debug)]
pub struct Staging {
    dest: PathBuf,
    tmp: PathBuf,
    lock_path: PathBuf,
    /// Held (`File::try_lock`) for the life of the staging.
    _lock: File,
    committed: bool,
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> RunFolderError + '_ {
    move |source| RunFolderError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// `(parent, file name)` of `dest`, the parent made absolute.
fn split(dest: &Path) -> Result<(PathBuf, String), RunFolderError> {
    let abs = std::path::absolute(dest).map_err(io_err(dest))?;
    let name = abs
        .file_name()
        .and_then(|n| n.to_str())
        .filter(|n| !n.is_empty() && *n != "." && *n != "..")
        .ok_or_else(|| RunFolderError::Unnamed {
            path: dest.to_path_buf(),
        })?
        .to_string();
    let parent = abs.parent().map(Path::to_path_buf).unwrap_or_default();
    Ok((parent, name))
}

/// Why the run folder `dest` (as given) cannot be written in `parent`, from the error that
/// making `what` there gave: a file where a folder must be, or the folder refusing it.
fn unwritable(dest: &Path, parent: &Path, what: &Path, source: std::io::Error) -> RunFolderError {
    let blocking = parent
        .ancestors()
        .find(|a| a.symlink_metadata().is_ok())
        .filter(|a| !a.is_dir());
    let source = match blocking {
        Some(file) => Unwritable::NotAFolder(file.to_path_buf()),
        None if what == parent => Unwritable::CreateFolder {
            folder: parent.to_path_buf(),
            source,
        },
        None => Unwritable::CreateFile {
            folder: parent.to_path_buf(),
            source,
        },
    };
    RunFolderError::Unwritable {
        dest: dest.to_path_buf(),
        source,
    }
}

/// Takes the lock on `lock_path`, making sure it is the file now at that path (a lock taken
/// on a file another run has just removed would lock nothing).
fn lock(lock_path: &Path, dest: &Path, parent: &Path) -> Result<File, RunFolderError> {
    for _ in 0..10 {
        let file = File::options()
            .create(true)
            .truncate(false)
            .write(true)
            .open(lock_path)
            .map_err(|e| unwritable(dest, parent, lock_path, e))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                return Err(RunFolderError::Locked(dest.to_path_buf()));
            }
            Err(TryLockError::Error(e)) => return Err(io_err(lock_path)(e)),
        }
        if same_file(&file, lock_path) {
            return Ok(file);
        }
    }
    Err(RunFolderError::Locked(dest.to_path_buf()))
}

#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_: &File, path: &Path) -> bool {
    path.exists()
}

impl Staging {
    /// Starts writing the run folder `dest`: checks that the run may write there (the parent
    /// can be created and written, no other run holds it, and `dest` does not exist unless
    /// `overwrite`), then creates the staging folder. Call it before the first trial.
    pub fn begin(dest: &Path, overwrite: bool) -> Result<Self, RunFolderError> {
        let (parent, name) = split(dest)?;
        std::fs::create_dir_all(&parent).map_err(|e| unwritable(dest, &parent, &parent, e))?;
        let lock_path = parent.join(format!(".{name}.lock"));
        let lock = lock(&lock_path, dest, &parent)?;
        let given = dest;
        let dest = parent.join(&name);
        if dest.exists() && !overwrite {
            let _ = std::fs::remove_file(&lock_path);
            return Err(RunFolderError::Exists(dest));
        }
        // Left by a run that was killed (SIGKILL): no live run holds the lock, so they are
        // nobody's.
        remove_leftovers(&parent, &name);
        let tmp = parent.join(format!(".{name}.tmp-{}", std::process::id()));
        std::fs::create_dir(&tmp).map_err(|e| unwritable(given, &parent, &tmp, e))?;
        Ok(Self {
            dest,
            tmp,
            lock_path,
            _lock: lock,
            committed: false,
        })
    }

    /// The folder to write the run into.
    pub fn dir(&self) -> &Path {
        &self.tmp
    }

    /// Where the run will be.
    pub fn dest(&self) -> &Path {
        &self.dest
    }

    /// Starts a new version of the existing folder `dest` (a learning session): the same checks
    /// and lock as [`Staging::begin`], with an empty staging folder for the caller to fill
    /// (with links to what stays, see [`link_tree`]). [`Staging::commit`] then swaps the two
    /// in one step, so `dest` is at every instant either the old or the new version.
    pub fn begin_update(dest: &Path) -> Result<Self, RunFolderError> {
        if !dest.is_dir() {
            return Err(RunFolderError::Io {
                path: dest.to_path_buf(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such folder"),
            });
        }
        Self::begin(dest, true)
    }

    /// Puts the written run in place of `dest` (replacing a previous run whole) and releases
    /// the lock. Returns `dest`. Where the system can exchange two paths atomically (Linux),
    /// a previous `dest` is swapped with the new one in one step.
    pub fn commit(mut self) -> Result<PathBuf, RunFolderError> {
        let _gate = WRITE_GATE.read().unwrap_or_else(|e| e.into_inner());
        if self.dest.exists() && exchange(&self.tmp, &self.dest).is_ok() {
            // The old version is now at the staging path.
            self.committed = true;
            let _ = std::fs::remove_dir_all(&self.tmp);
            return Ok(self.dest.clone());
        }
        if self.dest.exists() {
            let old = self.dest.with_file_name(format!(
                ".{}.old-{}",
                self.dest
                    .file_name()
                    .and_then(|n| n.to_str())
                    .unwrap_or("run"),
                std::process::id()
            ));
            std::fs::rename(&self.dest, &old).map_err(io_err(&self.dest))?;
            if let Err(e) = std::fs::rename(&self.tmp, &self.dest) {
                let _ = std::fs::rename(&old, &self.dest);
                return Err(io_err(&self.dest)(e));
            }
            let _ = std::fs::remove_dir_all(&old);
        } else {
            std::fs::rename(&self.tmp, &self.dest).map_err(io_err(&self.dest))?;
        }
        self.committed = true;
        Ok(self.dest.clone())
    }

    /// What must go if the process stops now: the staging folder and the lock file.
    pub fn cleanup_paths(&self) -> [PathBuf; 2] {
        [self.tmp.clone(), self.lock_path.clone()]
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.tmp);
        }
        let _ = std::fs::remove_file(&self.lock_path);
    }
}

/// Swaps the paths `a` and `b` atomically (renameat2 with RENAME_EXCHANGE).
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let c = |p: &Path| {
        CString::new(p.as_os_str().as_bytes()).map_err(|e| std::io::Error::other(e.to_string()))
    };
    let (a, b) = (c(a)?, c(b)?);
    // SAFETY: two valid NUL-terminated paths; renameat2 reads them and touches no memory of ours.
    let rc = unsafe {
        libc::renameat2(
            libc::AT_FDCWD,
            a.as_ptr(),
            libc::AT_FDCWD,
            b.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if rc == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

#[cfg(not(target_os = "linux"))]
fn exchange(_: &Path, _: &Path) -> std::io::Result<()> {
    Err(std::io::Error::other("no atomic exchange on this system"))
}

/// Recreates the tree under `from` in `to` (which exists) with hard links to its files (a copy
/// where links are impossible), skipping the entries of `from` whose names `skip` accepts.
/// Files of a run folder are only ever replaced by a rename, never changed in place, so a link
/// is as good as a copy.
pub fn link_tree(
    from: &Path,
    to: &Path,
    skip: &dyn Fn(&Path) -> bool,
) -> Result<(), RunFolderError> {
    for entry in std::fs::read_dir(from).map_err(io_err(from))? {
        let entry = entry.map_err(io_err(from))?;
        let src = entry.path();
        if skip(&src) {
            continue;
        }
        let dst = to.join(entry.file_name());
        if entry.file_type().map_err(io_err(&src))?.is_dir() {
            std::fs::create_dir(&dst).map_err(io_err(&dst))?;
            link_tree(&src, &dst, skip)?;
        } else if std::fs::hard_link(&src, &dst).is_err() {
            std::fs::copy(&src, &dst).map_err(io_err(&dst))?;
        }
    }
    Ok(())
}

/// Removes `.<name>.tmp-*` and `.<name>.old-*` folders in `parent`.
fn remove_leftovers(parent: &Path, name: &str) {
    let Ok(entries) = std::fs::read_dir(parent) else {
        return;
    };
    let prefixes = [format!(".{name}.tmp-"), format!(".{name}.old-")];
    for entry in entries.flatten() {
        let file = entry.file_name();
        let file = file.to_string_lossy();
        if prefixes.iter().any(|p| file.starts_with(p.as_str())) {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}
